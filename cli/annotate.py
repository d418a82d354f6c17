"""``pianofinger annotate``: write a finger on every note of a score."""

from __future__ import annotations

import os
from pathlib import Path

import click

import pianofinger
from pianofinger import Hand

from ._common import Progress, model_options, score_options, show_progress, user_errors, warnings_to_stderr

HANDS = {"both": (Hand.RIGHT, Hand.LEFT), "right": (Hand.RIGHT,), "left": (Hand.LEFT,)}


@click.command()
@click.argument("score", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), default=None,
              help="Where to write (default: <stem>.fingered.musicxml beside the score; .txt, PIG, for MIDI and PIG).")
@model_options
@click.option("--hands", type=click.Choice(list(HANDS)), default="both", show_default=True,
              help="Which hands to finger.")
@click.option("--alternatives", type=click.IntRange(0, 20), default=0, show_default=True, metavar="K",
              help="Also find the K next-best fingerings (in the --report).")
@click.option("--report", type=click.Path(path_type=Path, dir_okay=False), default=None, metavar="FILE.json",
              help="Also write a JSON report: every note's finger and cost share, totals, search statistics.")
@click.option("--ignore-existing", is_flag=True, help="Ignore fingers printed in the score instead of keeping them.")
@click.option("--jobs", "-j", type=click.IntRange(min=1), default=None,
              help="Processes: with 2, the hands of a long piece are searched at once (default: 2 on 2+ cores).")
@score_options
@click.option("--quiet", "-q", is_flag=True, help="Print neither warnings nor progress.")
def annotate(score, output, hand_size, params_file, hands, alternatives, report, ignore_existing, jobs, format_,
             tempo, split, quiet):
    """Decide a finger for every note of SCORE and write the fingered score.

    Fingers printed in the score are kept (unless --ignore-existing); notes
    one hand cannot play (a chord wider than its span, six notes at once) are
    left unfingered with a warning naming the measure.

    \b
    Example:
      pianofinger annotate fixtures/demo_minuet.musicxml -o minuet.fingered.musicxml
    """
    progress = Progress(str(score), show_progress() and not quiet)
    with warnings_to_stderr(quiet), user_errors():
        params = pianofinger.load_params(params_file) if params_file is not None else None
        try:
            result = pianofinger.annotate_file(
                score, output, format=format_, tempo=tempo, split=split, hands=HANDS[hands], hand_size=hand_size,
                params=params, alternatives=alternatives, respect_printed=not ignore_existing, report=report,
                progress=progress, jobs=jobs if jobs is not None else min(2, os.cpu_count() or 1),
            )
        finally:
            progress.close()
    click.echo(f"{score} -> {result.output}: {result.fingered} of {result.notes} notes fingered, "
               f"cost {result.cost:.1f}, {result.seconds:.1f} s")

