"""JSON report: its content for a hand-built fingering, the file, and docs/report.md covering every key."""

from __future__ import annotations

import json
import re
from dataclasses import replace
from pathlib import Path

import pytest

from pianofinger import load_piece
from pianofinger.fingering import SearchStats
from pianofinger.writers.report import report_document, write_report

ROOT = Path(__file__).resolve().parents[2]
FIXTURES = ROOT / "fixtures"
HANDS = ("right", "left")


@pytest.fixture
def fingering(fingering_of):
    """demo_minuet (both hands) with stats, a warning, an alternative and an unfingered touch."""
    built = fingering_of(load_piece(FIXTURES / "demo_minuet.musicxml"), lambda t: None if t.index == 2 else 1)
    stats = SearchStats(expanded=10, generated=40, merged=5, pruned=2, skipped=7, pose_solves=30, pose_lookups=120,
                        seconds=1.23456)
    right = replace(built.right, stats=stats, warnings=("measure 1: D5 left unfingered: test",),
                    alternatives=(((2,) * len(built.right.touches), 9.5),))
    return replace(built, right=right)


def test_document(fingering):
    document = report_document(fingering, seconds=3.21049, hand_size="M")
    assert json.loads(json.dumps(document, allow_nan=False)) == document
    assert document["file"].endswith("demo_minuet.musicxml")
    assert (document["format"], document["hand_size"], document["seconds"]) == ("musicxml", "M", 3.21)
    piece = fingering.piece
    assert len(document["notes"]) == piece.note_count
    first, third = document["notes"][0], document["notes"][2]
    touch = piece.right[0]
    assert first == {
        "hand": "right", "index": 0, "part": touch.source.part, "measure": touch.source.measure,
        "note": touch.source.note, "pitch": touch.pitch, "name": "D5", "start": round(touch.start, 6),
        "end": round(touch.end, 6), "finger": 1, "cost": 0.01,
    }
    assert third["finger"] is None and document["notes"][len(piece.right)]["hand"] == "left"
    totals = document["totals"]
    assert totals["notes"] == piece.note_count and totals["fingered"] == piece.note_count - 2
    assert totals["right"]["fingered"] == len(piece.right) - 1
    assert totals["cost"] == pytest.approx(fingering.right.cost + fingering.left.cost)
    assert totals["right"]["cost"] + totals["left"]["cost"] == pytest.approx(totals["cost"])
    assert document["search"]["right"] == {
        "expanded": 10, "generated": 40, "merged": 5, "pruned": 2, "skipped": 7, "pose_solves": 30, "pose_lookups": 120,
        "seconds": 1.235, "cache_hit_rate": 0.75,
    }
    assert document["search"]["left"]["cache_hit_rate"] == 0.0
    assert document["warnings"] == ["right hand, measure 1: D5 left unfingered: test"]
    assert document["alternatives"] == {"right": [{"fingers": [2] * len(piece.right), "cost": 9.5}], "left": []}


def test_optional_fields_and_reader_warnings(fingering_of):
    document = report_document(fingering_of(load_piece(FIXTURES / "no_tempo.musicxml")))
    assert "hand_size" not in document and "seconds" not in document
    assert len(document["warnings"]) == 1 and "no tempo mark" in document["warnings"][0]


def test_non_finite_costs_are_null(fingering):
    broken = replace(fingering, left=replace(fingering.left, cost=float("inf")))
    document = report_document(broken)
    assert document["totals"]["left"]["cost"] is None and document["totals"]["cost"] is None
    json.dumps(document, allow_nan=False)


def test_write_report(fingering, tmp_path):
    output = tmp_path / "report.json"
    write_report(fingering, output, seconds=2.0, hand_size=19.5)
    text = output.read_text(encoding="utf-8")
    assert text.endswith("}\n")
    assert json.loads(text) == report_document(fingering, seconds=2.0, hand_size=19.5)
    assert [p.name for p in tmp_path.iterdir()] == ["report.json"]


def key_paths(value, prefix: str = ""):
    """Every key of a JSON document as a path: ``notes[].hand``, ``totals.<hand>.cost``."""
    if isinstance(value, dict):
        for key, item in value.items():
            name = "<hand>" if key in HANDS and prefix in ("totals", "search", "alternatives") else key
            path = f"{prefix}.{name}" if prefix else name
            yield path
            yield from key_paths(item, path)
    elif isinstance(value, list):
        for item in value:
            yield from key_paths(item, f"{prefix}[]")


def test_every_key_is_documented(fingering):
    documented = set(re.findall(r"^\| `([^`]+)` \|", (ROOT / "docs" / "report.md").read_text(encoding="utf-8"),
                                re.MULTILINE))
    keys = set(key_paths(report_document(fingering, seconds=1.0, hand_size="M")))
    assert keys - documented == set(), "keys missing from docs/report.md"
    assert documented - keys == set(), "docs/report.md documents keys the report does not have"


def test_the_example_has_every_key(fingering):
    text = (ROOT / "docs" / "report.md").read_text(encoding="utf-8")
    example = json.loads(re.search(r"^```json\n(.*?)^```", text, re.MULTILINE | re.DOTALL).group(1))
    assert set(key_paths(example)) == set(key_paths(report_document(fingering, seconds=1.0, hand_size="M")))
