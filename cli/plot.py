"""``pianofinger plot``: every fingertip's height against time (Kim, Figure 1), coloured by state."""

from __future__ import annotations

from pathlib import Path

import click

from pianofinger import FingeringError, Hand

from ._common import Progress, model_options, score_options, show_progress, user_errors, warnings_to_stderr

HANDS = {"both": (Hand.RIGHT, Hand.LEFT), "right": (Hand.RIGHT,), "left": (Hand.LEFT,)}


class MeasureRange(click.ParamType):
    """``3`` or ``1-4``: the measures to draw, as printed in the score."""

    name = "A-B"

    def convert(self, value, param, ctx):
        if isinstance(value, tuple):
            return value
        from pianofinger.drawing import parse_measures

        try:
            return parse_measures(value)
        except ValueError as err:
            self.fail(str(err), param, ctx)


def drawing_options(func):
    """The options ``plot`` and ``animate`` share: what to draw and with which fingering."""
    func = click.option("--fingering", "fingering_text", default=None, metavar="TEXT",
                        help='Draw this fingering (one hand: needs --hand right or left), one group per onset: '
                             '"14 25" or "(14)(25)".')(func)
    func = click.option("--hand", "hand_name", type=click.Choice(list(HANDS)), default="both", show_default=True,
                        help="The hands to draw.")(func)
    func = click.option("--measures", type=MeasureRange(), default=None,
                        help="Draw only these measures, as printed in the score: 3 or 1-4.")(func)
    return func


def check_output(output: Path | None, suffixes, param_hint: str = "'-o' / '--output'") -> None:
    """Usage error unless ``output`` is None or ends in one of ``suffixes``."""
    if output is not None and output.suffix.lower() not in suffixes:
        raise click.BadParameter(f"expected a file ending in {', '.join(suffixes)}, got {output.name!r}",
                                 param_hint=param_hint)


def prepare_drawing(score, hand_name, fingering_text, measures, hand_size, params_file, format_, tempo, split, fps,
                    quiet):
    """Load the score, choose the fingering and simulate the hands: a :class:`pianofinger.drawing.Drawing`.

    Runs inside the caller's ``warnings_to_stderr`` and ``user_errors`` blocks.
    """
    import pianofinger
    from pianofinger.drawing import prepare

    hands = HANDS[hand_name]
    if fingering_text is not None and len(hands) != 1:
        raise click.UsageError("--fingering is for one hand: add --hand right or --hand left")
    piece = pianofinger.load_piece(score, format=format_, tempo=tempo, split=split)
    params = pianofinger.load_params(params_file) if params_file is not None else None
    progress = Progress(f"{score}: searching", show_progress() and not quiet)
    try:
        return prepare(piece, hands, measures=measures, fingering=fingering_text,
                       model=pianofinger.hand_model(hand_size), params=params, fps=fps, progress=progress)
    except FingeringError as err:
        raise click.BadParameter(str(err), param_hint="--fingering") from None
    finally:
        progress.close()


def describe(drawing) -> str:
    """``right hand (printed fingering), left hand (searched fingering)``."""
    return ", ".join(f"{hand.value} hand ({drawing.sources[hand]} fingering)" for hand in drawing.motions)


@click.command()
@click.argument("score", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), default=None,
              help="Where to write: .png, .svg or .pdf (default: <stem>.heights.png beside the score).")
@drawing_options
@model_options
@score_options
@click.option("--quiet", "-q", is_flag=True, help="Print neither warnings nor progress.")
def plot(score, output, measures, hand_name, fingering_text, hand_size, params_file, format_, tempo, split, quiet):
    """Plot the height of every fingertip against time while the hands play SCORE.

    One row per finger, coloured by the finger's state (green idle, red
    prefly/postfly, cyan push/pull, blue sound-generate), each key touch
    labelled with its pitch, a dashed line at each measure.  The fingering is
    --fingering, else the score's own if every note carries a finger, else a
    fresh search.

    \b
    Example:
      pianofinger plot fixtures/bach_invention_opening.musicxml --hand right -o bach.png
    """
    from pianofinger.drawing import PLOT_SUFFIXES

    check_output(output, PLOT_SUFFIXES)
    output = output or score.with_name(f"{score.stem}.heights.png")
    with warnings_to_stderr(quiet), user_errors():
        drawing = prepare_drawing(score, hand_name, fingering_text, measures, hand_size, params_file, format_,
                                  tempo, split, 60.0, quiet)
        from pianofinger.plotting import plot_fingertip_heights, save_figure

        figure = plot_fingertip_heights(drawing.motions, drawing.measures, drawing.title)
        save_figure(figure, output)
    begin, end = drawing.span
    click.echo(f"{score} -> {output}: {describe(drawing)}, {begin:.2f} s to {end:.2f} s")
