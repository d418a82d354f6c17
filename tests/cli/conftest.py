"""Helpers for the command-line tests: a runner with stderr apart, and a clean logger."""

from __future__ import annotations

import pytest
from click.testing import CliRunner


@pytest.fixture
def runner() -> CliRunner:
    """A CliRunner whose ``result.stdout`` and ``result.stderr`` are kept apart.

    click 8.2 separates them by default and dropped ``mix_stderr``; click 8.1 needs
    ``mix_stderr=False`` (pyproject allows click>=8.1).
    """
    try:
        return CliRunner(mix_stderr=False)
    except TypeError:
        return CliRunner()
