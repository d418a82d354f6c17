"""``pianofinger touches``: show the key touches read from a score."""

from __future__ import annotations

import json
from pathlib import Path

import click

from pianofinger import Hand, load_piece, touches_as_dicts

from ._common import score_options, user_errors, warnings_to_stderr


@click.command()
@click.argument("score", type=click.Path(path_type=Path))
@score_options
@click.option("--json", "as_json", is_flag=True, help="Print a JSON document instead of a table.")
@click.option("--quiet", "-q", is_flag=True, help="Do not print warnings.")
def touches(score: Path, format_, tempo, split, as_json: bool, quiet: bool) -> None:
    """Print the key touches of both hands of SCORE.

    \b
    Example:
      pianofinger touches fixtures/demo_minuet.musicxml --json
    """
    with warnings_to_stderr(quiet), user_errors():
        piece = load_piece(score, format=format_, tempo=tempo, split=split)
    if as_json:
        document = {"hands": {hand.value: touches_as_dicts(piece.touches(hand)) for hand in Hand}}
        click.echo(json.dumps(document, indent=1))
        return
    click.echo(f"{piece.path}: {piece.title or '(untitled)'}, {piece.format}, tempo from {piece.tempo_source}")
    for hand in Hand:
        rows = piece.touches(hand)
        click.echo(f"\n{hand.value} hand: {len(rows)} touch{'es' if len(rows) != 1 else ''}")
        click.echo(f"{'index':>5} {'group':>5} {'pitch':>5} {'name':<5} {'start s':>9} {'end s':>9} "
                   f"{'inten.':>6} {'liais.':>6} {'meas.':>5} {'finger':>6}")
        for row in touches_as_dicts(rows):
            click.echo(
                f"{row['index']:>5} {row['group']:>5} {row['pitch']:>5} {row['name']:<5} "
                f"{row['start']:>9.3f} {row['end']:>9.3f} {row['intensity']:>6.2f} "
                f"{row['liaison']:>6.2f} {_blank(row['measure']):>5} {_blank(row['finger']):>6}"
            )


def _blank(value) -> str:
    return "" if value is None else str(value)
