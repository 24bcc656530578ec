"""The thesis' dome as plain numbers (no gmsh, no dolfinx): the ellipse, the validated dome
parameters with their derived points (Appendix A), and the full assembly's points P1…P9.

x radial, y on the axis, mid-surface x²/A² + y²/B² = 1; angles in degrees measured at the centre
from +y. The mesh builders (geometry.dome), the analytic models and the figures share it.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from parameters import CoupledParameterError, ParameterError, Range, check


def polar_radius(A: float, B: float, theta_deg: float) -> float:
    """(A.7): distance from the centre to the ellipse at polar angle θ from the axis."""
    th = math.radians(theta_deg)
    s, c = math.sin(math.pi / 2 - th), math.cos(math.pi / 2 - th)
    return A * B / math.sqrt(A**2 * s**2 + B**2 * c**2)


def ellipse_segment(A: float, B: float, theta_deg: float, angle: str, n: int = 1000):
    """Points of the ellipse from −θ to θ about the axis: `parametric` angle (the thesis' script:
    x = A cos t, y = B sin t, t ∈ [π/2 − θ, π/2 + θ]) or `polar` angle (A.7)."""
    th = math.radians(theta_deg)
    if angle == "parametric":
        t = np.linspace(np.pi / 2 - th, np.pi / 2 + th, n)
        return A * np.cos(t), B * np.sin(t)
    phi = np.linspace(-th, th, n)
    r = A * B / np.sqrt(A**2 * np.cos(phi) ** 2 + B**2 * np.sin(phi) ** 2)
    return r * np.sin(phi), r * np.cos(phi)


@dataclass(frozen=True)
class DomeGeometry:
    """Validated dome parameters (lengths in mm, angle in degrees) and derived points."""

    A: float
    B: float
    t: float
    theta: float

    def __post_init__(self):
        owner = "dome"
        check("A", self.A, Range.positive(), owner)
        check("B", self.B, Range.positive(), owner)
        check("t", self.t, Range.positive(), owner)
        check("theta", self.theta, Range.open(0.0, 180.0), owner)
        # an ellipse flatter than 1:50 leaves a practically empty range of opening angles
        if not self.B / 50.0 <= self.A <= 50.0 * self.B:
            rule = f"1/50 <= A/B <= 50 (here A/B = {self.A:g} mm / {self.B:g} mm = {self.A / self.B:.3g})"
            raise CoupledParameterError("A", {"A": (self.A, f"{rule}: A in [{self.B / 50:g}, {self.B * 50:g}] mm"),
                                              "B": (self.B, f"{rule}: B in [{self.A / 50:g}, {self.A * 50:g}] mm")},
                                        owner)
        least = min(self.A, self.B)
        if not 1e-4 * least <= self.t < 2.0 * least:
            # (below 1e-4·min(A, B) a solid model of the wall is not meaningful: use a shell model)
            for_t = f"a thickness in [1e-4·min(A, B), 2·min(A, B)) = [{1e-4 * least:g}, {2 * least:g})"
            for_axes = (f"1e-4·min(A, B) <= t < 2·min(A, B) (here t = {self.t:g} mm, min(A, B) = {least:g} mm): "
                        f"min(A, B) in ({self.t / 2:g}, {1e4 * self.t:g}] mm")
            raise CoupledParameterError("t", {"t": (self.t, for_t), "A": (self.A, for_axes), "B": (self.B, for_axes)},
                                        owner)
        if abs(self.y_base) >= self.B - self.t / 2:
            lo, hi = self.theta_range()
            rule = (f"an opening angle whose base plane cuts the inner surface: {lo:.4g}° < theta < {hi:.4g}° "
                    f"for A = {self.A:g}, B = {self.B:g}, t = {self.t:g}")
            # for A, B or t: the rule as it stands (the range of theta each would need is not closed-form)
            other = (f"A, B and t for which theta = {self.theta:g}° is an opening angle whose base plane cuts the "
                     f"inner surface (for A = {self.A:g}, B = {self.B:g}, t = {self.t:g}: {lo:.4g}° < theta < {hi:.4g}°)")
            raise CoupledParameterError("theta", {"theta": (self.theta, rule), "A": (self.A, other),
                                                  "B": (self.B, other), "t": (self.t, other)}, owner)

    @property
    def r_e(self) -> float:
        """(A.7): distance from the ellipse centre to the mid-surface at polar angle θ_i."""
        return polar_radius(self.A, self.B, self.theta)

    @property
    def y_base(self) -> float:
        return self.r_e * math.cos(math.radians(self.theta))

    def x_on_ellipse(self, offset: float, y: float) -> float:
        """x of the ellipse with semi-axes (A + offset, B + offset) at height y."""
        a, b = self.A + offset, self.B + offset
        return a * math.sqrt(max(0.0, 1.0 - (y / b) ** 2))

    @property
    def x_base_inner(self) -> float:
        return self.x_on_ellipse(-self.t / 2, self.y_base)

    @property
    def x_base_outer(self) -> float:
        return self.x_on_ellipse(+self.t / 2, self.y_base)

    @property
    def pole_outer(self) -> tuple[float, float]:
        return (0.0, self.B + self.t / 2)

    @property
    def height(self) -> float:
        """Height of the outer pole above the base plane."""
        return self.B + self.t / 2 - self.y_base

    def theta_range(self) -> tuple[float, float]:
        """Opening angles (degrees) for which the base plane cuts the inner ellipse."""
        return _theta_range(self.A, self.B, self.t)

    def meridian_length(self) -> float:
        """Length of the mid-surface meridian from the pole to the base (numerical quadrature)."""
        n = 2000
        phi_b = math.atan2(self.x_on_ellipse(0.0, self.y_base) / self.A, self.y_base / self.B)
        length, prev = 0.0, (0.0, self.B)
        for k in range(1, n + 1):
            phi = phi_b * k / n
            p = (self.A * math.sin(phi), self.B * math.cos(phi))
            length += math.dist(p, prev)
            prev = p
        return length

    def as_dict(self) -> dict:
        return {**asdict(self), "r_e": self.r_e, "y_base": self.y_base, "x_base_inner": self.x_base_inner,
                "x_base_outer": self.x_base_outer, "height": self.height}


def _y_base(A, B, theta_deg):
    return polar_radius(A, B, theta_deg) * math.cos(math.radians(theta_deg))


def _theta_range(A, B, t):
    lo = _bisect(lambda th: abs(_y_base(A, B, th)) - (B - t / 2), 1e-9, 90.0)
    hi = _bisect(lambda th: (B - t / 2) - abs(_y_base(A, B, th)), 90.0, 180.0 - 1e-9)
    return lo, hi


def _bisect(f, a, b, n=80):
    fa = f(a)
    for _ in range(n):
        m = 0.5 * (a + b)
        if (f(m) > 0) == (fa > 0):
            a, fa = m, f(m)
        else:
            b = m
    return 0.5 * (a + b)


# --- the thesis' full assembly (Appendix A) --------------------------------------------------
THETA_OUTER = 90.0   # the rigid outer cap's opening angle θ_o (the thesis fixes it)


def assembly_points(A: float, B: float, t: float, theta: float) -> dict:
    """Points P1…P9 and the derived sizes of the thesis' assembly (A.10–A.29).

    Reading of the extracted equations: the outer cap is a circle of radius R_o about (0, Δ), so
    its poles are P3, P4 = (0, Δ + R_o ∓ t_o/2) (the extraction prints B_i for R_o there);
    R_o is the larger root of (A.23), Δ = r_e cos θ_i − R_o cos θ_o (A.22), t_r = t_o = t_i/2
    (A.29), R_r = 1.05 x5 (A.28). Raises ParameterError unless θ_i < θ_o and y2 < y3 (A.27) and
    the ring's bottom still cuts the inner surface; a refusal naming theta says the opening
    angles the ring can be built at for this A, B, t (`ring_theta_range`).
    """
    g = DomeGeometry(A, B, t, theta)
    owner = "assembly"
    asm = _assembly(g)
    fault = _assembly_fault(g, asm)
    if fault == "theta_o":
        raise ParameterError("theta", theta, f"theta_i < theta_o = {THETA_OUTER:g}° (thesis A.27); {_ring_angles(g)}",
                             owner)
    if fault == "ring":
        raise ParameterError("theta", theta, "an opening angle whose ring (t_r = t/2 below the base plane) "
                             f"still cuts the inner surface; {_ring_angles(g)}", owner)
    if fault == "cap":
        # the cap's pole y3 = y_b + x6 moves with all four: named t here, theta (with the angles that fit)
        # on a command line that changed only theta (CoupledParameterError.naming)
        ys = f"y2 = {asm['points']['P2'][1]:.4g}, y3 = {asm['points']['P3'][1]:.4g}"
        rule = f"a geometry with y2 < y3 (thesis A.27): {ys}"
        angle = f"an opening angle at which the rigid cap's pole clears the dome's (y2 < y3, thesis A.27: {ys}); "
        raise CoupledParameterError("t", {"A": (A, rule), "B": (B, rule), "t": (t, rule),
                                          "theta": (theta, angle + _ring_angles(g))}, owner)
    return asm


def _assembly(g: DomeGeometry) -> dict:
    """The assembly's points and sizes for dome `g`, not checked against (A.27)."""
    B, t, theta = g.B, g.t, g.theta
    t_o = t_r = t / 2.0
    th_o = math.radians(THETA_OUTER)
    x6 = g.x_base_outer
    qa, qb, qc = 1.0 - math.cos(th_o) ** 2, -t_o, t_o**2 / 4.0 - x6**2
    R_o = (-qb + math.sqrt(qb**2 - 4.0 * qa * qc)) / (2.0 * qa)          # (A.23), larger root
    delta = g.r_e * math.cos(math.radians(theta)) - R_o * math.cos(th_o)  # (A.22)
    x5 = math.sqrt((R_o + t_o / 2.0) ** 2 - (R_o * math.cos(th_o)) ** 2)
    R_r = 1.05 * x5
    yb = g.y_base
    pts = {
        "P1": (0.0, B - t / 2.0), "P2": (0.0, B + t / 2.0),
        "P3": (0.0, delta + R_o - t_o / 2.0), "P4": (0.0, delta + R_o + t_o / 2.0),
        "P5": (x5, delta + R_o * math.cos(th_o)), "P6": (x6, yb),
        "P7": (R_r, yb), "P8": (R_r, yb - t_r), "P9": (g.x_on_ellipse(-t / 2.0, yb - t_r), yb - t_r),
    }
    return {"points": pts, "R_o": R_o, "delta": delta, "t_o": t_o, "t_r": t_r, "R_r": R_r, "theta_o": THETA_OUTER}


def _assembly_fault(g: DomeGeometry, asm: dict) -> str | None:
    """Which condition of the assembly dome `g` breaks (None: it can be built)."""
    if not g.theta < THETA_OUTER:
        return "theta_o"
    if abs(g.y_base - asm["t_r"]) >= g.B - g.t / 2.0:
        return "ring"
    if not asm["points"]["P2"][1] < asm["points"]["P3"][1]:
        return "cap"
    return None


def ring_theta_range(A: float, B: float, t: float) -> tuple[float, float] | None:
    """The open interval of opening angles (degrees) at which the ring's assembly can be built for
    A, B, t (a valid dome, and the conditions of assembly_points), or None. One interval: θ_i < θ_o
    and the base plane's range bound it, and the cap's pole y3 = y_b + x6 first rises with θ_i (x6
    grows) then falls (y_b drops), so y2 < y3 holds on one interval (checked on a 0.02° scan of the
    atlas' domes, B = 10…34 mm, t = 1.75…5.25 mm at A = 22, and of B/A in 0.3…3, t/A in 0.02…0.4).
    Found on a grid inside the base plane's range, its ends refined by bisection."""
    lo, hi = _theta_range(A, B, t)

    def fits(theta: float) -> bool:
        try:
            g = DomeGeometry(A, B, t, theta)
        except ParameterError:
            return False
        return _assembly_fault(g, _assembly(g)) is None

    inside = [th for th in np.linspace(lo, min(hi, THETA_OUTER), 401)[1:-1] if fits(th)]
    if not inside:
        return None
    sign = lambda th: 1.0 if fits(th) else -1.0   # noqa: E731
    return float(_bisect(sign, inside[0], lo)), float(_bisect(sign, inside[-1], min(hi, THETA_OUTER)))


def _ring_angles(g: DomeGeometry) -> str:
    span = ring_theta_range(g.A, g.B, g.t)
    where = f"for A = {g.A:g}, B = {g.B:g}, t = {g.t:g}"
    if span is None:
        return f"no opening angle fits the ring {where}"
    return f"with the ring, {span[0]:.4g}° < theta < {span[1]:.4g}° {where}"
