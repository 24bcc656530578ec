"""The rows of the paper's figures (Figs 2–10), the parameter sweeps, the grid study and the
dimensional check, as CSV-ready lists of dicts."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from parameters.published import EXPERIMENT, PAPER
from workflows.models.paper.collapse import PolarCollapse, t_star_polar, t_star_radial, t_stars_polar
from workflows.models.paper.forward import ForwardState, forward_state
from workflows.models.paper.shell import PaperShell, READINGS, angular_g, det_M


def polar_grid_study(shell, reading, grids, y_choice="mid", cfl=0.05) -> dict:
    """t̂* on successively doubled grids, with the observed order and a Richardson estimate when
    the differences shrink (they do for the linear reading; not for the printed one)."""
    t = {int(n): t_star_polar(shell, n, reading, y_choice, cfl) for n in grids}
    vals = [t[int(n)] for n in grids]
    diffs = np.diff(vals)
    out = {"by_grid": {str(n): v for n, v in t.items()}, "successive_differences": diffs.tolist()}
    ratios = diffs[:-1] / diffs[1:]
    converging = bool(np.all(np.abs(ratios) > 1.5))
    out["grid_convergent"] = converging
    if converging:
        order = float(np.log2(abs(ratios[-1])))
        out["observed_order"] = order
        out["richardson"] = float(vals[-1] + diffs[-1] / (2**order - 1))
    return out


def column_rows(constants: dict | None = None, **columns) -> list[dict]:
    """CSV rows from equal-length numeric columns, each row led by the `constants`."""
    names = list(columns)
    return [{**(constants or {}), **dict(zip(names, map(float, values), strict=True))}
            for values in zip(*(np.asarray(c, dtype=float) for c in columns.values()), strict=True)]


def fig02_rows(shell: PaperShell, n: int = 200) -> list[dict]:
    k_double = shell.K
    K = np.union1d(np.linspace(0.0, 1.25 * k_double, n + 1), [k_double])
    det = det_M(shell, K)
    return column_rows(K=K, det_M_real=det.real, det_M_imag=det.imag)


def fig03_rows(state: ForwardState, n: int = 41) -> list[dict]:
    Y = np.linspace(state.shell.Y_I, state.shell.Y_O, n)
    return column_rows(Y=Y, radial_terms=state.radial_terms(Y))


def fig04_05_07_rows(state: ForwardState, n: int = 401) -> tuple[list[dict], list[dict], list[dict]]:
    s = state.shell
    th = np.union1d(np.linspace(0.0, s.theta_op, n), [s.theta_s])
    return (column_rows(Theta=th, eps_g=s.p_hat * angular_g(s, th)),
            column_rows(Theta=th, theta=state.theta_current(th)),
            column_rows(Theta=th, y_Y_O=state.y(s.Y_O, th)))


def fig06_rows(state: ForwardState, n: int = 41) -> list[dict]:
    Y = np.linspace(state.shell.Y_I, state.shell.Y_O, n)
    return column_rows(Y=Y, y_Theta_op=state.y(Y, state.shell.theta_op))


def fig08_09_rows(shell: PaperShell, n: int = 21) -> tuple[list[dict], list[dict]]:
    """Figs 8–9 over p̂ ∈ [0, p̂_default], c2 re-solved at each load (it depends weakly on p̂)."""
    thick, mass = [], []
    for p in np.linspace(0.0, shell.p_hat, n):
        state = forward_state(replace(shell, p_hat=float(p)))
        m = state.mass()
        thick.append({"p_hat": float(p), "rim_thickness": state.rim_thickness(), "c2": state.c2})
        mass.append({"p_hat": float(p), "m_over_m0_current_element": m["current_element"],
                     "m_over_m0_reference_element": m["reference_element"]})
    return thick, mass


def downsampled(run: PolarCollapse, n: int = 400):
    idx = np.unique(np.linspace(0, len(run.times) - 1, n).round().astype(int))
    return run.times[idx], run.h_rim[idx]


def fig10_rows(shell: PaperShell, runs: list[PolarCollapse]) -> list[dict]:
    rows = []
    for run in runs:
        t, h = downsampled(run)
        rows += column_rows({"reading": run.reading, "n_theta": run.n_theta}, t_hat=t, eps_h_rim=shell.p_hat * h)
    return rows


def sweep_rows(name: str, values, make_shell, n_theta: int, y_choice: str, cfl: float) -> list[dict]:
    """Figs 11–13: t̂* (both polar readings, and the radial one) as one parameter varies."""
    shells = [make_shell(float(v)) for v in values]
    polar = {r: t_stars_polar(shells, n_theta, r, y_choice, cfl) for r in READINGS}   # the sweep at once
    return [{name: float(v), **{f"t_star_polar_{r}": polar[r][i] for r in READINGS}, "t_star_radial": t_star_radial(sh)}
            for i, (v, sh) in enumerate(zip(values, shells, strict=True))]


def dimensional_check(n_theta: int, y_choice: str, cfl: float) -> dict:
    """§16: t* = t̂* γ, γ = R_I √(ρ0/μ0), for the 4.5 mm, 1460 nm smectic bubble of [7]."""
    e = EXPERIMENT
    gamma = e["R_I_m"] * math.sqrt(e["rho_kg_m3"] / e["mu0_Pa"])
    sh = PaperShell(Y_O=1.0 + e["thickness_m"] / e["R_I_m"], nu=e["nu"])
    t_printed = t_star_polar(sh, n_theta, "printed", y_choice, cfl)
    return {"gamma_s": gamma, "Y_O": sh.Y_O, "n_theta": n_theta,
            "paper_model_s": t_printed * gamma,
            "paper_model_linear_s": t_star_polar(sh, n_theta, "linear", y_choice, cfl) * gamma,
            "paper_model_radial_s": t_star_radial(sh) * gamma,
            "paper_t_hat_times_gamma_s": PAPER["t_star_polar"] * gamma,
            "paper_reported_s": PAPER["dimensional_t_star_s"], "experiment_s": PAPER["experiment_t_star_s"]}
