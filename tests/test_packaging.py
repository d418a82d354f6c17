"""The explicit package list in pyproject.toml matches the source tree (house style 4.3)."""

from __future__ import annotations

import tomllib
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def config() -> dict:
    with (ROOT / "pyproject.toml").open("rb") as handle:
        return tomllib.load(handle)


def test_packages_list_every_package_folder_and_the_cli():
    listed = config()["tool"]["setuptools"]["packages"]
    found = {
        ".".join(init.parent.relative_to(ROOT).parts)
        for init in (ROOT / "pianofinger").rglob("__init__.py")
    }
    assert len(listed) == len(set(listed)), "a package is listed twice"
    assert set(listed) == found | {"pianofinger.cli"}


def test_cli_is_mapped_from_the_top_level_folder():
    assert config()["tool"]["setuptools"]["package-dir"] == {"pianofinger.cli": "cli"}
    assert (ROOT / "cli" / "__init__.py").is_file()
    assert config()["project"]["scripts"] == {"pianofinger": "pianofinger.cli:main"}


def test_nothing_in_the_package_shadows_the_cli_mapping():
    assert not (ROOT / "pianofinger" / "cli.py").exists()
    assert not (ROOT / "pianofinger" / "cli").exists()
