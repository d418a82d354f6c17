"""Fingerings written as text: one group of fingers per onset, a chord's fingers from its lowest note up."""

from __future__ import annotations

import re

from pianofinger.errors import FingeringError

_GROUP = re.compile(r"\(([^()]*)\)|([^\s()]+)")


def parse_fingering(text: str) -> list[tuple[int, ...]]:
    """Parse ``"14 25 14 25"``, ``"(14)(25)(14)(25)"`` or ``"1,4 2,5"`` into finger groups.

    Returns
    -------
    list of tuple of int
        One tuple per onset group, fingers 1 (thumb) to 5 (little).

    Raises
    ------
    FingeringError
        If a character is not a finger 1-5 or the text holds no fingers.
    """
    groups = []
    for match in _GROUP.finditer(text):
        body = match.group(1) if match.group(1) is not None else match.group(2)
        digits = body.replace(",", "").replace(" ", "")
        if not digits or not all(c in "12345" for c in digits):
            raise FingeringError(f"expected fingers 1-5 in each group, got {match.group(0)!r}")
        groups.append(tuple(int(c) for c in digits))
    if not groups:
        raise FingeringError(f"expected at least one finger, got {text!r}")
    return groups


def format_fingering(groups) -> str:
    """Write finger groups as ``"14 25 3"`` (the inverse of :func:`parse_fingering`)."""
    return " ".join("".join(str(f) for f in group) for group in groups)
