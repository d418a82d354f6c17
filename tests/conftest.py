"""Shared test helpers: where the fixtures and the (never committed) PIG data live."""

from __future__ import annotations

import os
import warnings
from pathlib import Path

import pytest

# When a hypothesis test fails, its pytest plugin imports hypothesis.extra._patching (libcst ->
# typing_inspect -> mypy_extensions), which warns DeprecationWarning at import; with
# filterwarnings = error that turns a plain test failure into an INTERNALERROR of the whole run.
# Import it once here, with that warning silenced, so failures are reported as failures.
with warnings.catch_warnings():
    warnings.simplefilter("ignore", DeprecationWarning)
    try:
        import hypothesis.extra._patching  # noqa: F401
    except ImportError:
        pass

FIXTURES = Path(__file__).resolve().parents[1] / "fixtures"


def pig_dir() -> Path | None:
    """Return the PIG dataset folder ($PIANOFINGER_PIG_DIR or ../shared/data/pig), if present."""
    given = os.environ.get("PIANOFINGER_PIG_DIR")
    repo = Path(__file__).resolve().parents[1]
    folder = Path(given) if given else repo / ".." / "shared" / "data" / "pig"
    return folder.resolve() if (folder / "FingeringFiles").is_dir() else None


@pytest.fixture
def pig_folder() -> Path:
    """The PIG dataset folder; skips the test when it is absent."""
    folder = pig_dir()
    if folder is None:
        pytest.skip("PIG dataset not found (set PIANOFINGER_PIG_DIR)")
    return folder


@pytest.fixture
def fixtures() -> Path:
    """The folder of small scores shipped with the repository."""
    return FIXTURES
