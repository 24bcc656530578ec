"""Extrema of the load and the response along a traced path: the critical points.

`locate_between(follower, a, b)`: where dλ/ds (a limit point: P_cr, the pressure minimum after a
snap) or dr/ds (a snap-back: the volume maximum) changes sign between two accepted points a and b,
solve for the point of the path where it vanishes. The unknown is ρ, the (scaled) distance from a
along the path; each trial ρ is a corrector on the sphere |z − z_a| = ρ from the Hermite
interpolant of the step (value and tangent at both ends: an excellent predictor, 1–2 Newton
iterations), and the tangent there (from Newton's last factorisation) gives the sign of dλ/ds.
The next trial is the extremum of the Hermite cubic on the smallest bracket, which near the root
is Newton's step on dλ/ds = 0; it stops when that estimate moves by less than
`extremum_tolerance` (scaled arc length), and reports the bracket's Hermite extremum.

`locate_extrema(history, …)`: the same cubic through the accepted points only (no solve).
"""

from __future__ import annotations

from dataclasses import dataclass

from petsc4py import PETSc

from solvers.continuation.controls import ArcLength
from solvers.continuation.path import Correction, PathPoint, hermite, hermite_extremum, hermite_vector

MAX_SOLVES = 6
NAMES = {"lam": "load", "r": "response"}


@dataclass
class _Estimate:
    rho: float      # distance from a
    tau: float      # position in the bracket [0, 1]
    value: float
    other: float


def _estimate(lo: PathPoint, hi: PathPoint, rho_lo: float, rho_hi: float, key: str) -> _Estimate | None:
    other = "r" if key == "lam" else "lam"
    h = rho_hi - rho_lo
    tau = hermite_extremum(lo.value(key), hi.value(key), h * lo.slope(key), h * hi.slope(key))
    if tau is None:
        return None
    at = lambda k: hermite(lo.value(k), hi.value(k), h * lo.slope(k), h * hi.slope(k), tau)  # noqa: E731
    return _Estimate(rho_lo + tau * h, tau, at(key), at(other))


def locate_between(pf, a: PathPoint, b: PathPoint) -> list[dict]:
    """The extrema of λ and r between the accepted points a and b (usually none)."""
    out = []
    for key in ("lam", "r"):
        ga, gb = a.slope(key), b.slope(key)
        if ga == 0.0 or ga * gb > 0.0:
            continue
        out.append(_locate(pf, a, b, key))
    out.sort(key=lambda e: e["s"])
    return out


def equilibrium_in_step(pf, centre: PathPoint, rho: float, lo: PathPoint, hi: PathPoint, h: float, tau: float,
                        w_pred: PETSc.Vec | None = None) -> tuple[Correction, bool]:
    """The equilibrium of the path at (scaled) distance ρ from the accepted point `centre`: the
    Hermite interpolant of lo → hi (points of the path a length h apart, at its fraction tau) as
    the predictor, corrected on the sphere |z − z_centre| = ρ to the extremum Newton tolerance
    (tighter than the path's: near an extremum the slope being solved for is small). The follower's
    system is left at the result; returns (the correction, whether it converged to an admissible
    state). `w_pred`: the predictor's vector (default: the follower's scratch)."""
    w_pred = pf._work[0] if w_pred is None else w_pred
    hermite_vector(lo, hi, h, tau, w_pred)
    lam_pred = hermite(lo.lam, hi.lam, h * lo.t_lam, h * hi.t_lam, tau)
    result = pf.correct(ArcLength(centre, rho, pf.metric), w_pred, lam_pred, pf.cfg.extremum_newton_tolerance)
    return result, result.converged and pf.sys.admissible()[0]


def _locate(pf, a: PathPoint, b: PathPoint, key: str) -> dict:
    m, tol = pf.metric, pf.cfg.extremum_tolerance
    dw = b.w.copy()
    dw.axpy(-1.0, a.w)
    length = m.norm(dw, b.r - a.r, b.lam - a.lam)      # the chord of the step (its arc-length radius)
    dw.destroy()
    lo, hi, rho_lo, rho_hi = a, b, 0.0, length
    estimate = _estimate(lo, hi, rho_lo, rho_hi, key)
    method, solves, its, change = "hermite", 0, 0, None
    own: list[PathPoint] = []
    while estimate is not None and solves < MAX_SOLVES:
        rho = estimate.rho
        result, found = equilibrium_in_step(pf, a, rho, lo, hi, rho_hi - rho_lo, estimate.tau)
        solves += 1
        its += result.iterations
        if not found:
            break
        t_w = pf.b.duplicate()
        t_lam, t_r = pf.tangent_here(lo, t_w)
        c = PathPoint(pf.sys.w.x.petsc_vec.copy(), float(pf.sys.load.value), pf.sys.r(), a.s + rho, t_w, t_lam, t_r)
        own.append(c)
        if c.slope(key) * lo.slope(key) > 0.0:
            lo, rho_lo = c, rho
        else:
            hi, rho_hi = c, rho
        new = _estimate(lo, hi, rho_lo, rho_hi, key)
        if new is None:
            break
        change, estimate = abs(new.rho - rho), new
        if change <= tol:
            method = "fold solve"
            break
    for p in own:
        p.destroy()
    if estimate is None:    # no root of the cubic's slope in the step: take the better end
        end = a if (a.value(key) > b.value(key)) == (a.slope(key) > 0) else b
        estimate = _Estimate(end.s - a.s, 0.0, end.value(key), end.value("r" if key == "lam" else "lam"))
    lam, r = (estimate.value, estimate.other) if key == "lam" else (estimate.other, estimate.value)
    return {"of": NAMES[key], "kind": "max" if a.slope(key) > 0 else "min", "s": a.s + estimate.rho,
            "load": lam, "response": r, "after_step": a.step, "method": method, "solves": solves,
            "newton_its": its, "last_change": change}


def locate_extrema(history: list[dict], key: str, slope_key: str, others: dict[str, tuple[str, str]] | None = None):
    """Local extrema of history[key] along the path, located between accepted steps.

    Where the slope d(key)/ds (history[slope_key], exact at every accepted point from its
    tangent) changes sign between two steps, the cubic Hermite interpolant in s of the values
    and slopes at both ends gives the extremum to O(Δs⁴); `others` = {name: (value key, slope key)}
    are interpolated at the same s. Returns dicts with s, the value, kind ('max'/'min') and the
    interpolated others.
    """
    out = []
    others = others or {}
    for a, b in zip(history, history[1:]):
        ga, gb = a[slope_key], b[slope_key]
        if ga == 0.0 or ga * gb > 0.0:
            continue
        h = b["s"] - a["s"]
        if h <= 0.0:
            continue
        f0, f1, d0, d1 = a[key], b[key], ga * h, gb * h
        tau = hermite_extremum(f0, f1, d0, d1)
        if tau is None:
            continue
        rec = {"s": a["s"] + tau * h, key: hermite(f0, f1, d0, d1, tau), "kind": "max" if ga > 0 else "min",
               "after_step": a["step"]}
        for name, (vk, sk) in others.items():
            rec[name] = hermite(a[vk], b[vk], a[sk] * h, b[sk] * h, tau)
        out.append(rec)
    return out
