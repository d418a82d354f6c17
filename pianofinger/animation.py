"""The hands playing, in 3D: an animation (MP4, GIF, HTML player) and snapshots (Kim, Figure 2).

The scene is the keyboard in its own frame (docs/conventions.md), seen from the
player's side above the keys, cropped to the keys around the hands.  Keys are
boxes; a key goes down by the depth of its fingertip below the key's top while
its finger pushes, holds or releases it (push, sound-generate, pull).  Each
digit is a chain of lines from the wrist through its base and joints to the
tip, the palm a translucent polygon over the wrist and the digits' bases, and
the fingertips are dots coloured by state as in the height plot.

Rendering reuses one figure: every frame only moves the artists' data.
matplotlib is imported inside the functions (object-oriented API, no pyplot).
"""

from __future__ import annotations

import bisect
import shutil
from pathlib import Path

import numpy as np

from pianofinger.drawing import ANIMATION_SUFFIXES, atomic_output, measure_at
from pianofinger.errors import MissingDependencyError
from pianofinger.evaluator.states import STATE_NAMES
from pianofinger.keyboard import WHITE_KEY_PITCH, is_black, key_boxes, key_top_z
from pianofinger.touches import Hand

#: States in which a finger holds its key (the key follows the tip): push, sound-generate, pull.
HOLDING = tuple(STATE_NAMES.index(name) for name in ("push", "sound-generate", "pull"))
#: Camera: degrees above the keys, and an azimuth that puts the player's side (y < 0) toward the viewer,
#: a little from the right so that the fingers' curve shows (-90 would look straight along them).
ELEVATION, AZIMUTH = 40.0, -65.0
#: The camera's focal length: 1 / tan of half its field of view (2 is about 53 degrees).
FOCAL_LENGTH = 2.0
#: White keys shown beyond the outermost key played and point of the hands, each side.
MARGIN_KEYS = 3

HAND_COLOR = "#7a4a2e"
PALM_COLOR = "#e2b58f"
WHITE_COLOR, WHITE_DOWN_COLOR = "#fbfbf8", "#c9dcf2"
BLACK_COLOR, BLACK_DOWN_COLOR = "#262626", "#4d6488"
BACKGROUND = "#d9d9d9"


def require_ffmpeg() -> str:
    """The ffmpeg of :func:`find_ffmpeg`.

    Raises
    ------
    MissingDependencyError
        If there is none.
    """
    found = find_ffmpeg()
    if found is None:
        raise MissingDependencyError(
            "writing MP4 needs ffmpeg, which was not found: install it (apt-get install ffmpeg) or the "
            "imageio-ffmpeg package (pip install 'pianofinger[video]'), or write .gif or .html instead"
        )
    return found


def find_ffmpeg() -> str | None:
    """The ffmpeg to write MP4 with: the system's, else the one of the imageio-ffmpeg package, else None."""
    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg
    except ImportError:
        return None
    try:
        return imageio_ffmpeg.get_ffmpeg_exe()
    except RuntimeError:
        return None


def frame_times(motions: dict, fps: float) -> np.ndarray:
    """Times (s) of the frames of an animation of ``motions`` at ``fps``: their whole span."""
    begin = min(m.times[0] for m in motions.values())
    end = max(m.times[-1] for m in motions.values())
    return begin + np.arange(int(np.floor((end - begin) * fps + 1e-9)) + 1) / fps


def frame_index(motion, t: float) -> int:
    """The Motion's frame nearest to ``t``; before or after it, its first or last frame."""
    i = int(round((t - motion.times[0]) * motion.fps))
    return min(max(i, 0), len(motion.times) - 1)


def key_depressions(motion, frame: int, by_finger: dict | None = None) -> dict[int, float]:
    """How far each key held by the hand is down (m) at a frame: the tip's depth below the key's top.

    ``by_finger`` is :func:`touches_by_finger` of the Motion, when already at hand.
    """
    by_finger = touches_by_finger(motion) if by_finger is None else by_finger
    down: dict[int, float] = {}
    t = motion.times[frame] + 1e-9
    for d in range(5):
        if motion.states[frame, d] not in HOLDING:
            continue
        starts, pitches = by_finger[d + 1]
        k = bisect.bisect_right(starts, t) - 1  # the finger's latest touch started by now
        if k < 0:
            continue
        pitch = pitches[k]
        rest = key_top_z(pitch)
        depth = float(np.clip(rest - motion.tips[frame, d, 2], 0.0, rest - key_top_z(pitch, 1.0)))
        down[pitch] = max(down.get(pitch, 0.0), depth)
    return down


def touches_by_finger(motion) -> dict[int, tuple[list, list]]:
    """Per finger 1-5, the start times and pitches of its touches, in time order."""
    result = {}
    for finger in range(1, 6):
        mine = sorted((t["start"], t["pitch"]) for t in motion.touches if t["finger"] == finger)
        result[finger] = ([s for s, _ in mine], [p for _, p in mine])
    return result


class HandsScene:
    """One figure of the keyboard and the hands, redrawn for any time by :meth:`show`.

    Parameters
    ----------
    motions : dict of Hand to Motion
    measures : list of (int, float), optional
        Measure numbers and start times, for the readout.
    title : str, optional
    width : float, optional
        Figure width in inches (the height follows the scene's proportions); by default 8 for one
        hand, 10 for two.
    dpi : float
        Pixels per inch of every picture of the scene (fixed: the static layer is an image).
    """

    def __init__(self, motions: dict, measures=None, title: str | None = None, width: float | None = None,
                 dpi: float = 100.0):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from mpl_toolkits.mplot3d.art3d import Poly3DCollection

        from pianofinger.plotting import state_rgba

        if not motions:
            raise ValueError("expected the Motion of at least one hand")
        self.motions = {h: motions[h] for h in (Hand.RIGHT, Hand.LEFT) if h in motions}
        width = width or (8.0 if len(self.motions) == 1 else 10.0)
        self.measures = list(measures or ())
        self._rgba = state_rgba()
        self._by_finger = {hand: touches_by_finger(m) for hand, m in self.motions.items()}
        lo, hi = self._bounds()
        boxes = key_boxes()
        shown = boxes[(boxes[:, 2] > lo[0]) & (boxes[:, 1] < hi[0])]
        self.pitches = shown[:, 0].astype(int)
        self._black = np.array([is_black(p) for p in self.pitches])
        self._faces = [_box_faces(box, black) for box, black in zip(shown, self._black, strict=True)]
        self._face_colors = [_face_colors(black, False) for black in self._black]
        self._face_colors_down = [_face_colors(black, True) for black in self._black]
        extent = hi - lo
        self.figure = fig = Figure(figsize=(width, width), dpi=dpi, facecolor=BACKGROUND)
        FigureCanvasAgg(fig)
        ax = fig.add_axes((0.0, 0.0, 1.0, 1.0), projection="3d")
        ax.patch.set_visible(False)  # the static layer below shows through
        self.axes = ax
        ax.computed_zorder = False  # the hands are always above the keys: draw them last
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_zlim(lo[2], hi[2])
        ax.set_box_aspect(tuple(extent))
        ax.view_init(elev=ELEVATION, azim=AZIMUTH)
        ax.set_proj_type("persp", focal_length=FOCAL_LENGTH)
        ax.set_axis_off()
        self._white_keys = Poly3DCollection([], edgecolors="#6b6b6b", linewidths=0.5, zorder=1)
        self._black_keys = Poly3DCollection([], edgecolors="#000000", linewidths=0.5, zorder=2)
        ax.add_collection3d(self._white_keys)
        ax.add_collection3d(self._black_keys)
        self._palms, self._bones, self._digits, self._tips = {}, {}, {}, {}
        for hand in self.motions:
            palm = Poly3DCollection([np.zeros((7, 3))], facecolors=PALM_COLOR, edgecolors=HAND_COLOR,
                                    linewidths=1.5, alpha=0.7, zorder=3)
            ax.add_collection3d(palm)
            self._palms[hand] = palm
            # wrist -> base of each digit (the metacarpals, inside the palm), then the digit itself
            self._bones[hand] = [ax.plot([], [], [], color=HAND_COLOR, lw=1.2, alpha=0.8, zorder=4)[0]
                                 for _ in range(5)]
            self._digits[hand] = [ax.plot([], [], [], color=HAND_COLOR, lw=4.0, marker="o", ms=3.5,
                                          solid_capstyle="round", zorder=5)[0] for _ in range(5)]
            self._tips[hand] = [ax.plot([], [], [], linestyle="none", marker="o", ms=7.5, mec="#202020",
                                        mew=0.6, zorder=6)[0] for _ in range(5)]
        self._show_keys({})
        self._fit(shown)
        top = 1.0 - 0.08 / fig.get_figheight()
        self._readout = fig.text(0.985, top, "", fontsize=10, va="top", ha="right", family="monospace")
        self._static_layer(shown, title)
        self._last_down: dict | None = None

    def _static_layer(self, shown: np.ndarray, title: str | None) -> None:
        """Draw what never changes (title, legend, the names of the Cs) once, into an image under the scene.

        Text is the dearest thing matplotlib draws; this saves most of a frame's time.
        """
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure
        from matplotlib.lines import Line2D

        from pianofinger.plotting import LEGEND, STATE_COLORS

        fig = self.figure
        width, height = fig.get_size_inches()
        layer = Figure(figsize=(width, height), dpi=fig.dpi)
        layer.patch.set_alpha(0.0)
        canvas = FigureCanvasAgg(layer)
        top = 1.0 - 0.08 / height
        if title:
            layer.text(0.015, top, title, fontsize=11, va="top", ha="left")
        handles = [Line2D([], [], linestyle="none", marker="o", ms=7, mec="#202020", mew=0.6,
                          mfc=STATE_COLORS[state], label=label) for label, state in LEGEND]
        layer.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
        cs = [box for box in shown if box[0] % 12 == 0]  # name every C under its front edge
        if cs:
            points = np.array([((b[1] + b[2]) / 2, 0.0, b[5]) for b in cs])
            pixels = self._to_pixels(points)
            for box, (px, py) in zip(cs, pixels, strict=True):
                layer.text(px / (width * fig.dpi), (py - 3) / (height * fig.dpi), f"C{int(box[0]) // 12 - 1}",
                           fontsize=7, color="#333333", ha="center", va="top")
        canvas.draw()
        image = np.asarray(canvas.buffer_rgba()).copy()
        fig.figimage(image, 0, 0, origin="upper", zorder=-1)

    def _to_pixels(self, points: np.ndarray) -> np.ndarray:
        """Display pixels of 3D points (m) as the axes are now (after a draw)."""
        from mpl_toolkits.mplot3d import proj3d

        ax = self.axes
        xs, ys, _ = proj3d.proj_transform(points[:, 0], points[:, 1], points[:, 2], ax.get_proj())
        return ax.transData.transform(np.column_stack([xs, ys]))

    def _fit(self, shown: np.ndarray) -> None:
        """Crop the empty margins mplot3d leaves: scale the axes so that the keys and every pose of the
        hands fill the figure's width (or its height, for a narrow scene) between the title and the legend.
        """
        fig, ax = self.figure, self.axes
        corners = np.array([[b[i], b[j], b[k]] for b in shown for i in (1, 2) for j in (3, 4) for k in (5, 6)])
        hands = [np.concatenate([m.points[::step].reshape(-1, 3), m.wrist[::step, :3]])
                 for m in self.motions.values() for step in [max(1, len(m.times) // 200)]]
        points = np.concatenate([corners, *hands])
        fig.canvas.draw()
        pixels = self._to_pixels(points)
        (x0, y0), (x1, y1) = pixels.min(axis=0), pixels.max(axis=0)
        dpi = fig.dpi
        width = fig.get_figwidth() * dpi
        side, top, bottom = 0.15 * dpi, 0.45 * dpi, 0.4 * dpi  # margins: title and readout above, legend below
        scale = (width - 2 * side) / (x1 - x0)
        height = scale * (y1 - y0) + top + bottom
        limit = (0.35 * width, 1.1 * width)
        if not limit[0] <= height <= limit[1]:
            height = float(np.clip(height, *limit))
            scale = min(scale, (height - top - bottom) / (y1 - y0))
        height = 2 * round(height / 2)  # even pixel sizes suit video encoders
        box = ax.get_position(original=False)  # the square mplot3d draws into, in figure fractions
        bx, by = box.x0 * width, box.y0 * fig.get_figheight() * dpi
        bw = box.width * width
        left = (width - scale * (x1 - x0)) / 2 - scale * (x0 - bx)
        lower = bottom + (height - top - bottom - scale * (y1 - y0)) / 2 - scale * (y0 - by)
        fig.set_size_inches(fig.get_figwidth(), height / dpi)
        ax.set_position((left / width, lower / height, scale * bw / width, scale * bw / height))
        fig.canvas.draw()  # lay the axes out anew, for _to_pixels

    def _bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """Corners of the box shown: the keys played and every hand point, plus a margin."""
        boxes = key_boxes()
        pitches = sorted({t["pitch"] for m in self.motions.values() for t in m.touches})
        rows = boxes[np.isin(boxes[:, 0], pitches)]
        points = np.concatenate([np.concatenate([m.points.reshape(-1, 3), m.wrist[:, :3]]) for m in
                                 self.motions.values()])
        margin = MARGIN_KEYS * WHITE_KEY_PITCH
        x0 = min(rows[:, 1].min(), points[:, 0].min()) - margin
        x1 = max(rows[:, 2].max(), points[:, 0].max()) + margin
        y0 = min(-0.03, points[:, 1].min() - 0.015)
        y1 = 0.155
        z0 = min(-0.03, points[:, 2].min() - 0.005)
        z1 = max(0.06, points[:, 2].max() + 0.01)
        return np.array([x0, y0, z0]), np.array([x1, y1, z1])

    def frame_times(self, fps: float) -> np.ndarray:
        """See :func:`frame_times`."""
        return frame_times(self.motions, fps)

    def show(self, t: float) -> None:
        """Put every artist where it is at time ``t`` (s)."""
        down: dict[int, float] = {}
        for hand, motion in self.motions.items():
            i = frame_index(motion, t)
            for pitch, depth in key_depressions(motion, i, self._by_finger[hand]).items():
                down[pitch] = max(down.get(pitch, 0.0), depth)
            self._show_hand(hand, motion, i)
        if down != self._last_down:
            self._show_keys(down)
            self._last_down = down
        measure = measure_at(self.measures, t)
        self._readout.set_text(f"t = {t:6.2f} s" + (f"   measure {measure}" if measure is not None else ""))

    @property
    def pressed(self) -> dict[int, float]:
        """The keys down now, by pitch: how far (m)."""
        return {p: d for p, d in (self._last_down or {}).items() if d > 0.0}

    @property
    def readout(self) -> str:
        """The time and measure shown."""
        return self._readout.get_text()

    def key_top(self, pitch: int) -> float:
        """The z (m) of a key's top as drawn now."""
        k = int(np.flatnonzero(self.pitches == pitch)[0])
        return float(self._drawn[k][:, :, 2].max())

    def _show_hand(self, hand, motion, i: int) -> None:
        wrist = motion.wrist[i, :3]
        points = motion.points[i]
        for d in range(5):
            base = points[d, 0]
            self._bones[hand][d].set_data_3d([wrist[0], base[0]], [wrist[1], base[1]], [wrist[2], base[2]])
            chain = points[d]
            self._digits[hand][d].set_data_3d(chain[:, 0], chain[:, 1], chain[:, 2])
        self._palms[hand].set_verts([palm_outline(wrist, points)])
        for d, marker in enumerate(self._tips[hand]):
            tip = points[d, 3]
            marker.set_data_3d([tip[0]], [tip[1]], [tip[2]])
            marker.set_markerfacecolor(self._rgba[motion.states[i, d]])

    def _show_keys(self, down: dict) -> None:
        white, black, white_colors, black_colors = [], [], [], []
        self._drawn = []
        for k, (pitch, faces, dark) in enumerate(zip(self.pitches, self._faces, self._black, strict=True)):
            depth = down.get(int(pitch), 0.0)
            moved = faces - np.array([0.0, 0.0, depth]) if depth else faces
            self._drawn.append(moved)
            colors = self._face_colors_down[k] if depth else self._face_colors[k]
            (black if dark else white).extend(moved)
            (black_colors if dark else white_colors).extend(colors)
        self._white_keys.set_verts(white)
        self._white_keys.set_facecolor(white_colors)
        self._black_keys.set_verts(black)
        self._black_keys.set_facecolor(black_colors)

    def png(self) -> bytes:
        """The figure as it is now, as PNG."""
        import io

        buffer = io.BytesIO()
        self.figure.savefig(buffer, format="png", dpi="figure", facecolor=BACKGROUND)
        return buffer.getvalue()


def palm_outline(wrist: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The back of the hand, shape (7, 3): the wrist's two sides, the thumb's base and the finger knuckles.

    The wrist is drawn as wide as 0.8 of the knuckles' breadth, across the hand.
    """
    knuckles = points[1:, 0]  # index ... little MCP
    across = knuckles[0] - knuckles[-1]
    half = 0.4 * across
    return np.vstack([wrist - half, wrist + half, points[0, 0], knuckles])


def _face_colors(black: bool, down: bool) -> list[str]:
    """Colours of the faces of :func:`_box_faces`: lit tops, shaded fronts and sides."""
    if black:
        top, side = (BLACK_DOWN_COLOR, "#2f3f58") if down else (BLACK_COLOR, "#050505")
        return [side, side, side, top]
    return [WHITE_DOWN_COLOR, "#a9bfdb"] if down else [WHITE_COLOR, "#dcdcd6"]


def _box_faces(box: np.ndarray, black: bool) -> np.ndarray:
    """The faces of a key box seen from the player's side above: top and front, and a black key's sides."""
    _, x0, x1, y0, y1, z0, z1 = box
    top = [(x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1)]
    front = [(x0, y0, z0), (x1, y0, z0), (x1, y0, z1), (x0, y0, z1)]
    if not black:
        return np.array([top, front])
    left = [(x0, y0, z0), (x0, y1, z0), (x0, y1, z1), (x0, y0, z1)]
    right = [(x1, y0, z0), (x1, y1, z0), (x1, y1, z1), (x1, y0, z1)]
    return np.array([left, right, front, top])


def snapshot(motions: dict, t: float, path, measures=None, title: str | None = None, dpi: int = 100,
             width: float | None = None) -> None:
    """Write the hands at time ``t`` (s) as a PNG to ``path``, atomically (Kim, Figure 2)."""
    scene = HandsScene(motions, measures, title, width=width, dpi=dpi)
    scene.show(t)
    with atomic_output(path) as temporary:
        temporary.write_bytes(scene.png())


def render(motions: dict, path, fps: float = 30.0, measures=None, title: str | None = None, progress=None,
           dpi: int = 80, width: float | None = None) -> int:
    """Write the animation of ``motions`` to ``path``: .mp4 (ffmpeg), .gif or .html (a player, self-contained).

    The file appears only when complete (a temporary file beside it is renamed).

    Parameters
    ----------
    progress : callable, optional
        Called as ``progress(done, total)`` after every frame.

    Returns
    -------
    int
        The number of frames written.

    Raises
    ------
    ValueError
        If the suffix is not one of :data:`~pianofinger.drawing.ANIMATION_SUFFIXES`.
    MissingDependencyError
        For MP4 when no ffmpeg is found.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in ANIMATION_SUFFIXES:
        raise ValueError(f"expected an animation file ending in {', '.join(ANIMATION_SUFFIXES)}, got {path.name!r}")
    writer = _writer(suffix, fps)
    scene = HandsScene(motions, measures, title, width=width, dpi=dpi)
    times = scene.frame_times(fps)
    with atomic_output(path) as temporary, writer.saving(scene.figure, temporary, scene.figure.dpi):
        for done, t in enumerate(times, start=1):
            scene.show(float(t))
            writer.grab_frame(facecolor=BACKGROUND)
            if progress is not None:
                progress(done, len(times))
    return len(times)


def _writer(suffix: str, fps: float):
    from matplotlib import animation

    if suffix == ".gif":
        return _gif_writer(fps)
    if suffix in (".html", ".htm"):
        return _html_writer(fps)
    ffmpeg = require_ffmpeg()

    class _FFMpeg(animation.FFMpegWriter):
        @classmethod
        def bin_path(cls):
            return ffmpeg

    # h264 in yuv420p (what players expect) needs even frame sizes
    return _FFMpeg(fps=fps, codec="h264", extra_args=["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2", "-preset", "veryfast"])


class _Paletted:
    """Frames of the figure as 8-bit palette images, on one palette made from the first frame plus every
    colour the scene can take (the states, the pressed keys): quick to map, and GIF/PNG files a third
    of the size of RGB ones."""

    def __init__(self):
        self._palette = None

    def frame(self, fig):
        from matplotlib.colors import to_rgb
        from PIL import Image

        from pianofinger.plotting import STATE_COLORS

        fig.canvas.draw()
        rgb = np.asarray(fig.canvas.buffer_rgba())[:, :, :3]
        if self._palette is None:
            colours = [*STATE_COLORS.values(), WHITE_DOWN_COLOR, BLACK_DOWN_COLOR, "#a9bfdb", "#2f3f58"]
            row = (np.array([to_rgb(c) for c in colours]) * 255).astype(np.uint8)
            strip = np.tile(row, (8, -(-rgb.shape[1] // len(row)), 1))[:, : rgb.shape[1]]
            self._palette = Image.fromarray(np.vstack([rgb, strip])).quantize(255, method=Image.Quantize.MEDIANCUT)
        return Image.fromarray(rgb).quantize(palette=self._palette, dither=Image.Dither.NONE)


def _gif_writer(fps: float):
    """A GIF writer that maps every frame onto the palette at once (:class:`_Paletted`): faster and far
    smaller in memory than matplotlib's PillowWriter, which keeps RGB frames and quantizes them at the end."""
    from matplotlib.animation import AbstractMovieWriter

    class GifWriter(AbstractMovieWriter):
        def setup(self, fig, outfile, dpi=None):
            super().setup(fig, outfile, dpi=dpi)
            self._frames = []
            self._paletted = _Paletted()

        def grab_frame(self, **savefig_kwargs):
            self._frames.append(self._paletted.frame(self.fig))

        def finish(self):
            # GIF delays are in 1/100 s: alternate them so that frame i still shows at i / fps
            ticks = np.round(np.arange(len(self._frames) + 1) * 100.0 / self.fps)
            self._frames[0].save(self.outfile, save_all=True, append_images=self._frames[1:],
                                 duration=[int(10 * d) for d in np.diff(ticks)], loop=0, optimize=False)

    return GifWriter(fps=fps)


def _html_writer(fps: float):
    """matplotlib's HTMLWriter (a JavaScript player with the frames inside), with palette PNG frames
    (:class:`_Paletted`), a third of the size of its own RGBA ones."""
    import base64
    import io

    from matplotlib.animation import HTMLWriter

    class PalettedHTMLWriter(HTMLWriter):
        def setup(self, fig, outfile, dpi=None, frame_dir=None):
            super().setup(fig, outfile, dpi, frame_dir)
            self._paletted = _Paletted()

        def grab_frame(self, **savefig_kwargs):
            if not hasattr(self, "_saved_frames"):  # a matplotlib that keeps its frames otherwise
                return super().grab_frame(**savefig_kwargs)
            buffer = io.BytesIO()
            self._paletted.frame(self.fig).save(buffer, format="PNG")
            self._saved_frames.append(base64.encodebytes(buffer.getvalue()).decode("ascii"))

    return PalettedHTMLWriter(fps=fps, embed_frames=True, default_mode="once")
