"""Critical points of a path sampled at a fixed step (a peer without step control or extremum
location): the vertex of the parabola through the three samples around each extremum."""

from __future__ import annotations


def _extremum(y: list[float], i: int, others: list[list[float]] = ()) -> tuple[float, list[float]]:
    """Vertex of the parabola through samples i−1, i, i+1 (equally spaced), and the others there."""
    b, c = (y[i + 1] - y[i - 1]) / 2, (y[i + 1] - 2 * y[i] + y[i - 1]) / 2
    tau = -b / (2 * c) if c else 0.0
    tau = min(1.0, max(-1.0, tau))
    at = lambda z: z[i] + (z[i + 1] - z[i - 1]) / 2 * tau + (z[i + 1] - 2 * z[i] + z[i - 1]) / 2 * tau**2  # noqa: E731
    return at(y), [at(z) for z in others]


def _first_local(y: list[float], kind: str, start: int = 1) -> int | None:
    for i in range(max(start, 1), len(y) - 1):
        if (kind == "max" and y[i] >= y[i - 1] and y[i] > y[i + 1]) or \
           (kind == "min" and y[i] <= y[i - 1] and y[i] < y[i + 1]):
            return i
    return None


def critical_points_sampled(p: list[float], dv: list[float]) -> dict:
    """P_cr (first pressure maximum), the first volume maximum after it (snap-back), the first
    pressure minimum after P_cr, from samples equally spaced along the path (origin included)."""
    out = {"p_cr_kPa": None, "dV_cr_ml": None, "p_cr_sampled_kPa": None, "passed_limit_point": False,
           "snap_back": False, "dV_volume_max_ml": None, "p_at_volume_max_kPa": None, "p_min_after_snap_kPa": None}
    i = _first_local(p, "max")
    if i is None:
        return out
    pc, (vc,) = _extremum(p, i, [dv])
    out.update(p_cr_kPa=pc, dV_cr_ml=vc, p_cr_sampled_kPa=max(p[: i + 2]), passed_limit_point=True)
    j = _first_local(dv, "max", i)
    if j is not None:
        vm, (pm,) = _extremum(dv, j, [p])
        out.update(snap_back=True, dV_volume_max_ml=vm, p_at_volume_max_kPa=pm)
    k = _first_local(p, "min", i + 1)
    if k is not None:
        out["p_min_after_snap_kPa"] = _extremum(p, k)[0]
    return out
