"""Kim's Figure 1 for a whole passage: every fingertip's height against time, coloured by state.

One panel per hand (right on top), five rows per panel, one finger each, in
the order of the keyboard read from the top: the right hand's little finger
first, the left hand's thumb first.  Every row is one line (a LineCollection)
whose segments take the colour of the finger's state, as in the paper's
animation (green idle, red prefly/postfly, cyan push/pull, blue
sound-generate).  Heights are the fingertip's z in millimetres above the white
key tops at rest; a black key's top is at 12 mm and a key is fully down 10 mm
(white) or 8 mm (black) below its top.

matplotlib is imported inside the functions, with its object-oriented API
only (no pyplot state): ``import pianofinger`` stays light.
"""

from __future__ import annotations

import numpy as np

from pianofinger.evaluator.states import STATE_NAMES
from pianofinger.keyboard import key_top_z
from pianofinger.touches import Hand, pitch_name

#: Colour of each finger state (Kim, Figure 2 caption).
STATE_COLORS = {
    "idle": "#2ca02c",
    "prefly": "#e3342f",
    "push": "#00b8d4",
    "sound-generate": "#1f3fbf",
    "pull": "#00b8d4",
    "postfly": "#e3342f",
}
#: The legend: one entry per colour.
LEGEND = (("idle", "idle"), ("prefly / postfly", "prefly"), ("push / pull", "push"),
          ("sound-generate", "sound-generate"))
FINGER_NAMES = {1: "thumb", 2: "index", 3: "middle", 4: "ring", 5: "little"}
#: Rows of a panel, top to bottom: higher keys above, as on the page and the keyboard.
ROW_ORDER = {Hand.RIGHT: (5, 4, 3, 2, 1), Hand.LEFT: (1, 2, 3, 4, 5)}

_STATE_RGBA = None


def state_rgba() -> np.ndarray:
    """RGBA of each state, shape (6, 4), in the order of ``STATE_NAMES``."""
    global _STATE_RGBA
    if _STATE_RGBA is None:
        from matplotlib.colors import to_rgba_array

        _STATE_RGBA = to_rgba_array([STATE_COLORS[name] for name in STATE_NAMES])
    return _STATE_RGBA


def finger_segments(motion, finger: int) -> tuple[np.ndarray, np.ndarray]:
    """The line of one finger: segments (n-1, 2, 2) of (s, mm) and the state of each segment.

    Segment *i* joins frames *i* and *i* + 1 and takes the state of frame *i*.
    """
    t = motion.times
    z = motion.tips[:, finger - 1, 2] * 1000.0
    points = np.column_stack([t, z])
    segments = np.stack([points[:-1], points[1:]], axis=1)
    return segments, motion.states[:-1, finger - 1]


def plot_fingertip_heights(motions: dict, measures=None, title: str | None = None):
    """Draw the fingertip heights of each hand against time.

    Parameters
    ----------
    motions : dict of Hand to Motion
        One or both hands; the right hand's panel is on top.
    measures : list of (int, float), optional
        Measure numbers and their start times (s): a dashed line at each.
    title : str, optional

    Returns
    -------
    matplotlib.figure.Figure
        With a FigureCanvasAgg attached, ready for ``savefig``.  Each finger's
        line is a LineCollection with gid ``"<hand>-finger-<n>"``; measure lines
        have gid ``"measure"``; touch labels gid ``"touch"``.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    hands = [h for h in (Hand.RIGHT, Hand.LEFT) if h in motions]
    if not hands:
        raise ValueError("expected the Motion of at least one hand")
    begin = min(motions[h].times[0] for h in hands)
    end = max(motions[h].times[-1] for h in hands)
    duration = end - begin
    low = min(-14.0, *(float(motions[h].tips[:, :, 2].min()) * 1000.0 - 3.0 for h in hands))
    high = max(30.0, *(float(motions[h].tips[:, :, 2].max()) * 1000.0 + 8.0 for h in hands))
    row_height = 0.62 + 0.012 * (high - low)
    width = float(np.clip(3.0 + 2.0 * duration, 9.0, 48.0))
    height = 1.3 + len(hands) * (5 * row_height + 0.7)
    fig = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(fig)
    # one grid for both hands (axes shared across subfigures would redraw the figure at every change)
    rows = [(hand, finger) for k, hand in enumerate(hands) for finger in ((None,) if k else ()) + ROW_ORDER[hand]]
    grid = fig.add_gridspec(len(rows), 1, height_ratios=[0.35 if f is None else 1.0 for _, f in rows])
    rgba = state_rgba()
    first_ax = None
    panel_axes: dict = {hand: [] for hand in hands}
    for index, (hand, finger) in enumerate(rows):
        if finger is None:
            continue  # the gap between the hands
        motion = motions[hand]
        ax = fig.add_subplot(grid[index], sharex=first_ax, sharey=first_ax)
        first_ax = first_ax or ax
        panel_axes[hand].append(ax)
        ax.axhspan(-10.0, 0.0, color="0.93", zorder=0, lw=0)  # the white keys' travel
        ax.axhline(0.0, color="0.6", lw=0.6, zorder=1)
        ax.axhline(12.0, color="0.6", lw=0.5, ls=":", zorder=1)  # black key tops
        segments, states = finger_segments(motion, finger)
        line = LineCollection(segments, colors=rgba[states], linewidths=2.0, capstyle="round", zorder=3)
        line.set_gid(f"{hand.value}-finger-{finger}")
        line.set_label(f"{hand.value} {finger}")
        ax.add_collection(line)
        for touch in motion.touches:
            if touch["finger"] != finger:
                continue
            top = key_top_z(touch["pitch"]) * 1000.0
            label = ax.annotate(pitch_name(touch["pitch"]), xy=(touch["start"], top), xytext=(1.5, 4.0),
                                textcoords="offset points", fontsize=7, color="0.15", zorder=4,
                                annotation_clip=False)
            label.set_gid("touch")
            ax.plot([touch["start"]], [top], marker="|", ms=6, color="0.25", zorder=4)
        for _, start in measures or ():
            ax.axvline(start, color="0.45", lw=0.8, ls="--", zorder=2, gid="measure")
        ax.set_ylabel(f"{finger} {FINGER_NAMES[finger]}", rotation=0, ha="right", va="center", fontsize=9)
        ax.tick_params(labelsize=8)
        ax.grid(axis="x", color="0.9", lw=0.5)
        if finger != ROW_ORDER[hand][-1]:
            ax.tick_params(labelbottom=False)
        else:
            ax.set_xlabel("time (s)")
    for hand in hands:
        top_ax = panel_axes[hand][0]
        for number, start in measures or ():
            if begin - 1e-9 <= start <= end:
                top_ax.annotate(f"m. {number}", xy=(start, 1.0), xycoords=("data", "axes fraction"),
                                xytext=(2, 2), textcoords="offset points", fontsize=8, color="0.3",
                                va="bottom", annotation_clip=False)
        top_ax.set_title(f"{hand.value.capitalize()} hand: fingertip height above the white key tops (mm); "
                         "grey band: a white key's travel, dotted: the black key tops", fontsize=10, loc="left",
                         pad=14)
    first_ax.set_xlim(begin, end)
    first_ax.set_ylim(low, high)
    handles = [Line2D([], [], color=STATE_COLORS[state], lw=3, label=label) for label, state in LEGEND]
    fig.legend(handles=handles, loc="outside lower center", ncol=4, fontsize=9, frameon=False)
    if title:
        fig.suptitle(title, x=0.01, ha="left", fontsize=12)
    return fig


def save_figure(fig, path, dpi: int = 100) -> None:
    """Write ``fig`` to ``path`` atomically, in the format of its suffix (.png, .svg, .pdf)."""
    from pathlib import Path

    from pianofinger.drawing import atomic_output

    with atomic_output(path) as temporary:
        fig.savefig(temporary, format=Path(path).suffix.lstrip(".").lower(), dpi=dpi, metadata=_metadata(path))


def _metadata(path) -> dict:
    """No creation date in the file, so that the same input gives the same bytes (PNG: no date anyway)."""
    from pathlib import Path

    suffix = Path(path).suffix.lower()
    if suffix == ".svg":
        return {"Date": None}
    if suffix == ".pdf":
        return {"CreationDate": None}
    return {}
