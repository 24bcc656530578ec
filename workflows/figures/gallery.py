"""results/README.md: the gallery of every figure, with a one-line caption, the seed figure or
table it reproduces, and the headline numbers read from the result files (never typed in).

    python -m workflows.figures.gallery
"""

from __future__ import annotations


from workflows.figures.style import figure_cli, output_path
from workflows.run.output import RESULTS, atomic_write, read_csv, read_json
from workflows.run.provenance import relative

GALLERY = [
    # (file, what it shows and what to see in it, what it reproduces)
    ("verification/sphere_inflation.png", "thick incompressible neo-Hookean sphere (A/B = 0.9) inflated by follower "
     "pressure against the closed form. See: the FE points on the closed-form curve up to 95 % of P_max, and the "
     "error falling fast with the mesh (observed order in the title), far below the 0.5 % target", "analytic check (no seed)"),
    ("verification/stepper.png", "time steppers on an oscillator and on the breathing of a closed thin sphere. See: "
     "second order for every generalized-α and Newmark, less for backward Euler and its damping of the "
     "trace, and the breathing period against thin- and thick-shell theory (title)", "analytic checks (no seed)"),
    ("snap_through/assembly.png", "the thesis' full assembly (dome, ring, rigid outer cap) with the points P1…P9 "
     "of its Appendix A. See: the ring under the cap at the dome's foot, which the default model replaces by a "
     "clamped base", "thesis Fig 3.1, Fig A.1, eqs A.10–A.29"),
    ("snap_through/pv_paths.png", "P–ΔV paths of the three specimens by arc length and their pole displacement. See: "
     "B = 18 and 22 snap near the thesis' P_cr (dotted), B = 26 far above it, with a snap-back (square)",
     "thesis Fig 6.1, Fig 3.4, Table 6.2"),
    ("snap_through/meridians.png", "deformed meridians along each path, the critical state in red. See: at P_cr the "
     "pole has barely moved; the inversion happens after it", "thesis Fig 6.1 (shapes)"),
    ("snap_through/render_B22.png", "the revolved B = 22 dome on its way up, at P_cr and after the snap, coloured "
     "by the von Mises stress (log scale, one colour bar). See: the stress growing along the path and, after the snap, "
     "highest around the inverted pole", "thesis Fig 3.3 (deformed model)"),
    ("snap_through/snap_B22.gif", "animation: the B = 22 dome's meridional section along its arc-length path to "
     "past inversion, with the P–ΔV path, a moving marker and P_cr", "thesis Fig 3.3, Fig 6.1 (animated)"),
    ("snap_through/controls_B26.png", "pressure control, volume control and arc length on B = 26 (real runs). See: "
     "each control stops where it must (✕), on the same equilibria; only arc length passes both", "thesis Fig 2.4/2.5, made real"),
    ("snap_through/table_6_7_bars.png", "critical pressures by method, the thesis' columns and ours (hatched). See: "
     "Zoelly with the table's E three times too high; our clamped FE near the thesis' FE except for B = 26",
     "thesis Fig 6.4, Table 6.7"),
    ("snap_through/table_6_7_errors.png", "relative differences against the thesis' FE and against ours, each bar "
     "drawn from its own column. See: which estimates lie near which FE; † marks the "
     "mesh-dependent sandwich variant", "thesis Fig 6.5"),
    ("snap_through/equivalent_circle.png", "equivalent circles and the analytical estimates beside our FE. See: the "
     "circles match the thesis' Table 6.5; Table 6.6 only with E = 0.432 MPa (3× the stated)",
     "thesis Fig 5.2, Tables 6.5, 6.6, eq. 6.3–6.5"),
    ("snap_through/mesh_study.png", "mesh independence: the thesis' M = 2, 4, 8 rule and our refinement of P_cr. "
     "See: its three curves coincide; our P_cr converges at order < 1 (the clamped corner), "
     "the default mesh (star) close to the finest", "thesis Fig B.2"),
    ("snap_through/energy_released.png", "energy a pressure-held snap releases: the area between P_cr and the path "
     "after it. See: it grows with B; every bar is a lower bound, the area up to the stop depth (the paths end "
     "there, before regaining P_cr), the same to 0.1 % at an eighth of the step",
     "thesis §3.2.2"),
    ("snap_through/ring_vs_clamped.png", "the thesis' ring (tied under the cap, or held above and below) against the "
     "clamped base. See: the support moves P_cr by up to a factor 3 (B = 26); the sandwich paths turn back after "
     "P_cr (cut, ✕) and its P_cr moves with the mesh (dotted)", "model adequacy (thesis Appendix A assembly)"),
    ("unfolding/collapse.png", "FE collapse of the opened shell, both supports. See: the rim relaxes within ~0.1 γ "
     "(the paper's model falls through zero ten times faster, bottom left), then the shell swings in one slow "
     "mode that holds nearly all of the forward state (bottom right), and u_R first crosses zero only after ~13 γ", "paper Figs 10, 15"),
    ("unfolding/render.png", "the opened shell revolved, at release, after the rim's relaxation, half-way to "
     "t*_radial and at it, displacement magnified, coloured by the von Mises stress. See: the stress at the rim "
     "and the polar support at release, then bands of the membrane waves", "paper Fig 1 (shape), Figs 10, 15"),
    ("unfolding/unfolding.gif", "animation: the opened shell after the rim's release, displacement magnified (factor "
     "on the frame), with the rim displacements against time and t*_polar, t*_radial marked", "paper Figs 10, 15 (animated)"),
    ("unfolding/forward.png", "forward picture, FE beside the paper's asymptotics. See: the paper's model moves the rim "
     "hundreds of times as far and thins it where the FE barely changes it; its own mass loss is far below the "
     "0.6 % its text states (numbers on the panels)", "paper Figs 4–9"),
    ("unfolding/sweeps.png", "collapse times against μ_r, ν and thickness, FE and the paper's model. See: the FE's "
     "radial t* two to three orders of magnitude above the paper's models, and its rim half time near the paper's "
     "radial reading; all fall with μ_r; in ν the FE is flat where the paper's readings fall, in thickness it falls "
     "(t* −12 %, half time −22 % from 0.02 to 0.10) where they stay flat "
     "(the FE's t*_polar, not drawn, is in sweeps/study.csv: at thickness 0.08 it is the next echo, 6.94 γ)",
     "paper Figs 11–13"),
    ("unfolding/model_only.png", "the paper's model where no FE curve exists: det M(K), the rim's radial terms, "
     "the polar collapse under grid refinement, the radial collapse, its mass. See: the printed polar equation's "
     "t̂* falls with the grid (ill-posed)", "paper Figs 2, 3, 10, 14, 15"),
    ("unfolding/convergence.png", "convergence of the five headlines in the elements through the thickness, along "
     "the meridian and the adaptive step's tolerance, one at a time and all together. See: refined alone, a "
     "parameter can raise an error (the default's errors partly cancel); refined together every headline "
     "converges", "accuracy (no seed)"),
    ("studies/pareto.png", "speed against accuracy: P_cr over mesh families; the unfolding's worst headline error "
     "over thickness, meridian, tolerance and ρ∞ (cost relative to the default in the same study), and over model "
     "fidelity. See: the default on the unfolding's front (every cheaper setting misses 0.5 %)", "studies (no seed)"),
    ("studies/stability.png", "integrators where they fail or differ. See: Newmark keeps the noise a step change "
     "excites, backward Euler loses most of the energy, central differences explode just above Δt_crit",
     "studies (no seed)"),
    ("studies/pcr_methods.png", "speed against accuracy of P_cr by method. See: P1 penalty locks as κ/μ grows, "
     "P2 penalty is best at an intermediate κ/μ, the mixed elements are the most accurate for their cost", "studies (no seed)"),
    ("studies/harmonic_stability.png", "non-axisymmetric stability along the axisymmetric paths: the lowest "
     "eigenvalue of each Fourier harmonic n, each up to its first zero (the dots: solved for). See: B = 18 and 22 stay stable for n ≥ 1; for B = 26 n = 2 crosses "
     "zero long before its axisymmetric P_cr", "model adequacy; thesis §6.2 (B = 26 snapped early)"),
    ("studies/b26.png", "the B = 26 dome (`make b26`, not in figures): axisymmetric P_cr under refinement for each "
     "corner model, P_cr against the corner element alone, the pump at the thesis' 400 ml/min, and the six measured "
     "critical pressures beside the thesis' FE and ours. See: with the corner elements held at t/32 the rest of the "
     "mesh converges P_cr (six levels within 0.02 %), while refining the clamped corner itself raises P_cr a little "
     "with every halving until, with corner elements of a few hundredths of a millimetre, the path fails before "
     "P_cr; the pump reaches every pressure maximum quasi-statically; the table says what stays unexplained "
     "(the n = 2 branch and the imperfections: b26_branch.png)", "thesis Tables 6.2–6.4, §6.1.2"),
    ("studies/b26_branch.png", "the B = 26 dome past its n = 2 bifurcation (`make b26`, not in figures), on the "
     "coupled-harmonics model (n = 0, 2, 4 at 8 angles): the pressure–volume path of the branch beside the "
     "axisymmetric one and the imperfect domes, the harmonic amplitudes and the stability along the branch, and "
     "the knock-down by an n = 2 imperfection. See: the bifurcation is subcritical (the pressure falls as the n = 2 "
     "buckle grows) and a pump holds the buckled dome; the knock-down follows Koiter's 2/3 power at small "
     "amplitudes; the branch stops where det F collapses at the clamped corner", "thesis §6.1.2, Tables 6.3–6.4"),
    ("studies/b26_branch_render.png", "pyvista render of the buckled B = 26 dome (the last traced state of the "
     "n = 2 branch), coloured by the outer surface's distance from the axis against its mean over the turn, beside "
     "the branch and the axisymmetric path. See: two lobes pushed in, two pushed out, the pole hardly moved",
     "thesis §6.1.2"),
    ("studies/dynamic_snap.png", "dynamic snap-through of B = 22 under a pressure ramp (two rates) and a pump flow. "
     "See: the ramps snap (the pole falls to the base plane within about one dry period), the pump passes "
     "the pressure maximum with ringing but no snap", "thesis §7 future work"),
    ("studies/ogden.png", "P_cr across second-order Ogden sets with μ0 = 48 kPa. See: a few % at most: no material "
     "explains B = 26", "thesis §4.1.4 (lost fit)"),
    ("studies/continuation.png", "the path follower's settings swept one at a time around its defaults: Newton "
     "iterations of the three domes' paths and the worst error of any critical point against fine references. "
     "See: the defaults sit at the fewest iterations among settings that keep every critical point within 1e-5; "
     "Hermite interpolation without the extremum solve is cheaper but ~1e-3 off", "speed and accuracy (no seed)"),
    ("atlas/atlas_pcr.png", "the design atlas (225 domes on Dask, A = 22 mm, clamped, μ = 48 kPa): P_cr/μ over B/A "
     "and t/A, one map per opening angle θ. See: P_cr grows steeply with t/A and with B/A (deeper, more curved "
     "caps), so a designer moves P_cr most cheaply with the wall thickness; a thick, shallow dome has no pressure "
     "maximum at all (red ○: it inverts without snapping)", "thesis §1 'automatic simulation environment' (the scan "
     "it built for and never ran)"),
    ("atlas/atlas_snap_back.png", "the kind of path across the atlas and the pressure minimum after the snap. See: "
     "where a dome snaps back (the volume turns back after P_cr: a volume-controlled test jumps) and where the "
     "pressure falls after the snap, relative to P_cr (it stays above zero on every traced path; deepest, to 0.15 P_cr, "
     "for the deep thin domes that snap back); and where the path failed after P_cr before a snap-back could "
     "show (27 domes, all with t/A ≥ 0.16: unknown, not 'no')", "thesis §3.2 (snap-back)"),
    ("atlas/atlas_phase.png", "phase diagram: along the axisymmetric path, does the limit point come first or a "
     "non-axisymmetric harmonic n (digit), and at what fraction of P_cr. See: the share of the family where the "
     "axisymmetric model's P_cr is not the dome's (it buckles into n lobes first, like B = 26): there a designer "
     "must not trust an axisymmetric P_cr", "model adequacy; thesis §6.2 (B = 26 snapped early)"),
    ("atlas/atlas_energy.png", "energy a pressure-held snap releases across the atlas, and relative to P_cr ΔV_cr. "
     "See: which domes give the largest release per snap (an actuator's stroke energy); dots mark lower bounds",
     "thesis §3.2.2 (energy), over the family"),
    ("atlas/atlas_models.png", "the thesis' empirical law (fitted on specimens 1–2) and Zoelly on the equivalent "
     "circle as error maps against the atlas. See: where a closed form may stand in for the FE (inside ±20 %) and "
     "how far off it is elsewhere (median errors on the panels)", "thesis eq. 6.3, eqs 5.8–5.10, Table 6.6"),
    ("atlas/atlas_design.png", "design chart: contours of P_cr (kPa) over B and t in mm for each θ, with snap-back, "
     "snap-back unknown (the path failed after P_cr), early non-axisymmetric buckling, no snap and rejected "
     "geometry hatched. See: pick the contour of the target "
     "P_cr and read (B, t, θ) on it outside the hatching (P_cr scales with μ)", "design use of the thesis' model"),
    ("benchmarks/bench.png", "the dome paths and the unfolding run against their targets, each path's iterations "
     "and factorisations, the time per Newton iteration against one assembly + LU of the same system, and where "
     "one B = 22 path spends its time", "speed (no seed)"),
    ("benchmarks/peer_front.png", "speed against accuracy of P_cr and ΔV at P_cr: ours along its front beside "
     "dolfiny's Crisfield and PETSc's SNESNEWTONAL at every fixed step, the same meshes and forms, one process. "
     "See: at each accuracy a peer reaches, how much longer its fastest run takes than ours (column titles); "
     "the fixed steps that fail (crosses)", "speed and robustness against peers (no seed)"),
    ("benchmarks/peer_unfolding.png", "the unfolding's integrators side by side with dolfiny's ODEInt2. See: the "
     "same traces and collapse times (differences in the last panel) and the cost of each", "speed against a peer (no seed)"),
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
        a = _load("atlas/summary.json")
        e, z = a["error_empirical"], a["error_zoelly"]
        lines.append(f"- Design atlas: {a['cases']} domes, {a['run']} traced, {a['rejected']} rejected by the thesis' "
                     f"constraints, {a['failed']} failed to run; a non-axisymmetric mode or a local instability comes "
                     f"before P_cr in {a['bifurcation_first'] + a['local_first']} of {a['run']} "
                     f"({100 * a['instability_first_share']:.0f} %; n = 1 with the limit point, within 1 % of P_cr, in "
                     f"{a['with_limit_point']} more); the empirical law fitted on B18/B22 is off by "
                     f"{100 * e['median']:.0f} % (median; max {100 * e['max']:.0f} %), Zoelly by {100 * z['median']:.0f} %; "
                     + (f"the sweep from nothing took {a['sweeps']['from_nothing']['wall_s'] / 60:.1f} min on "
                        f"{a['sweeps']['from_nothing']['workers']} Dask workers "
                        if a["sweeps"]["from_nothing"] else "")
                     + f"({a['case_wall_s_sum'] / 60:.0f} min of case time).")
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
    for path, caption, seed in GALLERY:
        if (RESULTS / path).exists():
            out += [f"### {path}", "", caption + ".", f"Reproduces: {seed}.", "", f"![{path}]({path})", ""]
    path = output_path(RESULTS / "README.md")
    with atomic_write(path) as fh:
        fh.write("\n".join(out))
    print(f"wrote {relative(path)}")


if __name__ == "__main__":
    figure_cli(main, __doc__, several=True)
