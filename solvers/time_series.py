"""Reading a time series: level crossings (Hermite, with the rates when they are known) and the
periods of its strongest spectral peaks. Plain numpy: it runs after every step."""

from __future__ import annotations

import math

import numpy as np


def first_crossing(t: np.ndarray, y: np.ndarray, level: float = 0.0, v: np.ndarray | None = None) -> float | None:
    """First time y(t) reaches `level`, or None. Without rates: the first sign change of
    y − level, by linear interpolation. With the rates v = dy/dt at the samples: the first root
    of the cubic Hermite interpolant of (y, v) on each interval, so a dip below the level between
    two samples counts as well and the crossing does not depend on the step at first order."""
    t, y = np.asarray(t, float), np.asarray(y, float) - level
    if len(t) < 2:
        return None
    if v is None:
        s = np.sign(y)
        idx = np.flatnonzero(s[1:] * s[:-1] <= 0)
        idx = idx[(s[idx] != 0) | (s[idx + 1] != 0)]
        if idx.size == 0:
            return None
        k = idx[0]
        if y[k + 1] == y[k]:
            return float(t[k])
        return float(t[k] + -y[k] * (t[k + 1] - t[k]) / (y[k + 1] - y[k]))
    v = np.asarray(v, float)
    for k in range(len(t) - 1):
        root = hermite_root(t[k], t[k + 1], y[k], y[k + 1], v[k], v[k + 1])
        if root is not None:
            return root
    return None


def hermite_root(t0: float, t1: float, y0: float, y1: float, v0: float, v1: float) -> float | None:
    """The first root in [t0, t1] of the cubic with values y0, y1 and slopes v0, v1 at the ends:
    the cubic is split at its interior extrema into monotone pieces, and the first piece whose
    ends differ in sign is bisected (plain Python: this runs after every step)."""
    if y0 == 0.0:
        return float(t0)
    h = t1 - t0
    m0, m1 = h * v0, h * v1
    # p(s) = y0 + m0 s + c2 s² + c3 s³ on s ∈ [0, 1]
    c3, c2 = 2 * (y0 - y1) + m0 + m1, 3 * (y1 - y0) - 2 * m0 - m1

    def p(s):
        return y0 + s * (m0 + s * (c2 + s * c3))

    # p'(s) = 3 c3 s² + 2 c2 s + m0: its roots in (0, 1) bound the monotone pieces
    qa, qb, qc = 3 * c3, 2 * c2, m0
    ext = []
    if qa != 0.0:
        disc = qb * qb - 4 * qa * qc
        if disc > 0.0:
            r = math.sqrt(disc)
            ext = sorted(((-qb - r) / (2 * qa), (-qb + r) / (2 * qa)))
    elif qb != 0.0:
        ext = [-qc / qb]
    knots = [0.0] + [s for s in ext if 0.0 < s < 1.0] + [1.0]
    for a, b in zip(knots[:-1], knots[1:]):
        pa, pb = p(a), p(b)
        if pb == 0.0 and pa != 0.0:
            return float(t0 + b * h)
        if (pa < 0.0) != (pb < 0.0):
            for _ in range(60):
                mid = 0.5 * (a + b)
                if (p(mid) < 0.0) == (pa < 0.0):
                    a = mid
                else:
                    b = mid
            return float(t0 + 0.5 * (a + b) * h)
    return None


def fft_periods(t: np.ndarray, y: np.ndarray, n: int = 3) -> list[float]:
    """Periods of the n strongest peaks of the spectrum of y − mean (window = the run), among
    those with at least two cycles in the window: the lowest bin's "period" is the window's own
    length, which a drift or a slow mode fills whatever the signal's periods are."""
    if len(t) < 8:
        return []
    # (resampled onto an even grid: an adaptive run's steps vary)
    t_even = np.linspace(t[0], t[-1], len(t))
    y = np.interp(t_even, t, y)
    dt = float(t_even[1] - t_even[0])
    spec = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(len(y))))
    freq = np.fft.rfftfreq(len(y), dt)
    peaks = [i for i in range(2, len(spec) - 1) if spec[i] >= spec[i - 1] and spec[i] >= spec[i + 1]]
    peaks.sort(key=lambda i: -spec[i])
    return [float(1.0 / freq[i]) for i in peaks[:n] if freq[i] > 0]
