"""The GIF plumbing of the animations (workflows.figures.animate_snap, animate_unfolding): frames
from a matplotlib figure in which only some artists change, and a looping GIF written atomically
with its provenance.

The still part of a figure (ticks, labels, the traced curves) is drawn once; each frame draws only
the artists that change and those that lie above them (Blit). Drawing every frame whole cost 0.1 s
a frame, most of it the ticks and their labels laid out again.

The encoder quantises every frame to one palette (taken from a sample of the frames) and stores
each frame as its change from the one before (unchanged pixels transparent, nothing disposed).
imageio's default writer builds a palette per frame and stores whole frames: for the 111-frame
snap animation it took 17 s and 1.3 MB against 1.3 s and 0.7 MB, the frames decoding identical to
their quantised images (tests/test_figures_gif.py).
"""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np

from workflows.figures.style import output_path, provenance_text
from workflows.run.output import atomic_write
from workflows.run.provenance import relative

TRANSPARENT = 255        # the palette index of "as the frame before"; the colours use 0 … 254
PALETTE_SAMPLES = 8      # frames the palette is taken from, spread over the animation


class Blit:
    """Frames of `fig` in which only the artists `moving` change (their data, text or colour; not
    the axes' limits). Each frame redraws them and every artist of their axes drawn above the
    lowest of them, in the figure's own order (z-order, then insertion), on the still picture
    drawn once. The axes' ticks, tick labels and grid are part of the still picture, so they lie
    below the moving artists (in a full draw the grid, at z-order 1.5, lies above a filled patch)."""

    def __init__(self, fig, moving):
        from matplotlib.axis import Axis

        self.fig = fig
        # the style's constrained layout once, then fixed (the panels do not jitter as labels change)
        fig.canvas.draw()
        fig.set_layout_engine("none")
        self.layers = []
        for ax in dict.fromkeys(a.axes for a in moving):
            low = min(a.get_zorder() for a in moving if a.axes is ax)
            # Axes.draw's order: its children sorted stably by z-order
            children = sorted((c for c in ax.get_children() if c is not ax.patch and not isinstance(c, Axis)),
                              key=lambda c: c.get_zorder())
            self.layers += [c for c in children if c.get_zorder() >= low]
        for a in self.layers:
            a.set_animated(True)
        fig.canvas.draw()
        self.still = fig.canvas.copy_from_bbox(fig.bbox)

    def frame(self) -> np.ndarray:
        """The figure as it stands now, an (h, w, 3) uint8 RGB array."""
        canvas = self.fig.canvas
        canvas.restore_region(self.still)
        for a in self.layers:
            self.fig.draw_artist(a)
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()


def quantise(frames: list[np.ndarray]) -> tuple[list[np.ndarray], list[int]]:
    """Every frame as indices into one shared palette of TRANSPARENT colours (no dithering, so a
    still region stays the same index from frame to frame); the palette as a flat RGB list."""
    from PIL import Image

    step = max(1, len(frames) // PALETTE_SAMPLES)
    sample = Image.fromarray(np.concatenate(list(frames[::step]), axis=0))
    palette = sample.quantize(colors=TRANSPARENT, method=Image.Quantize.FASTOCTREE)
    indices = [np.asarray(Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE)) for f in frames]
    rgb = palette.getpalette()[:3 * TRANSPARENT]
    return indices, rgb + [0] * (3 * 256 - len(rgb))


def encode_gif(frames: list[np.ndarray], durations_ms, comment: str = "") -> bytes:
    """A looping GIF of `frames` ((h, w, 3) uint8 arrays of one size), each shown its duration."""
    from PIL import Image

    if not frames:
        raise ValueError("a GIF needs at least one frame")
    indices, palette = quantise(frames)
    images = []
    for k, q in enumerate(indices):
        delta = q.copy()
        if k:
            delta[q == indices[k - 1]] = TRANSPARENT
        im = Image.fromarray(delta, mode="P")
        im.putpalette(palette)
        images.append(im)
    buf = io.BytesIO()
    images[0].save(buf, format="GIF", save_all=True, append_images=images[1:], duration=list(durations_ms),
                   loop=0, transparency=TRANSPARENT, disposal=1, optimize=False, comment=comment)
    return buf.getvalue()


def save_gif(frames: list[np.ndarray], path: Path, sources: list[Path], durations_ms) -> None:
    """Write `frames` as a looping GIF atomically (or where -o says); its comment names the data
    files and the git revisions (like the PNG metadata of workflows.figures.style.save)."""
    meta = provenance_text(sources)
    data = encode_gif(frames, durations_ms, f"{meta['Software']}; source: {meta['Source']}; {meta['Comment']}")
    path = output_path(path)
    with atomic_write(Path(path), "wb") as fh:
        fh.write(data)
    print(f"wrote {relative(path)} ({len(frames)} frames, {len(data) / 1e6:.2f} MB)")
