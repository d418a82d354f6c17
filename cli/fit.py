"""``pianofinger fit``: learn the cost weights from fingered scores."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import HandSize, show_progress, user_errors, warnings_to_stderr


@click.command()
@click.argument("sources", nargs=-1, required=True, type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), required=True,
              metavar="FILE.toml", help="Where to write the learned parameters (TOML).")
@click.option("--hand-size", type=HandSize(), default="M", show_default=True,
              help="Hand size: S, M, L or the flat thumb-to-little span in cm.")
@click.option("--params", "params_file", type=click.Path(path_type=Path, dir_okay=False), default=None,
              metavar="FILE.toml", help="Starting parameters, and the centre of the prior (default: the hand-set ones).")
@click.option("--windows", type=click.IntRange(1, 1000), default=20, show_default=True,
              help="Windows per hand of each score.")
@click.option("--search-pieces", type=click.IntRange(0, 1000), default=0, show_default=True, metavar="N",
              help="Then finger N training scores with the search and learn from where it disagrees with the human.")
@click.option("--search-rounds", type=click.IntRange(1, 100), default=1, show_default=True, metavar="R",
              help="Repeat the search of --search-pieces R times with the latest weights, keeping every round's runs.")
@click.option("--validation", type=click.FloatRange(0.0, 0.5), default=0.2, show_default=True,
              help="Share of the pieces held out to measure the fit.")
@click.option("--spread", type=click.FloatRange(min=0.01), default=1.0, show_default=True,
              help="Prior width: how far (log units) a weight may move from its start.")
@click.option("--robust", type=click.FloatRange(min=0.0), default=None, metavar="NATS",
              help="Loss of a window counted as NATS x log(1 + loss / NATS), so that a few windows the model "
                   "cannot explain do not set the weights (default 3; 0 fits the plain mean loss).")
@click.option("--successions/--no-successions", default=True, show_default=True,
              help="Learn a price for each class of finger succession between single notes (finger pair and "
                   "interval); with --no-successions they keep their starting prices (hand-set: none).")
@click.option("--succession-spread", type=click.FloatRange(min=0.001), default=None, metavar="NATS",
              help="Prior width of each succession price (default 0.1).")
@click.option("--counted/--no-counted", default=True, show_default=True,
              help="Count a price for each pair of neighbouring chord fingers, for the fingers of two single "
                   "notes with one between (each by interval) and for each note's finger by its place among the "
                   "notes around it on the training scores; with --no-counted they keep "
                   "their starting prices (hand-set: none).")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=None, help="Worker processes (default: all cores).")
@click.option("--quiet", "-q", is_flag=True, help="Print neither warnings nor progress.")
def fit(sources, output, hand_size, params_file, windows, search_pieces, search_rounds, validation, spread, robust,
        successions, succession_spread, counted, jobs, quiet):
    """Learn the cost weights from fingered scores (PIG files, fingered MusicXML) in SOURCES.

    SOURCES are files or folders. PIG pieces 001-030, the test set, are always left
    out. The human fingering of each window is contrasted with the other fingers
    the search could choose there, and the weights that make the human choices
    most probable are written to FILE.toml (docs/learning.md).

    \b
    Example:
      pianofinger fit ../shared/data/pig -o learned.toml
    """
    import pianofinger
    from pianofinger.evaluator.params import params_to_toml
    from pianofinger.learning.fit import fit_params, training_files
    from pianofinger.writers import write_atomic

    shown = show_progress() and not quiet

    def progress(stage, done, total):
        if shown:
            what = "Collecting windows" if stage == "windows" else "Searching"
            click.echo(f"\r{what}: {done}/{total} scores", err=True, nl=False)
            if done == total:
                click.echo(err=True)

    with warnings_to_stderr(quiet), user_errors():
        params = pianofinger.load_params(params_file) if params_file is not None else None
        files, skipped = training_files(sources)
        if skipped and not quiet:
            click.echo(f"Left out {skipped} files of the PIG test set (pieces 001-030)", err=True)
        result = fit_params(files, hand_size=hand_size, params=params, windows=windows, search_pieces=search_pieces,
                            search_rounds=search_rounds, validation=validation, spread=spread,
                            successions=successions, counted=counted, jobs=jobs, progress=progress,
                            **_given_options(robust, succession_spread))
        write_atomic(output, params_to_toml(result.params))
    click.echo(f"{'windows':<18} {'count':>6} {'loss':>7} {'median':>7} {'human cheapest':>15}")
    parts = [("training", "train", result.train_contrasts)]
    if result.validation_contrasts:
        parts.append(("held out", "validation", result.validation_contrasts))
    for name, part, count in parts:
        for label, measured in (("start", result.before), ("learned", result.after)):
            click.echo(f"{name + ', ' + label:<18} {count:>6} {measured[part + '_loss']:>7.3f} "
                       f"{measured[part + '_median']:>7.3f} {100 * measured[part + '_cheapest']:>14.1f}%")
    if result.search_contrasts:
        click.echo(f"{result.search_contrasts} of the training contrasts are runs where the search disagreed")
    click.echo(f"Learned from {len(result.train_files)} scores, {len(result.validation_files)} held out, "
               f"in {result.seconds:.0f} s; parameters in {output}")


def _given_options(robust: float | None, succession_spread: float | None) -> dict:
    """fit_params' keywords for the options given; those not given are left out, so the
    library's defaults apply.  --robust 0 means the plain mean loss (None)."""
    given = {}
    if robust is not None:
        given["robust"] = robust or None
    if succession_spread is not None:
        given["succession_spread"] = succession_spread
    return given
