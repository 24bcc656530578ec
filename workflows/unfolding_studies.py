"""Scene U studies built on workflows.unfolding.

    python -m workflows.unfolding_studies forward       # FE forward picture beside the paper's (Figs 4–9)
    python -m workflows.unfolding_studies convergence   # t* in Δt and mesh, both supports
    python -m workflows.unfolding_studies sweeps        # t* against μ_r, ν, thickness (Figs 11–13)
    python -m workflows.unfolding_studies summary       # results/unfolding/summary.json

Each writes results/unfolding/<study>/ with its meta.json.
"""

from __future__ import annotations

import math
import time

import numpy as np
import ufl
from mpi4py import MPI

from forms.kinematics import Kinematics
from geometry.opened_shell import ShellMarker
from solvers.functionals import BoundaryValues, PointEvaluator, ScalarFunctional
from workflows.cli import Parser, check_interrupt, run_cli, say
from workflows.output import begin_set, read_json, result_path, write_csv, write_json
from workflows.provenance import write_meta
from workflows.shell_scene import PAPER_T_STAR_POLAR, PAPER_T_STAR_RADIAL, ShellParams
from workflows.unfolding import CollapseSettings, forward, loaded_shell, run

# The paper's dimensional check (its §16): a smectic millibubble.
EXPERIMENT = {"rho_kg_m3": 1100.0, "mu0_Pa": 20e6, "nu": 0.49, "R_I_m": 4.5e-3, "thickness_m": 1460e-9,
              "paper_t_star_s": 3.2e-7, "measured_t_star_s": 7.4e-7}
MEASURES = ("t_star_polar", "t_star_radial", "t_star_polar_elastic", "relaxation_half_time")


def time_unit_s(rho: float, R_I: float, mu0: float) -> float:
    """γ = sqrt(ρ0 R_I² / μ0)."""
    return math.sqrt(rho * R_I**2 / mu0)


def _row(label: str, params: ShellParams, settings: CollapseSettings, s: dict) -> dict:
    return {"label": label, "support": params.support, "nu": params.nu, "thickness": params.thickness,
            "mu_r": params.mu_r, "n_thickness": params.n_thickness, "n_meridian": params.n_meridian,
            "n_support": params.n_support, "dt": settings.dt, "rho_inf": settings.rho_inf,
            **{m: s[m] for m in MEASURES}, "T1": s["mode_periods"][0], "dofs": s["dofs"], "steps": s["steps"],
            "wall_s": s["wall_s"]}


def _clean(rows):
    """CSV cannot hold None: leave the cell empty (a measure that was not reached)."""
    return [{k: ("" if v is None else v) for k, v in r.items()} for r in rows]


def convergence(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    t0 = time.perf_counter()
    result_set = begin_set("unfolding", "convergence", comm=comm)
    out = result_set.path
    rows = []
    for support in ("paper", "clamped"):
        base = ShellParams(support=support)
        for dt in (0.04, 0.02, 0.01):
            st = CollapseSettings(dt=dt, fields_every=0)
            rows.append(_row(f"dt{dt:g}", base, st, run(base, st, comm, out / "runs" / f"{support}_dt{dt:g}",
                                                      quiet=True, modes=2)))
        for n_m, n_s, n_t in ((48, 6, 2), (96, 12, 2), (192, 24, 2), (96, 12, 4), (384, 48, 2)):
            p = ShellParams(support=support, n_meridian=n_m, n_support=n_s, n_thickness=n_t)
            st = CollapseSettings(fields_every=0)
            rows.append(_row(f"mesh{n_m}x{n_t}_s{n_s}", p, st, run(p, st, comm, out / "runs" /
                                                                  f"{support}_m{n_m}_t{n_t}_s{n_s}",
                                                                  quiet=True, modes=2)))
        say(comm, f"  {support}: " + "; ".join(f"{r['label']}: t*_r {r['t_star_radial']}" for r in rows
                                            if r["support"] == support))
    write_csv(out / "study.csv", _clean(rows), comm=comm)
    write_json(out / "extrapolated.json", extrapolate(rows), comm)
    write_meta(out, {"base": ShellParams().as_dict()}, time.perf_counter() - t0, comm)
    out = result_set.commit()


def extrapolate(rows: list[dict]) -> dict:
    """Richardson extrapolation of each measure over the mesh sequence refined by 2 (48, 96, 192,
    384 along the meridian, the support scaled with it): observed order from the three finest,
    the extrapolated value, and how far the default mesh (96) is from it."""
    out = {}
    for support in ("paper", "clamped"):
        seq = sorted((r for r in rows if r["support"] == support and r["label"].startswith("mesh")
                      and r["n_thickness"] == 2), key=lambda r: r["n_meridian"])
        default = next(r for r in seq if r["n_meridian"] == ShellParams().n_meridian)
        out[support] = {}
        for key in ("t_star_radial", "T1", "relaxation_half_time"):
            f1, f2, f3 = (r[key] for r in seq[-3:])
            if None in (f1, f2, f3) or (f2 - f3) == 0 or (f1 - f2) / (f2 - f3) <= 1:
                out[support][key] = {"values": [r[key] for r in seq], "converging": False}
                continue
            q = math.log2((f1 - f2) / (f2 - f3))
            f_inf = f3 + (f3 - f2) / (2**q - 1)
            out[support][key] = {"values": [r[key] for r in seq], "n_meridian": [r["n_meridian"] for r in seq],
                                 "observed_order": q, "extrapolated": f_inf,
                                 "finest_rel_error": abs(f3 / f_inf - 1),
                                 "default_rel_error": abs(default[key] / f_inf - 1)}
    return out


def sweeps(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    t0 = time.perf_counter()
    result_set = begin_set("unfolding", "sweeps", comm=comm)
    out = result_set.path
    rows = []
    st = CollapseSettings(fields_every=0)
    variations = [("mu_r", v) for v in (1.0, 2.0, 3.0, 4.0, 5.0)] + \
                 [("nu", v) for v in (0.49, 0.4925, 0.495)] + \
                 [("thickness", v) for v in (0.02, 0.04, 0.06, 0.08, 0.10)]
    for name, value in variations:
        p = ShellParams(**{name: value})
        s = run(p, st, comm, out / "runs" / f"{name}{value:g}", quiet=True, modes=4)
        rows.append({"parameter": name, "value": value, **_row(f"{name}{value:g}", p, st, s)})
        say(comm, f"  {name} = {value:g}: t*_radial = {s['t_star_radial']}, half time {s['relaxation_half_time']}")
    write_csv(out / "study.csv", _clean(rows), comm=comm)
    write_meta(out, {"variations": variations, "collapse": st.__dict__}, time.perf_counter() - t0, comm)
    out = result_set.commit()


def forward_picture(comm: MPI.Comm = MPI.COMM_WORLD) -> None:
    """FE fields of the forward picture along the lines the paper plots, and the load sweep."""
    t0 = time.perf_counter()
    result_set = begin_set("unfolding", "forward", comm=comm)
    out = result_set.path
    p = ShellParams()
    scene, _, _ = loaded_shell(p, comm)
    s = scene.solid
    uc = s.displacement_components()
    R_mid = p.R_I + p.thickness / 2
    thetas = np.linspace(0.0, p.theta_op, 400)
    pts = lambda R, th: np.column_stack([R * np.sin(th), R * np.cos(th)])  # noqa: E731
    mid = PointEvaluator(scene.domain.mesh, pts(R_mid, thetas))(uc)
    polar = lambda x: np.arctan2(x[:, 0], x[:, 1])  # noqa: E731
    outer_face = BoundaryValues(uc.function_space, scene.domain.facet_tags, ShellMarker.OUTER, order_by=polar)
    outer_vals = outer_face(uc)
    # the axial translation d e_z that the small polar support allows (u_Θ = −d sin Θ, u_R = d cos Θ)
    d = scene.probes()["pole_u_z"]
    meridian = [{"Theta": float(th), "eps_g_fe": float(m[1] / R_mid), "theta_fe": float(th + m[1] / R_mid),
                 "eps_g_fe_elastic": float((m[1] + d * math.sin(th)) / R_mid)} for th, m in zip(thetas, mid)]
    outer_rows = []
    if comm.rank == 0:
        outer_rows = [{"Theta": float(t), "y_outer_fe": float(p.R_O + v[0]),
                       "y_outer_fe_elastic": float(p.R_O + v[0] - d * math.cos(t))}
                      for t, v in zip(polar(outer_face.coordinates), outer_vals)]
    Y = np.linspace(p.R_I, p.R_O, 21)[1:-1]   # interior points (see BoundaryValues for the faces)
    th_op = np.full_like(Y, p.theta_op)
    across = PointEvaluator(scene.domain.mesh, np.column_stack([Y * np.sin(th_op), Y * np.cos(th_op)]))(uc)
    thickness_rows = [{"Y": float(y), "y_fe": float(y + a[0])} for y, a in zip(Y, across)]
    # the paper's J-based mass measure on the FE field: ∫ J / J_lin dV / V with J_lin = 1 + tr ε
    J = Kinematics(s.F, axisymmetric=True).J
    J_lin = 1.0 + (ufl.tr(s.F) - 3.0)
    V_ref = ScalarFunctional(scene.weight * s.dx, comm)()
    mass_paper = ScalarFunctional(J / J_lin / V_ref * scene.weight * s.dx, comm)
    mass_exact = ScalarFunctional(J / J / V_ref * scene.weight * s.dx, comm)
    corners = PointEvaluator(scene.domain.mesh, np.array([[p.R_I * math.sin(p.theta_op), p.R_I * math.cos(p.theta_op)],
                                                          [p.R_O * math.sin(p.theta_op), p.R_O * math.cos(p.theta_op)]]))
    sweep = []
    for frac in np.linspace(0.0, 1.0, 11):
        check_interrupt(comm)
        scene.load_scale.value = frac
        if frac > 0:
            forward(scene)
        else:
            s.w.x.array[:] = 0.0
        c = corners(s.displacement_components())
        sweep.append({"p_hat": frac * p.p_hat, "thickness_fe": float(p.thickness + c[1, 0] - c[0, 0]),
                      "mass_ratio_paper_measure_fe": mass_paper(), "mass_ratio_lagrangian_fe": mass_exact(),
                      "rim_u_theta_fe": scene.rim_meridional()})
    write_csv(out / "meridian.csv", meridian, comm=comm)
    write_csv(out / "outer_surface.csv", outer_rows, comm=comm)
    write_csv(out / "thickness_profile.csv", thickness_rows, comm=comm)
    write_csv(out / "load_sweep.csv", sweep, comm=comm)
    write_meta(out, p.as_dict(), time.perf_counter() - t0, comm,
               note="mass_ratio_lagrangian_fe is exactly 1 (a Lagrangian FE moves its mass with the mesh); "
                    "mass_ratio_paper_measure_fe evaluates the paper's linearised-J measure on the FE field")
    out = result_set.commit()
    say(comm, f"forward picture: rim εg(Θ_op) FE = {meridian[-1]['eps_g_fe']:.4e}; J-based mass measure "
              f"{sweep[-1]['mass_ratio_paper_measure_fe']:.10f} → {out}")


def summary(comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """results/unfolding/summary.json: both supports, the paper's model, the dimensional check."""
    def load(name):
        return read_json(result_path("unfolding", name, "summary.json"))

    default, clamped = load("paper"), load("clamped")
    try:
        converged = read_json(result_path("unfolding", "convergence", "extrapolated.json"))
    except FileNotFoundError:
        converged = None
    try:
        model = load("paper_model")
    except FileNotFoundError:
        model = {}
    gamma = time_unit_s(EXPERIMENT["rho_kg_m3"], EXPERIMENT["R_I_m"], EXPERIMENT["mu0_Pa"])
    fit = _thickness_fit()
    ratio = EXPERIMENT["thickness_m"] / EXPERIMENT["R_I_m"]
    keep = ("t_star_polar", "t_star_radial", "t_star_polar_elastic", "relaxation_half_time", "dominant_periods",
            "mode_periods", "energy_drift", "support", "mesh", "dt", "rho_inf", "scheme", "wall_s", "dofs")
    out = {**{k: default.get(k) for k in keep},
           "clamped": {k: clamped.get(k) for k in keep},
           "mesh_converged": converged,
           "paper_model": {"t_star_polar": model.get("t_star_polar"),
                           "t_star_polar_linear_reading": model.get("t_star_polar_linear"),
                           "t_star_radial": model.get("t_star_radial"),
                           "note": "t_star_polar: the printed (164)-(165) by finite differences, N = 200 — "
                                   "ill-posed, falls without limit under refinement (0.0096 at N = 25); "
                                   "the linear (restoring) reading converges; see paper_model/summary.json"},
           "paper_reported": {"t_star_polar": PAPER_T_STAR_POLAR, "t_star_radial": PAPER_T_STAR_RADIAL},
           "dimensional": {"time_unit_s": gamma, "thickness_over_radius": ratio,
                           "paper_s": EXPERIMENT["paper_t_star_s"], "experiment_s": EXPERIMENT["measured_t_star_s"],
                           "paper_model_s": (model.get("t_star_polar") or 0.0) * gamma or None,
                           **({"fe_s": {k: v * gamma if v is not None else None
                                        for k, v in fit["extrapolated"].items()},
                               "fe_extrapolation": fit} if fit else {"fe_s": None})}}
    write_json(result_path("unfolding", "summary.json"), out, comm)
    return out


def _thickness_fit() -> dict | None:
    """Power laws t*(h) = C h^q fitted on the thickness sweep, extrapolated to the experiment's
    h/R = 3.2e−4 (clearly an extrapolation: 60× thinner than the thinnest run)."""
    from workflows.output import read_csv

    path = result_path("unfolding", "sweeps", "study.csv")
    if not path.exists():
        return None
    rows = [r for r in read_csv(path) if r["parameter"] == "thickness"]
    ratio = EXPERIMENT["thickness_m"] / EXPERIMENT["R_I_m"]
    fits, extrapolated = {}, {}
    for m in ("t_star_radial", "relaxation_half_time", "T1"):
        pts = [(r["value"], r[m]) for r in rows if isinstance(r[m], float) and r[m] > 0]
        if len(pts) < 3:
            continue
        h, t = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
        q, logc = np.polyfit(h, t, 1)
        fits[m] = {"exponent": float(q), "prefactor": float(np.exp(logc)),
                   "max_rel_residual": float(np.max(np.abs(np.exp(logc + q * h) / np.exp(t) - 1)))}
        extrapolated[m] = float(np.exp(logc) * ratio**q)
    return {"fits": fits, "extrapolated": extrapolated, "h_over_R": ratio, "extrapolation": True}


def plan(argv=None):
    """The validated command line (nothing written)."""
    parser = Parser("python -m workflows.unfolding_studies", __doc__)
    parser.add_argument("study", choices=["forward", "convergence", "sweeps", "summary"])
    return parser.parse(argv)


def main(argv=None) -> None:
    args = plan(argv)
    {"forward": forward_picture, "convergence": convergence, "sweeps": sweeps, "summary": summary}[args.study]()


if __name__ == "__main__":
    run_cli(main)
