"""``pianofinger animate``: the hands playing on the keyboard, in 3D (Kim, Figure 2)."""

from __future__ import annotations

from pathlib import Path

import click

from ._common import model_options, score_options, show_progress, user_errors, warnings_to_stderr
from .plot import check_output, describe, drawing_options, prepare_drawing


@click.command()
@click.argument("score", type=click.Path(path_type=Path))
@click.option("-o", "--output", type=click.Path(path_type=Path, dir_okay=False), default=None,
              help="Where to write: .mp4 (needs ffmpeg), .gif or .html, a player in one file (default: "
                   "<stem>.animation.gif beside the score); with --snapshot a .png (default <stem>.snapshot.png).")
@drawing_options
@click.option("--fps", type=click.FloatRange(min=1.0, max=120.0), default=30.0, show_default=True, metavar="N",
              help="Frames per second.")
@click.option("--snapshot", type=float, default=None, metavar="SECONDS",
              help="Write one picture of the hands at this time (s from the start of the piece) instead.")
@model_options
@score_options
@click.option("--quiet", "-q", is_flag=True, help="Print neither warnings nor progress.")
def animate(score, output, measures, hand_name, fingering_text, fps, snapshot, hand_size, params_file, format_,
            tempo, split, quiet):
    """Animate the hands playing SCORE on the keyboard, or draw them at one instant.

    The keys go down under the fingers that play them; fingertips are
    coloured by state as in `pianofinger plot`.  The fingering is chosen as
    for `plot`.

    \b
    Example:
      pianofinger animate fixtures/bach_invention_opening.musicxml --measures 1 --fps 15 -o bach.gif
    """
    from pianofinger.drawing import ANIMATION_SUFFIXES

    if snapshot is not None:
        check_output(output, (".png",))
        output = output or score.with_name(f"{score.stem}.snapshot.png")
    else:
        check_output(output, ANIMATION_SUFFIXES)
        output = output or score.with_name(f"{score.stem}.animation.gif")
        if output.suffix.lower() == ".mp4":
            from pianofinger.animation import require_ffmpeg

            with user_errors():
                require_ffmpeg()  # before the work, not after it
    with warnings_to_stderr(quiet), user_errors():
        drawing = prepare_drawing(score, hand_name, fingering_text, measures, hand_size, params_file, format_,
                                  tempo, split, fps, quiet)
        from pianofinger import animation

        begin, end = drawing.span
        if snapshot is not None:
            if not begin - 1e-9 <= snapshot <= end + 1e-9:
                raise click.BadParameter(
                    f"{snapshot:g} s is outside the passage drawn, {begin:.2f} s to {end:.2f} s",
                    param_hint="--snapshot")
            animation.snapshot(drawing.motions, snapshot, output, drawing.measures, drawing.title)
            click.echo(f"{score} -> {output}: {describe(drawing)} at {snapshot:g} s")
            return
        total = len(animation.frame_times(drawing.motions, fps))
        if show_progress() and not quiet:
            with click.progressbar(length=total, label="Rendering", file=click.get_text_stream("stderr")) as bar:
                frames = animation.render(drawing.motions, output, fps, drawing.measures, drawing.title,
                                          progress=lambda done, total: bar.update(1))
        else:
            frames = animation.render(drawing.motions, output, fps, drawing.measures, drawing.title)
    click.echo(f"{score} -> {output}: {describe(drawing)}, {frames} frames at {fps:g} fps, "
               f"{begin:.2f} s to {end:.2f} s")
