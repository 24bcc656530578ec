"""The animations' GIF encoder: one shared palette and frames stored as changes from the frame
before must decode to exactly the quantised frames, in order, with their durations and comment."""

import io

import numpy as np
from PIL import Image, ImageSequence

from workflows.figures.gif import TRANSPARENT, encode_gif, quantise


def _frames(n=6, h=40, w=64):
    """A still gradient background with a square that moves and changes colour."""
    y, x = np.mgrid[0:h, 0:w]
    base = np.stack([x * 255 // w, y * 255 // h, np.full_like(x, 128)], axis=-1).astype(np.uint8)
    out = []
    for k in range(n):
        f = base.copy()
        f[5:15, 4 + 8 * k:14 + 8 * k] = (200, 40 * k, 30)
        out.append(f)
    return out


def _decode(data):
    im = Image.open(io.BytesIO(data))
    frames = [np.asarray(f.convert("RGB")) for f in ImageSequence.Iterator(im)]
    durations = []
    for k in range(im.n_frames):
        im.seek(k)
        durations.append(im.info["duration"])
    return frames, durations, im


def test_frames_decode_to_their_quantised_images():
    frames = _frames()
    data = encode_gif(frames, [50, 60, 70, 80, 90, 1000], comment="provenance text")
    decoded, durations, im = _decode(data)
    indices, palette = quantise(frames)
    rgb = np.array(palette).reshape(-1, 3)
    assert len(decoded) == len(frames)
    for got, q in zip(decoded, indices):
        assert q.max() < TRANSPARENT             # the reserved index is never a colour
        np.testing.assert_array_equal(got, rgb[q])
    assert durations == [50, 60, 70, 80, 90, 1000]
    assert b"provenance text" in data


def test_quantisation_error_is_small_and_still_pixels_keep_their_index():
    frames = _frames()
    indices, palette = quantise(frames)
    rgb = np.array(palette).reshape(-1, 3)
    err = np.abs(rgb[indices[0]].astype(int) - frames[0]).mean()
    assert err < 8.0                              # of 255: a smooth gradient in 255 colours
    still = np.ones(frames[0].shape[:2], bool)
    still[0:20, :] = False                        # the band the square moves in
    for q in indices[1:]:
        np.testing.assert_array_equal(q[still], indices[0][still])
