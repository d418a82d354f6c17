"""Folder runs: every score under a folder, fingered in worker processes (or on a Dask cluster)."""

from __future__ import annotations

import fnmatch
import os
import socket
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from pathlib import Path

from pianofinger.errors import ClusterError, MissingDependencyError, PianofingerError, ScoreError, located
from pianofinger.score import FORMAT_BY_SUFFIX


@dataclass(frozen=True)
class BatchItem:
    """The outcome for one score: where it went, or why it failed."""

    source: Path
    output: Path
    ok: bool
    message: str = ""
    notes: int = 0
    fingered: int = 0
    cost: float = 0.0
    seconds: float = 0.0


def find_scores(folder: Path, pattern: str = "*") -> list[Path]:
    """Score files under ``folder`` (any depth) whose name matches ``pattern``, sorted.

    Files written by pianofinger itself (``*.fingered.*``) are left out.
    """
    found = []
    for path in sorted(folder.rglob("*")):
        if not path.is_file() or path.suffix.lower() not in FORMAT_BY_SUFFIX:
            continue
        if ".fingered." in path.name or not fnmatch.fnmatch(path.name, pattern):
            continue
        found.append(path)
    return found


def output_for(source: Path, folder: Path, out_folder: Path) -> Path:
    """The output of ``source``: the same relative path under ``out_folder``, the same format;
    MIDI, which cannot carry fingers, becomes PIG text named after the whole file name
    (``a.mid`` -> ``a.mid.txt``, so it never meets the output of a PIG file ``a.txt``)."""
    target = out_folder / source.relative_to(folder)
    if FORMAT_BY_SUFFIX[source.suffix.lower()] == "midi":
        target = target.with_name(target.name + ".txt")
    return target


def annotate_one(source: Path, output: Path, options: dict) -> BatchItem:
    """Annotate one score; user errors become a failed item instead of an exception."""
    from pianofinger.annotate import annotate_file

    output.parent.mkdir(parents=True, exist_ok=True)
    try:
        done = annotate_file(source, output, **options)
    except PianofingerError as err:
        return BatchItem(source, output, False, str(err))
    except Exception as err:  # a bug must not stop the batch either; report it  # noqa: BLE001
        return BatchItem(source, output, False, f"{source}: internal error: {type(err).__name__}: {err}")
    return BatchItem(source, output, True, "", done.notes, done.fingered, done.cost, done.seconds)


def plan_batch(folder, out_folder, pattern: str = "*") -> list[tuple[Path, Path]]:
    """(source, output) of every score under ``folder`` to write into ``out_folder``.

    Raises
    ------
    ScoreError
        If ``folder`` is not a folder, holds no scores, or is ``out_folder``.
    """
    folder, out_folder = Path(folder), Path(out_folder)
    if not folder.is_dir():
        raise ScoreError(located(folder, "not a folder"))
    if out_folder.resolve() == folder.resolve():
        raise ScoreError(located(out_folder, "the output folder must differ from the input folder"))
    sources = find_scores(folder, pattern)
    if not sources:
        raise ScoreError(located(folder, f"no scores matching {pattern!r} (.musicxml .xml .mxl .mid .midi .txt)"))
    return [(source, output_for(source, folder, out_folder)) for source in sources]


def run_batch(plan, *, jobs: int | None = None, scheduler: str | None = None,
              options: dict | None = None) -> Iterator[BatchItem]:
    """Annotate every (source, output) of ``plan``, yielding the items as they finish.

    Parameters
    ----------
    plan : list of (Path, Path)
        From :func:`plan_batch`.
    jobs : int, optional
        Worker processes (default: all cores).
    scheduler : str, optional
        Address of a Dask distributed scheduler to run the work on instead.
    options : dict, optional
        Keyword arguments of :func:`pianofinger.annotate.annotate_file`.
    """
    work = [(source, output, dict(options or {})) for source, output in plan]
    if scheduler is not None:
        yield from _on_dask(scheduler, work)
        return
    workers = min(jobs or os.cpu_count() or 1, len(work))
    if workers <= 1:
        for item in work:
            yield annotate_one(*item)
        return
    with ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(annotate_one, *item) for item in work]
        for future in as_completed(futures):
            yield future.result()


def _on_dask(address: str, work) -> Iterator[BatchItem]:
    try:
        from distributed import Client
        from distributed import as_completed as dask_completed
    except ImportError as err:
        if err.name not in ("distributed", "dask"):
            raise
        raise MissingDependencyError(
            "--scheduler needs Dask distributed; install the 'cluster' extra: pip install 'pianofinger[cluster]'"
        ) from None
    check_scheduler_address(address)
    try:
        client = Client(address, timeout=SCHEDULER_TIMEOUT_S)
    except (OSError, ValueError) as err:
        raise ClusterError(f"{address}: cannot use the Dask scheduler ({err})") from None
    with client:
        futures = [client.submit(annotate_one, *item, pure=False) for item in work]
        for future in dask_completed(futures):
            yield future.result()


#: Seconds to wait for a Dask scheduler to answer.
SCHEDULER_TIMEOUT_S = 10
_NETWORK_SCHEMES = ("tcp", "tls", "ws", "wss")


def check_scheduler_address(address: str) -> None:
    """Refuse a malformed or unreachable scheduler address before a Dask client is made.

    (A client that fails to connect is torn down later by the garbage collector,
    which can deadlock the next one: better not to make it.)

    Raises
    ------
    ClusterError
        Naming the address and what is wrong with it.
    """
    scheme, _, location = address.rpartition("://")
    scheme = scheme or "tcp"
    if scheme == "inproc":
        return
    if scheme not in _NETWORK_SCHEMES:
        raise ClusterError(f"{address}: cannot use the Dask scheduler (unknown address scheme {scheme!r})")
    host, _, port = location.rpartition(":")
    if not host or not port.isdigit():
        raise ClusterError(f"{address}: cannot use the Dask scheduler (missing port number)")
    try:
        socket.create_connection((host.strip("[]"), int(port)), timeout=SCHEDULER_TIMEOUT_S).close()
    except OSError as err:
        raise ClusterError(f"{address}: cannot use the Dask scheduler (cannot connect: {err})") from None
