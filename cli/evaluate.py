"""``pianofinger evaluate``: the kinematic cost of a fingering you give."""

from __future__ import annotations

import json
from pathlib import Path

import click

import pianofinger
from pianofinger import FingeringError, Hand, load_piece, parse_fingering
from pianofinger.writers import write_atomic

from ._common import model_options, score_options, user_errors, warnings_to_stderr


@click.command()
@click.argument("score", type=click.Path(path_type=Path))
@click.option("--fingering", "fingering_text", required=True, metavar="TEXT",
              help='One group per onset, a chord from its lowest note up: "14 25", "(14)(25)" or "1,4 2,5".')
@click.option("--hand", "hand_name", type=click.Choice(["right", "left"]), default="right", show_default=True,
              help="The hand whose touches the fingering is for.")
@model_options
@score_options
@click.option("--json", "as_json", is_flag=True, help="Print a JSON document instead of text.")
@click.option("--motion", "motion_file", type=click.Path(path_type=Path, dir_okay=False), default=None,
              metavar="FILE.json", help="Also write the sampled motion of the hand (docs/motion.md).")
@click.option("--fps", type=click.FloatRange(min=1.0, max=1000.0), default=60.0, show_default=True,
              help="Frames per second of --motion.")
@click.option("--quiet", "-q", is_flag=True, help="Do not print warnings.")
def evaluate(score, fingering_text, hand_name, hand_size, params_file, format_, tempo, split, as_json, motion_file,
             fps, quiet):
    """Simulate one hand playing SCORE with a given fingering and print its cost.

    The cost is the time integral of the hand's discomfort (Kim's G); an
    infeasible fingering is a result, with the reason.

    \b
    Example:
      pianofinger evaluate fixtures/c_major_scale_rh.musicxml --fingering "1 2 3 1 2 3 4 5"
    """
    hand = Hand.parse(hand_name)
    with warnings_to_stderr(quiet), user_errors():
        piece = load_piece(score, format=format_, tempo=tempo, split=split)
        params = pianofinger.load_params(params_file) if params_file is not None else None
        touches = piece.touches(hand)
        if not touches:
            raise FingeringError(f"{score}: the {hand.value} hand has no notes")
        try:
            fingers = pianofinger.fingers_from_groups(touches, parse_fingering(fingering_text))
        except (FingeringError, ValueError) as err:
            raise click.BadParameter(str(err), param_hint="--fingering") from None
        result = pianofinger.evaluate_fingering(touches, fingers, hand, pianofinger.hand_model(hand_size), params,
                                                motion_fps=fps if motion_file is not None else None)
    if result.motion is not None:
        write_atomic(motion_file, json.dumps(result.motion.to_json()))
    if as_json:
        document = {"cost": result.cost if result.feasible else None, "feasible": result.feasible,
                    "reason": result.reason, "terms": result.terms if result.feasible else {}}
        click.echo(json.dumps(document, indent=1))
        return
    if not result.feasible:
        click.echo(f"infeasible: {result.reason}")
        return
    click.echo(f"cost: {result.cost:.4f}  ({hand.value} hand, {len(touches)} touches)")
    for name, value in result.terms.items():
        click.echo(f"  {name:<16} {value:10.4f}")
