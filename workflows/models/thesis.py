"""The thesis' own analytical estimates of P_cr, re-implemented (its §5 and Appendix D).

- the equivalent circle of an elliptical segment (Appendix D: least-squares circle through the
  ellipse points, opening angle by the law of sines, eq. 5.10);
- Zoelly's classical buckling pressure q_cr = 2E/sqrt(3(1−ν²)) (t/R)² (5.8, 6.1);
- the empirical law P = C1 (t/R_ic)² sin²θ_ic + C2 (6.3) fitted on specimens 1–2, predicting 3.

Finding recorded here (see results/snap_through/analytic): the thesis' Table 6.5 is reproduced
only when the fitted segment spans the ellipse's *parametric* angle ±θ_i (as its script does),
while its geometry (A.7) and r_e in (5.10) use the *polar* angle; and its Table 6.6 needs
E = 0.432 MPa, three times the E = 2μ(1+ν) = 0.144 MPa it states.

    python -m workflows.models.thesis
"""

from __future__ import annotations

import math
import time

import numpy as np
from mpi4py import MPI
from scipy.optimize import curve_fit

from geometry.dome_shape import ellipse_segment, polar_radius
from parameters.published import SPECIMENS, THESIS, THESIS_MU0_PA as MU0, THESIS_NU as NU
from workflows.run.cli import Parser, run_cli, say
from workflows.run.output import begin_set, write_csv, write_json
from workflows.run.provenance import write_meta


def equivalent_circle(A: float, B: float, theta_deg: float, angle: str = "parametric") -> dict:
    """(R, Δ, θ_ic) of the least-squares circle y = Δ + sqrt(R² − x²) through the segment."""
    x, y = ellipse_segment(A, B, theta_deg, angle)
    if math.isclose(A, B):
        R, delta = A, 0.0
    else:
        (delta, R), _ = curve_fit(lambda x, d, R: d + np.sqrt(np.maximum(R**2 - x**2, 0.0)), x, y,
                                  p0=[-2.0, 22.0])
    th = math.radians(theta_deg)
    theta_ic = math.degrees(math.asin(min(1.0, polar_radius(A, B, theta_deg) / R * math.sin(math.pi - th))))
    rms = float(np.sqrt(np.mean((delta + np.sqrt(np.maximum(R**2 - x**2, 0.0)) - y) ** 2)))
    return {"R_mm": float(R), "delta_mm": float(delta), "theta_ic_deg": theta_ic, "rms_mm": rms}


def zoelly(E: float, t: float, R: float, nu: float = NU) -> float:
    """q_cr = 2E / sqrt(3(1 − ν²)) (t/R)² (Pa for E in Pa)."""
    return 2.0 * E / math.sqrt(3.0 * (1.0 - nu**2)) * (t / R) ** 2


def fit_empirical(x1: float, x2: float, p1: float, p2: float) -> tuple[float, float]:
    """C1, C2 of P = C1 x + C2 through two points, x = (t/R_ic)² sin²θ_ic."""
    c1 = (p2 - p1) / (x2 - x1)
    return c1, p1 - c1 * x1


def empirical_x(t: float, R: float, theta_ic_deg: float) -> float:
    return (t / R) ** 2 * math.sin(math.radians(theta_ic_deg)) ** 2


def plan(argv=None):
    """The command line: --help only (no options)."""
    return Parser("python -m workflows.models.thesis", __doc__).parse(argv)


def main(argv=None) -> None:
    plan(argv)
    t0 = time.perf_counter()
    result_set = begin_set("snap_through", "analytic")
    out = result_set.path
    rows = []
    for name, g in SPECIMENS.items():
        par = equivalent_circle(g["A"], g["B"], g["theta"], "parametric")
        pol = equivalent_circle(g["A"], g["B"], g["theta"], "polar")
        R_th, th_th = THESIS["equivalent_circle"][name]
        rows.append({"case": name, "A_mm": g["A"], "B_mm": g["B"], "t_mm": g["t"], "theta_deg": g["theta"],
                     "R_parametric_mm": par["R_mm"], "delta_parametric_mm": par["delta_mm"],
                     "theta_ic_parametric_deg": par["theta_ic_deg"],
                     "R_polar_mm": pol["R_mm"], "theta_ic_polar_deg": pol["theta_ic_deg"],
                     "R_thesis_mm": R_th, "theta_ic_thesis_deg": th_th,
                     "fit_rms_parametric_mm": par["rms_mm"], "fit_rms_polar_mm": pol["rms_mm"]})
    # Zoelly with the stated E and with the E that reproduces Table 6.6 (fitted on specimen 1)
    E_stated = 2 * MU0 * (1 + NU)
    E_table = THESIS["analytical"]["B18"] * 1e3 / zoelly(1.0, SPECIMENS["B18"]["t"], THESIS["equivalent_circle"]["B18"][0])
    for r in rows:
        t = r["t_mm"]
        r["zoelly_E_stated_kPa"] = zoelly(E_stated, t, r["R_parametric_mm"]) * 1e-3
        r["zoelly_E_table_kPa"] = zoelly(E_table, t, r["R_parametric_mm"]) * 1e-3
        r["zoelly_thesis_kPa"] = THESIS["analytical"][r["case"]]
        r["x_empirical"] = empirical_x(t, r["R_parametric_mm"], r["theta_ic_parametric_deg"])
    # empirical law on specimens 1–2 (volume-controlled measurements), predicting 3
    c1, c2 = fit_empirical(rows[0]["x_empirical"], rows[1]["x_empirical"],
                           THESIS["measured_volume"]["B18"] * 1e3, THESIS["measured_volume"]["B22"] * 1e3)
    for r in rows:
        r["empirical_kPa"] = (c1 * r["x_empirical"] + c2) * 1e-3
        r["empirical_thesis_kPa"] = THESIS["empirical"][r["case"]]
    write_csv(out / "equivalent_circle_zoelly.csv", rows)
    summary = {"E_stated_Pa": E_stated, "E_reproducing_table_6_6_Pa": E_table, "E_ratio": E_table / E_stated,
               "C1_Pa": c1, "C2_Pa": c2, "C1_C2_thesis_Pa": THESIS["C1_C2_Pa"],
               "empirical_B26_kPa": rows[2]["empirical_kPa"], "empirical_B26_thesis_kPa": THESIS["empirical"]["B26"]}
    write_json(out / "summary.json", summary)
    write_meta(out, {"specimens": SPECIMENS, "mu0_Pa": MU0, "nu": NU, "thesis": THESIS}, time.perf_counter() - t0,
               results=summary)
    out = result_set.commit()
    say(MPI.COMM_WORLD,
        f"equivalent circles (parametric angle) R = {[round(r['R_parametric_mm'], 2) for r in rows]} mm, "
        f"θ_ic = {[round(r['theta_ic_parametric_deg'], 2) for r in rows]}°; E for Table 6.6 = {E_table / 1e6:.4f} MPa "
        f"({E_table / E_stated:.3f} × stated); C1 = {c1:.0f}, C2 = {c2:.3f} Pa → {out}")


if __name__ == "__main__":
    run_cli(main)
