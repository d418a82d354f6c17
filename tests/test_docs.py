"""docs/cli.md keeps up with the commands: sections, options, JSON keys and examples."""

from __future__ import annotations

import re
import shlex
from pathlib import Path

import pytest
from click.testing import CliRunner

from pianofinger import Hand, Touch, touches_as_dicts
from pianofinger.cli import main

ROOT = Path(__file__).resolve().parents[1]
CLI_MD = (ROOT / "docs" / "cli.md").read_text(encoding="utf-8")
HEADING = re.compile(r"^## pianofinger (\S+)\s*$", re.MULTILINE)


def section(name: str) -> str:
    """The text of ``## pianofinger <name>`` up to the next level-2 heading."""
    match = re.search(rf"^## pianofinger {re.escape(name)}\s*$(.*?)(?=^## |\Z)", CLI_MD, re.MULTILINE | re.DOTALL)
    assert match, f"docs/cli.md has no '## pianofinger {name}' section"
    return match.group(1)


def examples() -> list[tuple[str, str]]:
    """Fenced blocks that start with ``$ pianofinger ...``: (command line, expected stdout)."""
    found = []
    for block in re.findall(r"^```\n(.*?)^```", CLI_MD, re.MULTILINE | re.DOTALL):
        first, _, rest = block.partition("\n")
        if first.startswith("$ pianofinger "):
            found.append((first[2:], rest))
    return found


@pytest.mark.parametrize("name", sorted(main.commands))
def test_every_command_has_a_section_and_help(name):
    command = main.commands[name]
    assert (command.help or "").strip(), f"command {name} has no help text"
    assert f"pianofinger {name}" in section(name)  # at least a synopsis


def test_every_section_names_a_real_command():
    assert set(HEADING.findall(CLI_MD)) == set(main.commands)


@pytest.mark.parametrize("name", sorted(main.commands))
def test_every_option_is_documented_in_its_section(name):
    text = section(name)
    for param in main.commands[name].params:
        if param.param_type_name == "option":
            names = [*param.opts, *param.secondary_opts]
        else:
            names = [param.human_readable_name]  # an argument, as the synopsis spells it
        for option in names:
            assert f"`{option}`" in text, f"{option} of {name} is not in docs/cli.md"


def test_every_json_key_of_a_touch_is_documented():
    keys = touches_as_dicts([Touch(0, 60, 0.0, 0.5, 0.6, 0.5, Hand.RIGHT)])[0]
    rows = set(re.findall(r"^\| `(\w+)` \|", section("touches"), re.MULTILINE))
    assert set(keys) <= rows


@pytest.mark.parametrize(("command", "expected"), examples(), ids=[e[0] for e in examples()])
def test_examples_match_what_the_program_prints(command, expected, monkeypatch):
    monkeypatch.chdir(ROOT)  # the examples are written to run from the repository root
    result = CliRunner().invoke(main, shlex.split(command)[1:])
    assert result.exit_code == 0, result.output
    printed = [line.rstrip() for line in result.stdout.splitlines()]  # the table pads its last column
    assert printed == expected.splitlines()


def test_there_are_examples():
    assert len(examples()) >= 2
