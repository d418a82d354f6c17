"""``pianofinger benchmark``: finger the PIG test pieces and score them against the annotators."""

from __future__ import annotations

import json
from pathlib import Path

import click
from click.core import ParameterSource

from ._common import model_options, show_progress, user_errors, warnings_to_stderr

#: Options that only apply when the benchmark runs the search (not with --estimates).
SEARCH_OPTIONS = ("out_dir", "jobs", "hand_size", "params_file")


class Pieces(click.ParamType):
    """Piece numbers: ``1-30``, ``5``, ``1-3,7``."""

    name = "RANGES"

    def convert(self, value, param, ctx):
        if isinstance(value, list):
            return value
        from pianofinger.benchmark import parse_pieces

        try:
            return parse_pieces(str(value))
        except ValueError as err:
            self.fail(str(err), param, ctx)


@click.command()
@click.argument("pig_dir", type=click.Path(path_type=Path, file_okay=False))
@click.option("-o", "--output", "out_dir", type=click.Path(path_type=Path, file_okay=False), default=None,
              metavar="OUTDIR",
              help="Folder for the estimates (default: ./pig-estimates); pieces already there are not redone.")
@click.option("--pieces", type=Pieces(), default="1-30", show_default=True,
              help="Which pieces, as ranges: 1-30 is the PIG test set.")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=None, help="Worker processes (default: all cores).")
@model_options
@click.option("--estimates", "estimates_dir", type=click.Path(path_type=Path, file_okay=False), default=None,
              metavar="DIR", help="Score the estimates in DIR (NNN-1_fingering.txt) instead of running the search.")
@click.option("--confusion", "show_confusion", is_flag=True,
              help="Also print the finger confusion matrices (estimate against annotators).")
@click.option("--json", "as_json", is_flag=True, help="Print the results as one JSON document.")
@click.option("--quiet", "-q", is_flag=True, help="Print neither warnings nor progress.")
@click.pass_context
def benchmark(ctx, pig_dir, out_dir, pieces, jobs, hand_size, params_file, estimates_dir, show_confusion, as_json,
              quiet):
    """Finger the PIG test pieces from their notes and score them against the human fingerings.

    PIG_DIR is the PIG dataset (the folder holding FingeringFiles/). Each piece
    is fingered once, from the notes of NNN-1_fingering.txt (its fingers
    ignored), into OUTDIR; then every estimate is scored against all the
    annotators of its piece with M_gen, M_high, M_soft and M_rec (docs/accuracy.md).

    \b
    Example (check the metrics on the authors' published HMM estimates):
      pianofinger benchmark ../shared/data/pig --estimates ../shared/data/pig_baselines/Result_FHMM3
    """
    import pianofinger.benchmark as bench

    if estimates_dir is not None:
        given = [name for name in SEARCH_OPTIONS if ctx.get_parameter_source(name) is ParameterSource.COMMANDLINE]
        if given:
            names = {"out_dir": "-o/--output", "jobs": "--jobs", "hand_size": "--hand-size", "params_file": "--params"}
            raise click.UsageError(f"{', '.join(names[g] for g in given)}: only when running the search, "
                                   "not with --estimates")
    failed, seconds = [], {}
    with warnings_to_stderr(quiet), user_errors():
        if estimates_dir is None:
            out_dir = out_dir if out_dir is not None else Path("pig-estimates")
            failed, seconds = _run_search(bench, pig_dir, pieces, out_dir, jobs, hand_size, params_file, quiet)
            estimates_dir = out_dir
        done = [p for p in pieces if p not in {item.piece for item in failed}]
        scored = bench.score_estimates(pig_dir, estimates_dir, done)
        counts = bench.confusion_counts(pig_dir, estimates_dir, done) if show_confusion else None
    document = bench.results_document(scored, failed, seconds)
    if counts is not None:
        document["confusion"] = counts
    if as_json:
        click.echo(json.dumps(document, indent=1))
    else:
        _print_table(document, estimates_dir)
        if counts is not None:
            _print_confusion(counts)
        if seconds:
            notes = sum(p["notes"] for p in document["pieces"] if p["seconds"] is not None)
            spent = sum(seconds.values())
            click.echo(f"Searched {len(seconds)} pieces ({notes} notes) in {spent:.0f} s of worker time, "
                       f"{notes / spent if spent else 0:.1f} notes/s")
    for item in failed:
        click.echo(f"Error: piece {item.piece:03d}: {item.message}", err=True)
    if failed:
        raise SystemExit(1)


def _run_search(bench, pig_dir, pieces, out_dir, jobs, hand_size, params_file, quiet):
    """Finger the pieces that have no estimate in ``out_dir`` yet; return (failed, seconds by piece)."""
    import pianofinger

    params = pianofinger.load_params(params_file) if params_file is not None else None
    todo, done = bench.plan_estimates(pig_dir, pieces, out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    bench.check_settings(out_dir, bench.settings_record(hand_size, params), any(out_dir.glob("*.txt")))
    failed, seconds = [], {}
    shown = show_progress() and not quiet
    if shown and done:
        click.echo(f"{len(done)} of {len(pieces)} pieces already estimated in {out_dir}; not redone", err=True)
    if not todo:
        return failed, seconds
    stream = bench.run_estimates(todo, jobs=jobs, hand_size=hand_size, params=params)
    total, notes, elapsed = len(todo), 0, 0.0
    for count, item in enumerate(stream, start=1):
        if item.ok:
            seconds[item.piece] = item.seconds
            notes += item.notes
            elapsed += item.seconds
        else:
            failed.append(item)
        if shown:
            rate = f", {notes / elapsed:.1f} notes/s per worker" if elapsed else ""
            click.echo(f"\rFingering: {count}/{total} pieces, {item.piece:03d} "
                       f"{'done' if item.ok else 'failed'} in {item.seconds:.0f} s{rate}   ", err=True, nl=False)
    if shown:
        click.echo(err=True)
    return sorted(failed, key=lambda i: i.piece), seconds


def _percent(rates, metric) -> str:
    return f"{100 * rates[metric]:6.2f}" if rates is not None else f"{'-':>6}"


def _row(label: str, notes: int, rates, hands) -> str:
    cells = [f"{label:<6}", f"{notes:>5}", *(_percent(rates, m) for m in ("gen", "high", "soft", "rec"))]
    for hand in ("right", "left"):
        cells.append(f"| {hands[hand]['notes']:>5}")
        cells += [_percent(hands[hand]["rates"], m) for m in ("gen", "high", "soft", "rec")]
    return " ".join(cells)


def _print_table(document: dict, estimates_dir: Path) -> None:
    block = f"{'N':>5} {'M_gen':>6} {'M_high':>6} {'M_soft':>6} {'M_rec':>6}"
    width = len(block)
    click.echo(f"{'':<6} {'both hands':<{width}} | {'right hand':<{width}} | {'left hand'}")
    click.echo(f"{'piece':<6} {block} | {block} | {block}")
    for piece in document["pieces"]:
        click.echo(_row(piece["piece"], piece["notes"], piece["rates"], piece["hands"]))
    mean = document["mean"]
    click.echo(_row("mean", mean["notes"], mean["rates"], mean["hands"]))
    count = mean["pieces"]
    click.echo(f"Rates in %; mean = plain mean of the {count} per-piece rates; estimates in {estimates_dir}")


def _print_confusion(counts: dict) -> None:
    for hand, rows in counts.items():
        total = sum(map(sum, rows))
        click.echo(f"\n{hand} hand: % of (note, annotator) pairs; rows the estimate, columns the annotator")
        click.echo("estimate " + "".join(f"{a:>7}" for a in range(1, 6)))
        for finger in (1, 2, 3, 4, 5, 0):
            label = str(finger) if finger else "none"
            cells = "".join(f"{100 * rows[finger][a] / total if total else 0:7.1f}" for a in range(1, 6))
            click.echo(f"{label:<9}{cells}")
