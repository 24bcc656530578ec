"""Scene U: the paper's own asymptotic model of an opened spherical shell, re-implemented.

Cowley, Mulholland, Stewart & Gachagan, "Mathematical modelling of the collapse time of an
unfolding shelled microbubble", §8–§16, eqs (72)–(169), Figs 2–15 (text extracted from the PDF,
equations garbled in places; /work/shared/spec/SCENES.md, "Scene U", gives a cleaned reading).

Forward picture (quasistatic, load p̂ = ε on the rim Θ = Θ_op): y = Y + ε a(Y) b(Θ), θ = Θ + ε g(Θ)
with g from (118), b from the Legendre-type equation (122) with K = 9β/2, a from (127)–(129) and
its amplitude c2 from the mass balance (130)–(131). Collapse: the radial part oscillates as
cos ωt (139)–(155); the polar part h(Θ, t) solves the finite-difference problem (165)–(169).

Every interpretation of a garbled equation is documented where it is implemented and collected,
with the numbers it gives, under `readings` in results/unfolding/paper_model/summary.json. In short:
(129) must read −2/3 (not −1/3); (131) fixes c2 only when read with the *reference* volume element
(the current one makes it an identity); ω² = 8βμ_r(1 − Y a'/a) = 24βμ_r at Y_I, t̂*_radial = 0.065
(paper 0.09); the printed polar equation (164)–(165) is ill-posed and its finite-difference t̂*
falls without limit under refinement (0.0096 is a coarse-grid value), while its restoring linear
reading converges (to t̂* ≈ 0.53 for the default shell).

    python -m workflows.models.paper [--n-theta 200] [--cfl 0.05] [--y-choice mid]
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, replace

import numpy as np
from mpi4py import MPI

from parameters import ParameterError, Range, check, check_choice, check_positive_int
from parameters.published import EXPERIMENT, PAPER
from workflows.models.paper.collapse import (collapse_mass, hadamard_amplification, integrate_polar, omega_radial,
                                             radial_rim, rim_oscillator_estimate, t_star_polar, t_star_radial,
                                             t_stars_polar)
from workflows.models.paper.forward import (AngularFields, ForwardState, c2_linearised, forward_quadrature,
                                            forward_state, lagrangian_mass_best)
from workflows.models.paper.readings import readings
from workflows.models.paper.rows import (column_rows, dimensional_check, downsampled, fig02_rows, fig03_rows,
                                         fig04_05_07_rows, fig06_rows, fig08_09_rows, fig10_rows, polar_grid_study,
                                         sweep_rows)
from workflows.models.paper.shell import (C1_OVER_C2_PRINTED_129, OWNER, PaperShell, READINGS, Y_CHOICES, angular_b,
                                          bc127_residual)
from workflows.run.cases import folder_for
from workflows.run.cli import Parser, integer, integer_list, real, say, validate_out, with_unit
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, write_csv, write_json
from workflows.run.provenance import write_meta


def build_parser() -> Parser:
    d = PaperShell()
    p = Parser("python -m workflows.models.paper", __doc__, budget=True)
    units = {"Y_O": ("R_I", "outer radius"), "nu": ("1", "Poisson's ratio"), "mu_r": ("μ0", "shear modulus"),
             "p_hat": ("1", "rim load p/μ")}
    for name, (unit, text) in units.items():
        p.add_argument(f"--{name.replace('_', '-')}", type=real, default=getattr(d, name),
                       help=with_unit(text, unit, getattr(d, name)))
    p.add_argument("--n-theta", type=integer, default=200, help=with_unit("polar grid intervals for the sweeps", "1",
                                                                          200))
    p.add_argument("--grids", default="25,50,100,200,400,800,1600", help="grid study (doubling) [1]")
    p.add_argument("--cfl", type=real, default=0.05, help=with_unit("fraction of the leapfrog stability limit", "1",
                                                                    0.05))
    p.add_argument("--y-choice", default="mid", help="Y in Y² h_tt: inner, mid (default) or outer")
    p.add_argument("--out", help="output folder (default results/unfolding/paper_model)")
    return p


MAX_GRID = 6400    # intervals: the explicit polar integration costs ∝ N² (budget; --allow-large)


def _parse(argv):
    args = build_parser().parse(argv)
    shell = PaperShell(Y_O=args.Y_O, nu=args.nu, mu_r=args.mu_r, p_hat=args.p_hat)
    n = check_positive_int("n_theta", args.n_theta, OWNER, 4)
    ych = check_choice("y_choice", args.y_choice, Y_CHOICES, OWNER)
    cfl = check("cfl", args.cfl, Range(1e-3, 1.0, True, True), OWNER)
    grids = integer_list(args.grids, "grids", minimum=4)
    if len(grids) < 3:
        raise ParameterError("grids", args.grids, "at least three grids", OWNER)
    for name, value in (("n_theta", n), ("grids", max(grids))):
        if value > MAX_GRID and not args.allow_large:
            raise ParameterError(name, value, f"at most {MAX_GRID} intervals (the cost grows as N²); pass "
                                 "--allow-large to run it anyway", OWNER)
    identity = RunIdentity("paper_model", {"shell": asdict(shell), "n_theta": n, "grids": grids, "cfl": cfl,
                                           "y_choice": ych})
    return args, shell, n, ych, cfl, grids, identity


def identity_for(argv) -> RunIdentity:
    return _parse(argv)[-1]


def plan(argv=None):
    """The validated command line and its folder (nothing written)."""
    parsed = _parse(argv)
    return (*parsed, folder_for("models.paper", parsed[-1], validate_out(parsed[0].out)))


def forward_outputs(shell: PaperShell, out) -> tuple[ForwardState, dict]:
    """Figs 2–9 and the forward numbers of the summary."""
    quad = forward_quadrature(shell)
    fields = AngularFields.forward(shell, quad.theta)
    state = forward_state(shell)
    mass = state.mass()
    fig2 = fig02_rows(shell)
    write_csv(out / "fig02_detM.csv", fig2)
    write_csv(out / "fig03_radial_terms.csv", fig03_rows(state))
    f4, f5, f7 = fig04_05_07_rows(state)
    write_csv(out / "fig04_eps_g.csv", f4)
    write_csv(out / "fig05_theta.csv", f5)
    write_csv(out / "fig06_y_rim.csv", fig06_rows(state))
    write_csv(out / "fig07_y_outer.csv", f7)
    f8, f9 = fig08_09_rows(shell)
    write_csv(out / "fig08_thickness.csv", f8)
    write_csv(out / "fig09_mass_forward.csv", f9)
    printed129 = forward_state(shell, C1_OVER_C2_PRINTED_129)
    b_rim = float(angular_b(shell, shell.theta_op)[0])
    s, th = shell, shell.theta_op
    rt_inner = float(state.radial_terms(s.Y_I))
    return state, {
        "c2": state.c2,
        "c2_linearised": c2_linearised(shell, quad, fields),
        "b_rim": b_rim,
        "eps_c2_b_rim": s.p_hat * state.c2 * b_rim,
        "det_M_max": max(r["det_M_real"] for r in fig2),
        "radial_displacement_rim": {"inner": float(s.p_hat * state.f(s.Y_I, th)[0]),
                                    "outer": float(s.p_hat * state.f(s.Y_O, th)[0])},
        "rim_thickness": state.rim_thickness(),
        "radial_terms_rim": {"Y_I": rt_inner, "Y_O": float(state.radial_terms(s.Y_O)),
                             "over_p_hat_Y_I": rt_inner / s.p_hat if s.p_hat else 0.0},
        "mass_error_forward": 1.0 - mass["current_element"],
        "mass_error_forward_detail": {
            "current_element": 1.0 - mass["current_element"],
            "reference_element": 1.0 - mass["reference_element"],
            "paper_reported": PAPER["mass_error_forward"],
            "rim_local_J_exact_over_J_lin": state.rim_jacobian_ratio(),
            "lagrangian_reading_of_131": lagrangian_mass_best(shell, quad, fields, state.c2)},
        "printed_129": {"bc127_residual_Y_I": float(bc127_residual(s, s.Y_I, C1_OVER_C2_PRINTED_129)),
                        "bc127_residual_Y_O": float(bc127_residual(s, s.Y_O, C1_OVER_C2_PRINTED_129)),
                        "c2": printed129.c2, "rim_thickness": printed129.rim_thickness()},
        "bc127_residual_Y_O": float(bc127_residual(s, s.Y_O)),
    }


def polar_outputs(shell: PaperShell, state: ForwardState, out, n: int, grids, ych: str, cfl: float) -> dict:
    """Figs 10–14: both polar readings, grid / time-step / Y studies and the well-posedness test."""
    study = {r: polar_grid_study(shell, r, grids, ych, cfl) for r in READINGS}
    t_def = {r: t_star_polar(shell, n, r, ych, cfl) for r in READINGS}
    # the Y choices and the halved step, each reading's runs stepped together (t_stars_polar)
    t_by_y = {r: t_stars_polar([shell] * len(Y_CHOICES), n, r, list(Y_CHOICES), cfl) for r in READINGS}
    t_half = {r: t_stars_polar([shell], n, r, ych, cfl / 2)[0] for r in READINGS}
    t_probe = 0.5 * t_def["printed"]
    runs = [integrate_polar(shell, n, r, ych, cfl, t_end=1.2 * t_def[r], n_snapshots=41) for r in READINGS]
    coarse = integrate_polar(shell, grids[0], "printed", ych, cfl,
                             t_end=1.2 * t_star_polar(shell, grids[0], "printed", ych, cfl))
    # Fig 10 as the paper draws it (the printed equation), and every reading/grid beside it
    t10, h10 = downsampled(runs[0])
    write_csv(out / "fig10_polar_collapse.csv", column_rows(t_hat=t10, eps_h_rim=shell.p_hat * h10))
    write_csv(out / "fig10_polar_collapse_readings.csv", fig10_rows(shell, [*runs, coarse]))
    write_csv(out / "fig11_t_star_vs_mu.csv", [
        {"mu_MPa": 20.0 * r["mu_r"], **r}
        for r in sweep_rows("mu_r", np.linspace(1, 5, 9), lambda v: replace(shell, mu_r=v), n, ych, cfl)])
    write_csv(out / "fig12_t_star_vs_nu.csv",
              sweep_rows("nu", np.linspace(0.49, 0.495, 11), lambda v: replace(shell, nu=v), n, ych, cfl))
    write_csv(out / "fig13_t_star_vs_thickness.csv",
              sweep_rows("thickness", np.linspace(0.02, 0.10, 9), lambda v: replace(shell, Y_O=shell.Y_I + v),
                         n, ych, cfl))
    mass14 = {run.reading: collapse_mass(state, run) for run in runs}
    write_csv(out / "fig14_mass_collapse.csv",
              [{"reading": r, **row} for r, rows in mass14.items() for row in rows])
    printed = study["printed"]["by_grid"]
    nearest = min(printed, key=lambda k: abs(printed[k] - PAPER["t_star_polar"]))
    return {
        "y_choice": ych, "n_theta_default": n, "cfl": cfl, "paper_reported": PAPER["t_star_polar"],
        "printed": {**study["printed"], "at_default_grid": t_def["printed"],
                    "grid_nearest_paper": int(nearest)},
        "linear": {**study["linear"], "at_default_grid": t_def["linear"]},
        "relative_change_halving_dt": {r: t_half[r] / t_def[r] - 1.0 for r in READINGS},
        "y_sensitivity": {r: dict(zip(Y_CHOICES, t_by_y[r], strict=True)) for r in READINGS},
        "hadamard_amplification": {"t_probe": t_probe, **{
            r: {str(g): hadamard_amplification(shell, g, r, t_probe, y_choice=ych, cfl=cfl)
                for g in (100, 200, 400, 800)} for r in READINGS}},
        "rim_oscillator_estimate": rim_oscillator_estimate(shell, ych),
        "nu_ratio_0495_049": math.sqrt(replace(shell, nu=0.49).beta / replace(shell, nu=0.495).beta),
        "mass_collapse_range": {r: [min(x["m_over_m0_current_element"] for x in rows),
                                    max(x["m_over_m0_current_element"] for x in rows)]
                                for r, rows in mass14.items()},
    }


def radial_outputs(shell: PaperShell, state: ForwardState, out) -> dict:
    """Fig 15 and the radial frequency."""
    omega, t_rad = omega_radial(shell), t_star_radial(shell)
    t = np.linspace(0.0, 1.2 * max(t_rad, PAPER["t_star_radial"]), 241)
    write_csv(out / "fig15_radial_collapse.csv",
              column_rows(t_hat=t, eps_j_rim_inner=radial_rim(state, t)))
    return {"t_star_radial": t_rad, "t_star_radial_paper": PAPER["t_star_radial"], "omega_radial": omega,
            "omega_radial_detail": {"Y_I": omega, "Y_O": omega_radial(shell, shell.Y_O),
                                    "Y_O_linearised_154": omega_radial(shell, shell.Y_O, linearised=True),
                                    "omega_sq_printed_150_sign": -(omega**2),
                                    "omega_for_paper_t_star": math.pi / (2 * PAPER["t_star_radial"])}}


def main(argv=None) -> None:
    t0 = time.perf_counter()
    comm = MPI.COMM_WORLD
    args, shell, n, ych, cfl, grids, identity, folder = plan(argv)
    result_set = ResultSet(folder.path, identity, comm)
    out = result_set.path

    state, forward = forward_outputs(shell, out)
    say(comm, f"forward: c2 = {state.c2:.6e}, ε c2 b(Θ_op) = {forward['eps_c2_b_rim']:.5f}, "
              f"rim thickness {forward['rim_thickness']:.6f}, mass error {forward['mass_error_forward']:.3e}")
    radial = radial_outputs(shell, state, out)
    polar = polar_outputs(shell, state, out, n, grids, ych, cfl)
    say(comm, f"polar t̂*: printed {polar['printed']['by_grid']}; linear {polar['linear']['by_grid']}; "
              f"radial t̂* = {radial['t_star_radial']:.5f} (ω = {radial['omega_radial']:.4f})")
    linear = polar["linear"]
    summary = {"t_star_polar": polar["printed"]["at_default_grid"],
               "t_star_polar_linear": linear.get("richardson", linear["at_default_grid"]),
               "t_star_polar_detail": polar, **radial, **forward,
               "dimensional": dimensional_check(n, ych, cfl), "paper_reported": PAPER}
    summary["readings"] = readings(shell, summary)
    write_json(out / "summary.json", summary)
    write_meta(out, {"shell": asdict(shell), "n_theta": n, "grids": grids, "cfl": cfl, "y_choice": ych,
                     "experiment": EXPERIMENT}, time.perf_counter() - t0, results=summary)
    result_set.commit()
    say(comm, f"→ {folder.path}")
