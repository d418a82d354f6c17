"""``pianofinger batch``: a folder of tiny scores, one of them broken, locally and on Dask.

Every score here has a handful of notes: the search takes about a second for ten.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from pianofinger import Hand, load_piece
from pianofinger.cli import main

ROOT = Path(__file__).resolve().parents[2]

#: A PIG file of both hands: a C major triad broken in the right hand over a held C3.
PIG_TEXT = (ROOT / "fixtures" / "broken_triad_over_bass.txt").read_text(encoding="utf-8")

#: The good scores of the test folder and the outputs they must give (MIDI becomes PIG text).
GOOD = {
    "two_part_piano.musicxml": "two_part_piano.musicxml",
    "sub/scale.txt": "sub/scale.txt",
    "melody.mid": "melody.mid.txt",
}
BAD = "broken.mid"


def cli_runner() -> CliRunner:
    """A CliRunner with stdout and stderr apart (as the ``runner`` fixture, for module-scoped fixtures)."""
    try:
        return CliRunner(mix_stderr=False)
    except TypeError:
        return CliRunner()


def make_scores(folder: Path, write_midi) -> Path:
    """Fill ``folder`` with the three good scores of GOOD and the broken MIDI file BAD."""
    (folder / "sub").mkdir(parents=True)
    shutil.copy(ROOT / "fixtures" / "two_part_piano.musicxml", folder / "two_part_piano.musicxml")
    (folder / "sub" / "scale.txt").write_text(PIG_TEXT, encoding="utf-8")
    write_midi(folder / "melody.mid")
    (folder / BAD).write_bytes(b"this is not a MIDI file\n")
    return folder


def files(folder: Path) -> set[str]:
    """Every file under ``folder``, as a relative path with ``/``."""
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}


def fingers_of(out: Path) -> dict:
    """{output name: (right fingers, left fingers)} of every output under ``out``, as read back."""
    found = {}
    for name in sorted(files(out)):
        piece = load_piece(out / name)
        found[name] = tuple(tuple(t.finger for t in piece.touches(hand)) for hand in (Hand.RIGHT, Hand.LEFT))
    return found


def run_batch(folder: Path, out: Path, *extra) -> object:
    return cli_runner().invoke(main, ["batch", str(folder), "-o", str(out), *map(str, extra)])


@pytest.fixture(scope="module")
def scores(tmp_path_factory, write_midi) -> Path:
    """The test folder (read only: the tests write their outputs elsewhere)."""
    return make_scores(tmp_path_factory.mktemp("scores"), write_midi)


@pytest.fixture(scope="module")
def local_run(scores, tmp_path_factory):
    """``batch <scores> -o <out> --jobs 1``, run once for the tests that look at what it did."""
    out = tmp_path_factory.mktemp("local") / "out"  # does not exist yet: batch creates it
    return run_batch(scores, out, "--jobs", "1"), out


def test_bad_file_is_reported_and_skipped(scores, local_run):
    result, out = local_run
    assert result.exit_code == 1, (result.stdout, result.stderr)
    assert files(out) == set(GOOD.values())  # names mirror the inputs, in their subfolders
    errors = [line for line in result.stderr.splitlines() if line.startswith("Error:")]
    assert errors == [f"Error: {scores / BAD}: not a readable MIDI file (MThd not found. Probably not a MIDI file)"]
    assert "Traceback" not in result.stderr
    assert "Fingering" not in result.stdout + result.stderr  # no progress bar when stderr is no terminal
    lines = result.stdout.splitlines()
    assert lines[0].split() == ["file", "notes", "fingered", "cost", "s", "status"]
    rows = {line.split()[0]: line.split()[1:] for line in lines[1:-1]}
    assert set(rows) == {*GOOD, BAD}
    assert rows[BAD] == ["failed"]
    for name, (count, right, left) in {"two_part_piano.musicxml": (3, 2, 1), "sub/scale.txt": (4, 3, 1),
                                       "melody.mid": (3, 3, 0)}.items():  # fmt: skip
        notes, fingered, cost, seconds, status = rows[name]
        assert (int(notes), int(fingered), status) == (count, count, "ok")
        assert float(cost) >= 0 and float(seconds) >= 0
        got = fingers_of(out)[GOOD[name]]
        assert (len(got[0]), len(got[1])) == (right, left)
    assert lines[-1] == f"3 of 4 scores fingered into {out}"


def test_outputs_keep_the_format_and_carry_every_finger(local_run):
    _, out = local_run
    formats = {name: load_piece(out / name).format for name in GOOD.values()}
    assert formats == {"two_part_piano.musicxml": "musicxml", "sub/scale.txt": "pig", "melody.mid.txt": "pig"}
    for name, hands in fingers_of(out).items():
        assert all(f in (1, 2, 3, 4, 5) for hand in hands for f in hand), (name, hands)
    # a PIG input is written back line by line: only the finger column changes
    written = (out / "sub" / "scale.txt").read_text(encoding="utf-8").splitlines()
    original = PIG_TEXT.splitlines()
    assert [line.split("\t")[:-1] for line in written[1:]] == [line.split("\t")[:-1] for line in original[1:]]


def test_inputs_are_untouched(scores, local_run):
    assert files(scores) == {*GOOD, BAD}  # nothing written beside the inputs
    assert (scores / "sub" / "scale.txt").read_text(encoding="utf-8") == PIG_TEXT
    fixture = ROOT / "fixtures" / "two_part_piano.musicxml"
    assert (scores / "two_part_piano.musicxml").read_bytes() == fixture.read_bytes()


def test_pattern_selects_by_file_name(scores, tmp_path):
    out = tmp_path / "out"
    result = run_batch(scores, out, "--pattern", "*.txt", "--jobs", "1")  # matches sub/scale.txt, at any depth
    assert result.exit_code == 0, (result.stdout, result.stderr)
    assert files(out) == {"sub/scale.txt"}
    assert result.stdout.splitlines()[-1] == f"1 of 1 scores fingered into {out}"
    assert result.stderr == ""


def test_printed_fingers_are_kept_unless_ignored(tmp_path):
    folder = tmp_path / "printed"
    folder.mkdir()
    shutil.copy(ROOT / "fixtures" / "printed_fingering.musicxml", folder / "printed.musicxml")
    printed = fingers_of(folder)["printed.musicxml"]
    outputs = {}
    for label, extra in (("kept", ()), ("ignored", ("--ignore-existing",))):
        result = run_batch(folder, tmp_path / label, "--jobs", "1", *extra)
        assert result.exit_code == 0, (result.stdout, result.stderr)
        outputs[label] = fingers_of(tmp_path / label)["printed.musicxml"]
    for hand, fingers in enumerate(printed):
        marked = [i for i, f in enumerate(fingers) if f is not None]
        assert [outputs["kept"][hand][i] for i in marked] == [fingers[i] for i in marked]
    # the printed fingering of this fixture is far from the model's best: the free search moves some of it
    assert outputs["ignored"] != outputs["kept"]


def test_two_jobs_give_the_same_fingers_as_one(scores, local_run, tmp_path):
    _, one = local_run
    result = run_batch(scores, tmp_path / "two", "--jobs", "2")
    assert result.exit_code == 1, (result.stdout, result.stderr)
    assert [line for line in result.stderr.splitlines() if line.startswith("Error:")] == [
        line for line in local_run[0].stderr.splitlines() if line.startswith("Error:")
    ]
    assert fingers_of(tmp_path / "two") == fingers_of(one)
    assert result.stdout.splitlines()[-1] == f"3 of 4 scores fingered into {tmp_path / 'two'}"


def test_folder_without_scores_is_an_error(runner, tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "notes.doc").write_text("not a score", encoding="utf-8")
    (empty / "old.fingered.musicxml").write_bytes((ROOT / "fixtures" / "chords.musicxml").read_bytes())  # ours: skipped
    result = runner.invoke(main, ["batch", str(empty), "-o", str(tmp_path / "out")])
    assert result.exit_code == 1
    assert result.stderr == f"Error: {empty}: no scores matching '*' (.musicxml .xml .mxl .mid .midi .txt)\n"
    assert not (tmp_path / "out").exists()


def test_pattern_matching_nothing_is_an_error(runner, scores, tmp_path):
    result = runner.invoke(main, ["batch", str(scores), "-o", str(tmp_path / "out"), "--pattern", "*.mxl"])
    assert result.exit_code == 1
    assert result.stderr.startswith(f"Error: {scores}: no scores matching '*.mxl'")
    assert not (tmp_path / "out").exists()


def test_missing_folder_is_an_error(runner, tmp_path):
    result = runner.invoke(main, ["batch", str(tmp_path / "nope"), "-o", str(tmp_path / "out")])
    assert result.exit_code == 1
    assert result.stderr == f"Error: {tmp_path / 'nope'}: not a folder\n"


def test_output_folder_equal_to_the_input_folder_is_an_error(runner, scores):
    for out in (scores, scores / "sub" / ".."):
        result = runner.invoke(main, ["batch", str(scores), "-o", str(out)])
        assert result.exit_code == 1
        assert result.stderr == f"Error: {out}: the output folder must differ from the input folder\n"
        assert files(scores) == {*GOOD, BAD}


def test_bad_params_file_is_an_error(runner, scores, tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("weights = [\n", encoding="utf-8")
    result = runner.invoke(main, ["batch", str(scores), "-o", str(tmp_path / "out"), "--params", str(bad)])
    assert result.exit_code == 1
    assert result.stderr.startswith(f"Error: {bad}: not a TOML file")
    assert not (tmp_path / "out").exists()


def test_two_inputs_never_share_an_output(tmp_path, write_midi):
    from pianofinger.batch import plan_batch
    from pianofinger.errors import ScoreError

    (tmp_path / "in").mkdir()
    write_midi(tmp_path / "in" / "a.mid")
    (tmp_path / "in" / "a.txt").write_text(PIG_TEXT, encoding="utf-8")
    try:
        plan = plan_batch(tmp_path / "in", tmp_path / "out")
    except ScoreError:
        return  # refusing the folder is one fix
    assert len({output for _, output in plan}) == len(plan)  # naming them apart is the other


@pytest.mark.parametrize(
    ("address", "message"),
    [
        ("tcp://127.0.0.1:9", "cannot connect"),  # localhost's discard port: nobody answers
        ("localhost", "missing port number"),
        ("nonsense://host:1", "unknown address scheme"),
    ],
)
def test_bad_scheduler_is_one_error_line(runner, scores, tmp_path, address, message):
    pytest.importorskip("distributed")
    result = runner.invoke(main, ["batch", str(scores), "-o", str(tmp_path / "out"), "--scheduler", address])
    assert result.exit_code == 1, (result.stdout, result.stderr)
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"Error: {address}: cannot use the Dask scheduler (") and message in lines[0]
    assert result.stdout == ""


def test_dask_scheduler_gives_the_same_outputs(scores, local_run, tmp_path):
    distributed = pytest.importorskip("distributed")
    cluster = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None)
    try:
        result = run_batch(scores, tmp_path / "dask", "--scheduler", cluster.scheduler_address)
    finally:
        cluster.close()
    assert result.exit_code == 1, (result.stdout, result.stderr)
    local, out = local_run
    assert [line for line in result.stderr.splitlines() if line.startswith("Error:")] == [
        line for line in local.stderr.splitlines() if line.startswith("Error:")
    ]
    assert files(tmp_path / "dask") == files(out)
    assert fingers_of(tmp_path / "dask") == fingers_of(out)
    strip = re.compile(r"\s+\d+\.\d\s+(ok|failed)$")  # the seconds column differs from run to run
    table = [strip.sub(r" \1", line) for line in result.stdout.splitlines()[1:-1]]
    assert table == [strip.sub(r" \1", line) for line in local.stdout.splitlines()[1:-1]]
