"""Helpers for the command-line tests: a runner with stderr apart, and tiny MIDI files."""

from __future__ import annotations

from pathlib import Path

import mido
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


def _write_midi(path: Path, pitches=(60, 62, 64)) -> Path:
    """A one-track MIDI file of eighth notes at 120 quarter notes a minute."""
    song = mido.MidiFile(ticks_per_beat=480)
    track = mido.MidiTrack()
    song.tracks.append(track)
    for pitch in pitches:
        track.append(mido.Message("note_on", note=pitch, velocity=64, time=0))
        track.append(mido.Message("note_off", note=pitch, velocity=0, time=240))
    song.save(path)
    return path


@pytest.fixture(scope="session")
def write_midi():
    """``write_midi(path, pitches=(60, 62, 64)) -> path``: a tiny one-track MIDI file."""
    return _write_midi

