"""``pianofinger batch``: finger every score under a folder."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import model_options, show_progress, user_errors, warnings_to_stderr


@click.command()
@click.argument("folder", type=click.Path(path_type=Path))
@click.option("-o", "--output", "out_folder", type=click.Path(path_type=Path, file_okay=False), required=True,
              help="Folder for the fingered scores (created if missing), named like their inputs.")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=None,
              help="Worker processes (default: all cores).")
@click.option("--pattern", default="*", show_default=True, metavar="GLOB",
              help="Only scores whose file name matches.")
@click.option("--scheduler", default=None, metavar="ADDRESS",
              help="Run on a Dask distributed cluster (needs the 'cluster' extra).")
@model_options
@click.option("--ignore-existing", is_flag=True, help="Ignore fingers printed in the scores instead of keeping them.")
@click.option("--quiet", "-q", is_flag=True, help="Print neither warnings nor the progress bar.")
def batch(folder, out_folder, jobs, pattern, scheduler, hand_size, params_file, ignore_existing, quiet):
    """Finger every score (MusicXML, MIDI, PIG) under FOLDER into OUTPUT.

    Fingers printed in a score (in a PIG file, the annotator's) are kept
    unless --ignore-existing.  A bad file is reported and skipped; the exit
    status is 1 if any failed.

    \b
    Example:
      pianofinger batch scores/ -o fingered/ --jobs 2
    """
    import pianofinger
    from pianofinger.batch import plan_batch, run_batch

    with warnings_to_stderr(quiet), user_errors():
        params = pianofinger.load_params(params_file) if params_file is not None else None
        plan = plan_batch(folder, out_folder, pattern)
        out_folder.mkdir(parents=True, exist_ok=True)
        items = []
        options = {"hand_size": hand_size, "params": params, "respect_printed": not ignore_existing}
        stream = run_batch(plan, jobs=jobs, scheduler=scheduler, options=options)
        # progress goes to stderr, and only to a terminal: stdout holds the table alone
        shown = show_progress() and not quiet
        with click.progressbar(stream, length=len(plan), label="Fingering", show_pos=True,
                               file=click.get_text_stream("stderr") if shown else _Null()) as bar:
            for item in bar:
                items.append(item)
    failed = [i for i in items if not i.ok]
    click.echo(f"{'file':<40} {'notes':>6} {'fingered':>8} {'cost':>10} {'s':>6}  status")
    for item in sorted(items, key=lambda i: str(i.source)):
        name = str(item.source.relative_to(folder))
        if item.ok:
            click.echo(f"{name:<40} {item.notes:>6} {item.fingered:>8} {item.cost:>10.1f} {item.seconds:>6.1f}  ok")
        else:
            click.echo(f"{name:<40} {'':>6} {'':>8} {'':>10} {'':>6}  failed")
    for item in failed:
        click.echo(f"Error: {item.message}", err=True)
    click.echo(f"{len(items) - len(failed)} of {len(items)} scores fingered into {out_folder}")
    if failed:
        raise SystemExit(1)


class _Null:
    def write(self, _):
        return 0

    def flush(self):
        return None
