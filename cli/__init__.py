"""The ``pianofinger`` command line: a click group of thin commands over the library."""

from __future__ import annotations

import click

from pianofinger import __version__

from .animate import animate
from .annotate import annotate
from .batch import batch
from .benchmark import benchmark
from .evaluate import evaluate
from .fit import fit
from .plot import plot
from .touches import touches


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(__version__, prog_name="pianofinger")
def main() -> None:
    """Decide a finger for every note of a piano score, with a kinematic hand (after J. Kim)."""


main.add_command(touches)
main.add_command(evaluate)
main.add_command(annotate)
main.add_command(batch)
main.add_command(plot)
main.add_command(animate)
main.add_command(benchmark)
main.add_command(fit)

__all__ = ["main"]
