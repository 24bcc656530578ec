"""Figure: verification of the time steppers — SDOF error against Δt (observed orders), the
traces of three schemes against the exact solution, and the breathing mode of the closed sphere.

Reads results/verification/stepper/; writes results/verification/stepper.png.
"""

from __future__ import annotations

import math

import numpy as np

from workflows.figures.style import figure_cli, plt, save
from workflows.run.output import RESULTS, read_csv, read_json


def main() -> None:
    d = RESULTS / "verification" / "stepper"
    rows = read_csv(d / "sdof_convergence.csv")
    traces = read_csv(d / "sdof_traces.csv")
    breathing = read_csv(d / "breathing.csv")
    s = read_json(d / "summary.json")
    fig, (ax, bx, cx) = plt.subplots(1, 3, figsize=(13, 4.2))
    sdof = s["sdof"]          # the oscillator the run integrated, as it recorded it
    omega = math.sqrt(sdof["k"] / sdof["m"])
    T = 2 * math.pi / omega
    for name in dict.fromkeys(r["scheme"] for r in rows):
        sub = [r for r in rows if r["scheme"] == name]
        dt = np.array([2 * T / r["steps_per_2_periods"] for r in sub])
        ax.loglog(dt / T, [r["max_error"] for r in sub], "o-", ms=3,
                  label=f"{name.replace('generalized_alpha_rho', 'gen-α ρ∞=')} (order {s['observed_order'][name]:.2f})")
    ax.loglog([0.02, 0.1], [0.0008, 0.02], "k:", lw=0.8, label="slope 2 (reference)")
    ax.set_xticks([0.02, 0.05, 0.1], ["0.02", "0.05", "0.1"])
    ax.minorticks_off()
    ax.set_xlabel("Δt / T")
    ax.set_ylabel("max |u − u₀ cos ωt| over 2 periods")
    ax.set_title("SDOF oscillator: observed order")
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=2)   # below the panel, off the curves
    t = np.linspace(0, 4 * T, 400)
    bx.plot(t / T, np.cos(omega * t), "k-", lw=1, label="exact")
    for name in dict.fromkeys(r["scheme"] for r in traces):
        sub = [r for r in traces if r["scheme"] == name]
        bx.plot([r["t"] / T for r in sub], [r["u"] for r in sub], "o-", ms=2.5, lw=0.8,
                label=name.replace("generalized_alpha_rho", "gen-α ρ∞="))
    bx.set_xlabel("t / T")
    bx.set_ylabel("u")
    bx.set_title("Δt = T/10: phase error and (numerical) damping")
    bx.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), ncol=4)   # below the panel, off the traces
    b = s["breathing"]
    cx.plot([r["t"] for r in breathing], [r["mean_u_R"] for r in breathing], "-", lw=1)
    cx.set_xlabel("t (units of γ)")
    cx.set_ylabel("mean radial displacement")
    cx.set_title(f"closed sphere h/R = 0.02, ν = 0.49: T$_{{FE}}$ = {b['period_fe']:.5f}\n"
                 f"thin shell {b['period_thin_shell']:.5f} ({100 * b['rel_error_vs_thin_shell']:.3f} %), "
                 f"exact thick {b['period_exact_thick']:.5f} ({100 * b['rel_error_vs_exact']:.3f} %)", fontsize=8.5)
    save(fig, RESULTS / "verification" / "stepper.png", [d / "summary.json"])


if __name__ == "__main__":
    figure_cli(main, __doc__)
