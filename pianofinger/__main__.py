"""``python -m pianofinger``: the command line."""

from pianofinger.cli import main

main(prog_name="pianofinger")
