"""results/README.md: the gallery of every figure, with a one-line caption, the seed figure or
table it reproduces, and the headline numbers read from the result files (never typed in).

    python -m workflows.figures.gallery
"""

from __future__ import annotations

from workflows.output import RESULTS, atomic_write, read_csv, read_json

GALLERY = [
    # (file, caption, what it reproduces)
    ("verification/sphere_inflation.png", "thick incompressible neo-Hookean sphere (A/B = 0.9) inflated by follower "
     "pressure to 95 % of P_max against the closed form; error against mesh size", "analytic check (no seed)"),
    ("verification/stepper.png", "time steppers: SDOF error and observed orders, traces of three schemes, the "
     "breathing mode of a closed thin sphere", "analytic checks (no seed)"),
    ("snap_through/assembly.png", "the thesis' full assembly (dome, ring, rigid outer cap) with the points P1…P9 "
     "of its Appendix A, for the three specimens", "thesis Fig 3.1, Fig A.1, eqs A.10–A.29"),
    ("snap_through/pv_paths.png", "P–ΔV paths of the three specimens by arc length, P_cr and volume maxima marked, "
     "the thesis' P_cr dotted", "thesis Fig 6.1, Fig 3.4, Table 6.2"),
    ("snap_through/meridians.png", "deformed meridians along each path, the critical state in red", "thesis Fig 6.1 (shapes)"),
    ("snap_through/render_B22.png", "pyvista render of the revolved B = 22 dome before, at and after the snap",
     "thesis Fig 3.3 (deformed model)"),
    ("snap_through/snap_B22.gif", "animation: the B = 22 dome's meridional section along its arc-length path to "
     "past inversion, with the P–ΔV path, a moving marker and P_cr", "thesis Fig 3.3, Fig 6.1 (animated)"),
    ("snap_through/controls_B26.png", "pressure control stops at the pressure maximum, volume control at the volume "
     "maximum, arc length passes both (real runs)", "thesis Fig 2.4/2.5, made real"),
    ("snap_through/table_6_7_bars.png", "critical pressures by method with our FE columns", "thesis Fig 6.4, Table 6.7"),
    ("snap_through/table_6_7_errors.png", "relative differences against the thesis' FE and against ours",
     "thesis Fig 6.5"),
    ("snap_through/equivalent_circle.png", "equivalent circles and the analytical estimates (Zoelly with the stated "
     "and the Table-6.6 E, the empirical law) beside our FE", "thesis Fig 5.2, Tables 6.5, 6.6, eq. 6.3–6.5"),
    ("snap_through/mesh_study.png", "mesh independence: the thesis' M = 2, 4, 8 rule and our refinement of P_cr "
     "with the observed order", "thesis Fig B.2"),
    ("snap_through/energy_released.png", "energy a pressure-held snap releases, per specimen", "thesis §3.2.2"),
    ("snap_through/ring_vs_clamped.png", "the thesis' ring (tied under the cap, or held above and below) against the "
     "clamped base", "model adequacy (thesis Appendix A assembly)"),
    ("unfolding/collapse.png", "FE collapse of the opened shell, both supports: rim displacements, the first 0.6 γ, "
     "the forward state's modal content", "paper Figs 10, 15"),
    ("unfolding/unfolding.gif", "animation: the opened shell after the rim's release, displacement magnified (factor "
     "on the frame), with the rim displacements against time and t*_polar, t*_radial marked", "paper Figs 10, 15 (animated)"),
    ("unfolding/forward.png", "forward picture, FE beside the paper's asymptotics", "paper Figs 4–9"),
    ("unfolding/sweeps.png", "collapse times against μ_r, ν and thickness, FE and the paper's model",
     "paper Figs 11–13"),
    ("unfolding/model_only.png", "the paper's model where no FE curve exists: det M(K), the rim's radial terms, "
     "the polar collapse under grid refinement, the radial collapse", "paper Figs 2, 3, 10, 15"),
    ("unfolding/convergence.png", "convergence of the FE collapse measures in Δt and mesh", "accuracy (no seed)"),
    ("studies/pareto.png", "speed against accuracy: P_cr over mesh families, the unfolding's collapse measures "
     "over model fidelity and Δt", "studies (no seed)"),
    ("studies/stability.png", "integrators where they fail or differ: dissipation, a step change under Newmark, "
     "explicit central differences around the critical step", "studies (no seed)"),
    ("studies/pcr_methods.png", "speed against accuracy of P_cr by method: mixed P2+/P1ᵈⁱˢᶜ, Taylor–Hood P2/P1 and "
     "P3/P2, penalty P2 and P1 (κ/μ = 10…10⁴: P1 locks), arc length, volume and pressure control", "studies (no seed)"),
    ("studies/harmonic_stability.png", "non-axisymmetric stability along the axisymmetric paths: the lowest "
     "eigenvalue of each Fourier harmonic n against ΔV, and where each first bifurcates (B = 26: n = 2 long "
     "before its axisymmetric limit point)", "model adequacy; thesis §6.2 (B = 26 snapped early)"),
    ("studies/dynamic_snap.png", "dynamic snap-through of B = 22 by generalized-α under a pressure ramp (two rates) "
     "and a pump flow: pole displacement, kinetic energy, p–ΔV on the quasi-static path", "thesis §7 future work"),
    ("studies/ogden.png", "P_cr across second-order Ogden sets with μ0 = 48 kPa", "thesis §4.1.4 (lost fit)"),
    ("benchmarks/bench.png", "wall times of the full runs (warm, one core) against their targets and against one "
     "assembly + LU solve of the same system", "speed (no seed)"),
    ("benchmarks/peer_dolfiny.png", "peer comparison with dolfiny 0.9.0 on the same meshes and forms: P–ΔV of our "
     "arc length and dolfiny's Crisfield (fixed steps; where they fail), wall times, the unfolding traces of both "
     "generalized-α integrators and their difference", "speed and robustness against a peer (no seed)"),
]


def _load(path):
    return read_json(RESULTS / path)


def headline() -> list[str]:
    lines = []
    try:
        s = _load("verification/sphere_inflation/meta.json")["results"]["sphere_inflation"]
        lines.append(f"- Sphere inflation: max pressure error {s['max_pressure_error']:.2e} along the path "
                     f"({s['dofs']} dofs).")
        b = _load("verification/stepper/summary.json")
        lines.append(f"- Breathing period of the closed sphere: FE {b['breathing']['period_fe']:.5f} γ, thin-shell "
                     f"theory {b['breathing']['period_thin_shell']:.5f} ({100 * b['breathing']['rel_error_vs_thin_shell']:.3f} %).")
        rows = read_csv(RESULTS / "snap_through" / "summary.csv")
        thesis = read_csv(RESULTS / "snap_through" / "table_6_7.csv")
        th = {r["case"]: r["simulated"] for r in thesis}
        lines.append("- P_cr (clamped base, neo-Hookean μ = 48 kPa): " + ", ".join(
            f"{r['case']} {r['p_cr_kPa']:.3f} kPa (thesis {th[r['case']]:.3f})" for r in rows) + ".")
        u = _load("unfolding/summary.json")
        lines.append(f"- Unfolding (paper support): rim relaxation half time {u['relaxation_half_time']:.4f} γ, "
                     f"t*_radial {u['t_star_radial']:.2f} γ (first natural period {u['mode_periods'][0]:.1f} γ); "
                     f"the paper's t̂* = {u['paper_reported']['t_star_polar']} (polar), ≈ {u['paper_reported']['t_star_radial']} "
                     f"(radial); its model re-implemented: printed reading {u['paper_model']['t_star_polar']:.4f} at N = 200 "
                     f"(grid-dependent), linear reading {u['paper_model']['t_star_polar_linear_reading']:.4f}.")
    except (FileNotFoundError, KeyError, TypeError) as exc:
        lines.append(f"- (headline numbers incomplete: {exc})")
    return lines


def main() -> None:
    out = ["# Results", "", "Every figure below is regenerated by `make figures` from the code and parameters in "
           "this repository; each folder's `meta.json` records the parameters, versions, git revision and wall time.",
           "", "## Headline numbers (read from the result files)", "", *headline(), "", "## Gallery", "",
           "| figure | what it shows | reproduces |", "|---|---|---|"]
    for path, caption, seed in GALLERY:
        mark = "" if (RESULTS / path).exists() else " (missing)"
        out.append(f"| [{path}]({path}){mark} | {caption} | {seed} |")
    out.append("")
    for path, caption, _ in GALLERY:
        if (RESULTS / path).exists():
            out += [f"### {path}", "", caption + ".", "", f"![{path}]({path})", ""]
    with atomic_write(RESULTS / "README.md") as fh:
        fh.write("\n".join(out))
    print(f"wrote {RESULTS / 'README.md'}")


if __name__ == "__main__":
    main()
