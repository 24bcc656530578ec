"""Issue 14, parts 2 and 3: the B = 26 dome past its n = 2 bifurcation, and its imperfection
sensitivity — on the coupled-harmonics model (scenes.dome_harmonics: harmonics 0, 2, 4 of one
symmetry class, the default dome mesh and element, the clamped base).

    python -m workflows.studies.b26_branch branch        # results/studies/b26_branch/  (~6 min once compiled)
    python -m workflows.studies.b26_branch imperfection  # results/studies/b26_imperfection/
    python -m workflows.studies.b26_branch_3d            # results/studies/b26_branch_3d/ (serial, ~10 min)

`branch` traces the axisymmetric path with the arc-length follower until the tangent gains a
negative pivot with the pressure still rising (the bifurcation), locates it by the zero of the
eigenvalue of K φ = ω² M φ nearest zero (linear between the two states that bracket it), switches
onto the bifurcated branch along that critical mode (solvers.continuation.branch) and follows the
branch until the pole is STOP_DEPTH of the dome height below the base plane. Along both it records
p, ΔV, the harmonic amplitudes and the inertia, counted for each control: under pressure control
the extra negative pivots of K; under volume control those of K on the tangent space of the
volume constraint, extra − 1 + [dV/dp > 0] (Haynsworth, with dV/dp = r_wᵀK⁻¹r_w read off the path
tangent). The same is done for refinement variants — the mesh twice as fine, harmonics to n = 6,
12 integration angles, half the path step — so every reported number has its check beside it.

`imperfection` adds a stress-free n = 2 shape imperfection (the critical mode, scaled to a largest
nodal displacement a) and traces each imperfect dome from zero past its pressure maximum:
p_max under pressure control (the first pressure maximum, where the dome snaps) and under volume
control (the first local maximum of the pressure on the part of the path a pump can hold — up to
the first volume maximum or the first state unstable at fixed volume — the thesis' definition of
a measured critical pressure; `p_highest_held_kPa` is the highest pressure on that part as far as
it was traced). It fits the Koiter law 1 − p_max/p_c = C (a/t)^k on the smallest
amplitudes and interpolates the amplitude that gives the thesis' volume-controlled measurement.
For B = 18 and B = 22 it reads how close any n ≥ 1 harmonic comes to their limit points from the
committed harmonic study (the lowest λ_n/λ_n(0) at the last state before P_cr).

workflows.studies.b26_branch_3d maps two states of the default branch into the 3D solid (scenes.dome_3d, quadratic
tetrahedra of size h = t/2, Taylor–Hood) and solves the 3D equilibrium at the same cavity volume
from them: the 3D pressure beside the branch's, and how far the 3D state moved from the mapped one.
"""

from __future__ import annotations

import math
import time

import numpy as np
from dolfinx import fem
from mpi4py import MPI

from parameters.published import SPECIMENS, THESIS
from scenes.dome import KPA, ML, DomeParams
from scenes.dome_harmonics import DomeHarmonicsScene
from solvers.continuation import ContinuationStopped
from solvers.continuation.branch import critical_pairs
from workflows.run.cli import Parser, check_interrupt, run_cli, say
from workflows.run.identity import RunIdentity
from workflows.run.output import begin_set, read_csv, result_path, write_csv, write_json
from workflows.run.provenance import write_meta

PARTS = ("branch", "imperfection")
SPECIMEN = "B26"
WAVES = (0, 2, 4)
ANGLES = 8
STEP_MAX = 1.0          # the path step (scaled arc length) on the axisymmetric part and on the branch
SWITCH_STEP = 0.5       # the first step along the critical mode
STOP_DEPTH = 0.15       # as workflows.studies.b26: the pole 15 % of the height below the base plane
MAX_STEPS = 160
# name → what differs from the default model (DomeParams changes, wave numbers, angles, step)
VARIANTS = {"default": {}, "mesh_x2": {"params": {"n_thickness": 4, "n_meridian": 48}},
            "harmonics_0_6": {"wave_numbers": (0, 2, 4, 6)}, "angles_12": {"n_angles": 12},
            "step_half": {"step_max": 0.5},
            # the corner model whose axisymmetric P_cr converged (workflows.studies.b26): corner elements t/32
            "corner_t32": {"corner_model": "corner_t32"}}
AMPLITUDES = (0.005, 0.01, 0.02, 0.05, 0.1, 0.2)        # a / t
KOITER_FIT = 3                                          # the smallest amplitudes in the Koiter fit
KNOCKDOWN_CHECK = {"amplitude": 0.05, "variant": "mesh_x2"}   # one amplitude redone on the refined mesh
TRUNCATION_CHECK = {"amplitudes": (0.1, 0.2), "variant": "harmonics_0_6"}   # the two about the measured value
ROW_COLUMNS = ["variant", "phase", "step", "s", "p_kPa", "dV_ml", "amp2_mm", "amp4_mm", "pole_depth", "extra_pivots",
               "volume_unstable", "dp_ds", "dV_ds", "newton_its", "min_J"]
H3D = 1.75              # mm, t/2: the committed 3D check's element size


# --- tracing -----------------------------------------------------------------------------------

def build(variant: str, comm: MPI.Comm, imperfect: bool = False, specimen: str = SPECIMEN):
    v = VARIANTS[variant]
    changes = dict(v.get("params", {}))
    if "corner_model" in v:
        from workflows.studies.b26 import dome_params

        changes["corner_refinement"] = dome_params(specimen, v["corner_model"], DomeParams.n_thickness).corner_refinement
    params = DomeParams(**SPECIMENS[specimen], stop_depth=STOP_DEPTH, max_steps=MAX_STEPS, **changes)
    scene = DomeHarmonicsScene(params, v.get("wave_numbers", WAVES), v.get("n_angles", ANGLES), imperfect, comm)
    return scene, v.get("step_max", STEP_MAX)


class Trace:
    """One coupled-harmonics path: the follower, the recorded rows and the critical-mode solver."""

    def __init__(self, scene: DomeHarmonicsScene, step_max: float, variant: str, keep_states: bool = False):
        self.scene, self.variant = scene, variant
        self.follower = f = scene.path_follower("branch_", step_max=step_max, step=min(0.5, step_max),
                                                max_steps=MAX_STEPS)
        self._M_form = None         # the mass of the critical-mode problem, compiled when first needed
        self.rows: list[dict] = []
        self.states: list[np.ndarray] = []
        self.keep_states = keep_states
        self.phase = "axisymmetric"
        f.on_accept = self._record
        f.start()

    def _record(self, record: dict) -> None:
        sc = self.scene
        pr = sc.probes()
        extra = record["extra_pivots"]
        # volume control: the inertia of K on the tangent space of the constraint V = const
        vol = extra - 1 + (1 if record["dload_ds"] * record["dresponse_ds"] > 0 else 0)
        self.rows.append({"variant": self.variant, "phase": self.phase, "step": record["step"], "s": record["s"],
                          "p_kPa": pr["p_kPa"], "dV_ml": pr["dV_ml"], "amp2_mm": pr.get("amp2_mm", 0.0),
                          "amp4_mm": pr.get("amp4_mm", 0.0), "pole_depth": pr["pole_depth"], "extra_pivots": extra,
                          "volume_unstable": vol, "dp_ds": record["dload_ds"], "dV_ds": record["dresponse_ds"],
                          "newton_its": record["newton_its"], "min_J": pr["min_J"]})
        if self.keep_states:
            self.states.append(sc.solid.w.x.array.copy())
        check_interrupt(sc.comm)

    def critical(self) -> tuple[float, np.ndarray, object]:
        """(ω², the mode's share in each harmonic, the mode as a PETSc Vec) nearest zero here."""
        sc = self.scene
        if self._M_form is None:
            self._M_form = fem.form(sc.solid.mass())
        value, vec = critical_pairs(self.follower.sys.K, self._M_form, sc.bcs, nev=2)[0]
        arr = vec.getArray(readonly=True)
        share = np.array([sc.comm.allreduce(float(np.sum(arr[sc.solid.harmonic_dofs(i)] ** 2)))
                          for i in range(len(sc.solid.wave_numbers))])
        return value, share / share.sum(), vec

    def to_bifurcation(self) -> dict | None:
        """Step until the pressure-controlled inertia rises with the pressure still rising; the
        bifurcation between the last two states (None if the limit point came first)."""
        f = self.follower
        while True:
            try:
                record = f.step()
            except ContinuationStopped as exc:
                raise RuntimeError(f"{self.variant}: the axisymmetric path failed before the bifurcation: {exc}") from exc
            if record["dload_ds"] <= 0:
                return None
            if record["extra_pivots"] >= 1:
                break
        a, b = f.previous, f.point
        value_b, share_b, mode = self.critical()
        f.restore_point(a)
        value_a, share_a, _ = self.critical()
        f.restore_point(b)
        frac = value_a / (value_a - value_b) if value_a > 0 > value_b else 1.0
        row_a, row_b = self.rows[-2], self.rows[-1]
        sc = self.scene
        dominant = int(np.argmax(share_b))
        return {"n": sc.solid.wave_numbers[dominant], "mode_share": float(share_b[dominant]),
                "p_kPa": row_a["p_kPa"] + frac * (row_b["p_kPa"] - row_a["p_kPa"]),
                "dV_ml": row_a["dV_ml"] + frac * (row_b["dV_ml"] - row_a["dV_ml"]),
                "omega2_before": value_a, "omega2_after": value_b, "p_before_kPa": row_a["p_kPa"],
                "p_after_kPa": row_b["p_kPa"], "mode": mode}

    def follow_branch(self, mode, step: float = SWITCH_STEP) -> tuple[str, str]:
        """Switch along `mode` and follow the branch to STOP_DEPTH: (how it ended, failure text)."""
        self.phase = "branch"
        self.follower.turn_along(mode, step)
        ended, failure = self.follower.run(lambda r: "pole_below_base" if self.rows[-1]["pole_depth"] >= STOP_DEPTH
                                           else None)
        return ended, ("" if failure is None else f"{failure}: {failure.diagnosis.get('last_reason', '')}")

    def destroy(self) -> None:
        self.follower.destroy()


def branch_features(rows: list[dict], bif: dict, extrema: list[dict], s_switch: float, V0: float) -> dict:
    """What the branch does: subcritical or not, where a pump (volume control) loses it."""
    br = [r for r in rows if r["phase"] == "branch"]
    if len(br) < 2:
        return {"subcritical": None, "left_symmetric_path": False}
    left = br[0]["amp2_mm"] > 1e-6
    # subcritical: the pressure falls along the branch as the n = 2 amplitude grows from zero
    sub = bool(br[0]["p_kPa"] < bif["p_kPa"] and br[1]["p_kPa"] < br[0]["p_kPa"] and br[1]["amp2_mm"] > br[0]["amp2_mm"])
    vmax = next((e for e in extrema if e["of"] == "response" and e["kind"] == "max" and e["s"] > s_switch), None)
    unstable_v = next((r for r in br if r["volume_unstable"] > 0), None)
    pmin = min(br, key=lambda r: r["p_kPa"])
    return {"subcritical": sub, "left_symmetric_path": left,
            "p_first_branch_kPa": br[0]["p_kPa"], "amp2_first_branch_mm": br[0]["amp2_mm"],
            "volume_stable_on_branch_start": br[0]["volume_unstable"] == 0,
            "first_volume_unstable": None if unstable_v is None else {k: unstable_v[k] for k in ("p_kPa", "dV_ml", "amp2_mm")},
            "volume_max": None if vmax is None else {"p_kPa": vmax["load"] * KPA, "dV_ml": (vmax["response"] - V0) * ML,
                                                     "s": vmax["s"]},
            "p_min_kPa": pmin["p_kPa"], "dV_at_p_min_ml": pmin["dV_ml"], "amp2_max_mm": max(r["amp2_mm"] for r in br),
            "pole_depth_reached": max(r["pole_depth"] for r in br)}


def trace_branch(variant: str, comm: MPI.Comm, keep_states: bool = False):
    t0 = time.perf_counter()
    scene, step_max = build(variant, comm)
    tr = Trace(scene, step_max, variant, keep_states)
    bif = tr.to_bifurcation()
    if bif is None:
        tr.destroy()
        return {"variant": variant, "bifurcation": None, "ended": "limit point first"}, tr
    s_switch = tr.follower.point.s
    n_axis = len(tr.rows)
    ended, failure = tr.follow_branch(bif.pop("mode"))
    feats = branch_features(tr.rows, bif, tr.follower.state.extrema, s_switch, scene.V0)
    out = {"variant": variant, "dofs": scene.num_dofs(), "wave_numbers": list(scene.solid.wave_numbers),
           "n_angles": scene.solid.n_angles, "step_max": step_max, "bifurcation": bif, "branch": feats,
           "ended": ended, "failure": failure, "axisymmetric_steps": n_axis, "branch_steps": len(tr.rows) - n_axis,
           "newton_its": tr.follower.state.newton_its, "wall_s": round(time.perf_counter() - t0, 1)}
    return out, tr


def p_on_branch_at(rows: list[dict], dV: float) -> float | None:
    """The branch's pressure at a cavity volume change (linear between its states; the first crossing)."""
    br = [r for r in rows if r["phase"] == "branch"]
    for a, b in zip(br, br[1:]):
        if (a["dV_ml"] - dV) * (b["dV_ml"] - dV) <= 0 and a["dV_ml"] != b["dV_ml"]:
            f = (dV - a["dV_ml"]) / (b["dV_ml"] - a["dV_ml"])
            return a["p_kPa"] + f * (b["p_kPa"] - a["p_kPa"])
    return None


def run_branch(comm: MPI.Comm, quiet: bool = False) -> None:
    t0 = time.perf_counter()
    rs = begin_set("studies", "b26_branch", comm=comm,
                   identity=RunIdentity("studies.b26_branch/branch", {"variants": list(VARIANTS), "stop_depth": STOP_DEPTH}))
    results, rows = [], []
    surface = None
    for variant in VARIANTS:
        res, tr = trace_branch(variant, comm, keep_states=False)
        if variant == "default":
            surface = buckled_surface(tr)
        results.append(res)
        rows += tr.rows
        tr.destroy()
        if not quiet:
            b, f = res["bifurcation"], res.get("branch", {})
            say(comm, f"  {variant}: {res.get('dofs')} dofs, bifurcation n = {b and b['n']} at "
                      f"{b and round(b['p_kPa'], 4)} kPa, subcritical {f.get('subcritical')}, p_min "
                      f"{f.get('p_min_kPa')}, ended {res['ended']} {res.get('failure', '')}, {res.get('wall_s')} s")
    default = results[0]
    ref_dV = default["bifurcation"]["dV_ml"] + 0.5 * (default["branch"]["dV_at_p_min_ml"] - default["bifurcation"]["dV_ml"])
    checks = []
    for res in results:
        vr = [r for r in rows if r["variant"] == res["variant"]]
        checks.append({"variant": res["variant"], "p_bifurcation_kPa": res["bifurcation"]["p_kPa"],
                       "subcritical": res["branch"]["subcritical"], "p_min_kPa": res["branch"]["p_min_kPa"],
                       "dV_check_ml": ref_dV, "p_at_dV_check_kPa": p_on_branch_at(vr, ref_dV), "ended": res["ended"]})
    base = checks[0]
    for c in checks:
        for key in ("p_bifurcation_kPa", "p_min_kPa", "p_at_dV_check_kPa"):
            c[key.replace("_kPa", "_rel_diff")] = (None if c[key] is None or base[key] is None
                                                   else (c[key] - base[key]) / base[key])
    out = rs.path
    write_csv(out / "path.csv", rows, ROW_COLUMNS, comm)
    write_json(out / "summary.json", {"specimen": SPECIMEN, "model": "coupled harmonics 0, 2, 4 (scenes.dome_harmonics) "
                                      "on the default dome mesh, clamped base", "runs": results, "checks": checks,
                                      "harmonic_study_n2_kPa": harmonic_study_bifurcation()}, comm)
    if comm.rank == 0 and surface is not None:
        np.savez_compressed(out / "buckled_surface.npz", **surface)
    write_meta(out, {"variants": {k: {kk: (list(vv) if isinstance(vv, tuple) else vv) for kk, vv in v.items()}
                                  for k, v in VARIANTS.items()},
                     "waves": list(WAVES), "angles": ANGLES, "step_max": STEP_MAX, "switch_step": SWITCH_STEP,
                     "stop_depth": STOP_DEPTH}, time.perf_counter() - t0, comm)
    rs.commit()


def harmonic_study_bifurcation() -> float | None:
    path = result_path("studies", "harmonic_stability", "crossings.csv")
    if not path.exists():
        return None
    row = next((r for r in read_csv(path) if r["specimen"] == SPECIMEN and r["model"] == "default"
                and int(r["n"]) == 2 and r["bifurcates"] is True), None)
    return None if row is None else row["p_kPa"]


def buckled_surface(tr: Trace, n_theta: int = 97) -> dict:
    """The outer and inner surfaces of the state on the branch where p is lowest before the pole
    passes the base plane (the buckled dome), revolved over the full turn: (n_theta, n_points, 3)
    arrays of current positions (x, y, z; y the axis), for the render. Only the current state is
    held, so this is called at the end of the branch: the last state is drawn."""
    from forms.functionals import BoundaryValues
    from geometry.dome import DomeMarker

    sc = tr.scene
    s = sc.solid
    theta = np.linspace(0.0, 2 * np.pi, n_theta)
    out = {"theta": theta}
    polar = lambda x: np.arctan2(x[:, 0], x[:, 1])  # noqa: E731
    for name, marker in (("outer", DomeMarker.OUTER), ("inner", DomeMarker.INNER)):
        pos = None
        for i, n in enumerate(s.wave_numbers):
            f = s.w.sub(2 * i).collapse()
            bv = BoundaryValues(f.function_space, sc.domain.facet_tags, marker, order_by=polar)
            vals = bv(f)
            if sc.comm.rank != 0:
                continue
            R, Y = bv.coordinates[:, 0], bv.coordinates[:, 1]
            if pos is None:
                pos = np.zeros((n_theta, len(R), 3))
                ur = np.zeros_like(pos[..., 0]); uz = np.zeros_like(ur); ut = np.zeros_like(ur)
                base = (R, Y)
            c, sn = np.cos(n * theta)[:, None], np.sin(n * theta)[:, None]
            if n == 0:
                ur += c * vals[:, 0]; uz += c * vals[:, 1]
            else:
                ur += c * 0.5 * (vals[:, 0] + vals[:, 2]); uz += c * vals[:, 1]; ut += sn * 0.5 * (vals[:, 0] - vals[:, 2])
        if sc.comm.rank == 0:
            R, Y = base
            th = theta[:, None]
            rr = R[None, :] + ur
            pos[..., 0] = rr * np.cos(th) - ut * np.sin(th)
            pos[..., 1] = Y[None, :] + uz
            pos[..., 2] = -(rr * np.sin(th) + ut * np.cos(th))
            out[name] = pos
    last = tr.rows[-1]
    out["p_kPa"], out["dV_ml"], out["amp2_mm"] = last["p_kPa"], last["dV_ml"], last["amp2_mm"]
    return out


# --- part 3: imperfections -----------------------------------------------------------------------

def mode_shape(scene: DomeHarmonicsScene, mode_vec) -> np.ndarray:
    """The critical mode's displacement (pressures zeroed) scaled to a largest nodal displacement
    of 1 mm: u_imp = a × this is an imperfection of amplitude a."""
    arr = np.zeros_like(scene.solid.w.x.array)
    n_owned = mode_vec.getLocalSize()
    arr[:n_owned] = mode_vec.getArray(readonly=True)
    keep = scene.solid.displacement_dofs()
    shape = np.zeros_like(arr)
    shape[keep] = arr[keep]
    amp = max(scene.harmonic_amplitude(i, shape) for i in range(len(scene.solid.wave_numbers)))
    return shape / amp


def imperfect_peak(scene: DomeHarmonicsScene, step_max: float, variant: str) -> dict:
    """Trace the imperfect dome past its first pressure maximum: p_max under either control."""
    tr = Trace(scene, step_max, variant)
    f = tr.follower
    state = {"past": False}

    def stop(record):
        r = tr.rows[-1]
        if r["dp_ds"] < 0:
            state["past"] = True
        if state["past"] and (r["volume_unstable"] > 0 or r["dV_ds"] < 0 or r["p_kPa"] < 0.8 * max(x["p_kPa"] for x in tr.rows)):
            return "past the maximum"
        if r["pole_depth"] >= STOP_DEPTH:
            return "pole_below_base"
        return None

    ended, failure = f.run(stop)
    ext = f.state.extrema
    pmax = next((e for e in ext if e["of"] == "load" and e["kind"] == "max"), None)
    vmax = next((e for e in ext if e["of"] == "response" and e["kind"] == "max"), None)
    p_pressure = None if pmax is None else pmax["load"] * KPA
    # a pump holds the path up to its first volume maximum, or up to a state unstable at fixed
    # volume; its record's first local maximum there is the volume-controlled critical pressure
    # (the thesis: "the local maxima of the actual measurement curve")
    ends = ([vmax["s"]] if vmax else []) + [r["s"] for r in tr.rows if r["volume_unstable"] > 0]
    s_end = min(ends, default=math.inf)
    held = [r["p_kPa"] for r in tr.rows if r["s"] <= s_end]
    p_volume = p_pressure if pmax is not None and pmax["s"] <= s_end else (max(held) if held else None)
    out = {"p_max_pressure_kPa": p_pressure, "p_max_volume_kPa": p_volume,
           "p_highest_held_kPa": max(held + ([p_pressure] if p_pressure and pmax["s"] <= s_end else []), default=None),
           "held_to_end": s_end == math.inf,
           "dV_at_p_max_ml": None if pmax is None else (pmax["response"] - scene.V0) * ML,
           "ended": ended, "failure": "" if failure is None else str(failure), "steps": len(tr.rows),
           "rows": tr.rows}
    tr.destroy()
    return out


def koiter_fit(rows: list[dict], p_c: float) -> dict | None:
    """1 − p_max/p_c = C (a/t)^k by least squares in log–log on the KOITER_FIT smallest amplitudes."""
    pts = [(r["amplitude_over_t"], 1.0 - r["p_max_pressure_kPa"] / p_c) for r in rows[:KOITER_FIT]
           if r["p_max_pressure_kPa"] is not None and r["p_max_pressure_kPa"] < p_c]
    if len(pts) < 2:
        return None
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    k, logc = np.polyfit(x, y, 1)
    return {"exponent": float(k), "coefficient": float(np.exp(logc)), "amplitudes": [p[0] for p in pts],
            "symmetric_bifurcation_exponent": 2.0 / 3.0}


def amplitude_for(rows: list[dict], key: str, target: float) -> float | None:
    """The amplitude a/t at which `key` falls to `target` (linear in log a between two runs)."""
    pts = [(r["amplitude_over_t"], r[key]) for r in rows if r[key] is not None]
    for (a0, p0), (a1, p1) in zip(pts, pts[1:]):
        if (p0 - target) * (p1 - target) <= 0 and p0 != p1:
            f = (target - p0) / (p1 - p0)
            return float(math.exp(math.log(a0) + f * (math.log(a1) - math.log(a0))))
    return None


def near_misses(specimen: str) -> dict:
    """How close an n ≥ 1 harmonic comes to instability on the specimen's axisymmetric path (the
    committed harmonic study): the lowest λ_n/λ_n(0) at the last state before the path's own
    inertia rises (the limit point), and the lowest over the whole traced path."""
    path = result_path("studies", "harmonic_stability", "modes.csv")
    rows = [r for r in read_csv(path) if r["specimen"] == specimen and r["model"] == "default" and int(r["n"]) >= 1]
    first_extra = min((r["step"] for r in rows if r["path_extra_pivots"] > 0), default=math.inf)
    last_step = max(r["step"] for r in rows if r["step"] < first_extra)
    low = min((r for r in rows if r["step"] == last_step), key=lambda r: r["lambda_ratio"])
    lowest = min(rows, key=lambda r: r["lambda_ratio"])
    return {"specimen": specimen, "before_limit": {"n": int(low["n"]), "lambda_ratio": low["lambda_ratio"],
                                                   "p_kPa": low["p_kPa"], "unstable": int(low["unstable"])},
            "whole_path": {"n": int(lowest["n"]), "lambda_ratio": lowest["lambda_ratio"], "p_kPa": lowest["p_kPa"],
                           "dV_ml": lowest["dV_ml"], "unstable": int(lowest["unstable"])}}


def run_imperfection(comm: MPI.Comm, quiet: bool = False) -> None:
    t0 = time.perf_counter()
    rs = begin_set("studies", "b26_imperfection", comm=comm,
                   identity=RunIdentity("studies.b26_branch/imperfection", {"amplitudes": list(AMPLITUDES)}))
    t = SPECIMENS[SPECIMEN]["t"]
    table, paths = [], []
    mode_info = {}
    runs = {"default": AMPLITUDES, KNOCKDOWN_CHECK["variant"]: (KNOCKDOWN_CHECK["amplitude"],),
            TRUNCATION_CHECK["variant"]: TRUNCATION_CHECK["amplitudes"]}
    for variant, amps in runs.items():
        scene, step_max = build(variant, comm, imperfect=True)
        tr = Trace(scene, step_max, variant)
        bif = tr.to_bifurcation()
        shape = mode_shape(scene, bif.pop("mode"))
        tr.destroy()
        mode_info[variant] = bif
        for a in amps:
            scene.set_imperfection(shape, a * t)
            res = imperfect_peak(scene, step_max, variant)
            for r in res.pop("rows"):
                paths.append({"amplitude_over_t": a, **r})
            table.append({"variant": variant, "amplitude_over_t": a, "amplitude_mm": a * t, **res,
                          "knockdown_pressure": None if res["p_max_pressure_kPa"] is None
                          else res["p_max_pressure_kPa"] / bif["p_kPa"]})
            if not quiet:
                say(comm, f"  {variant} a/t = {a}: p_max {res['p_max_pressure_kPa']} (pressure), "
                          f"{res['p_max_volume_kPa']} (volume), {res['ended']} {res['failure']}")
    default = [r for r in table if r["variant"] == "default"]
    p_c = mode_info["default"]["p_kPa"]
    check = next(r for r in table if r["variant"] == KNOCKDOWN_CHECK["variant"])
    truncated = [r for r in table if r["variant"] == TRUNCATION_CHECK["variant"]]
    same = next(r for r in default if r["amplitude_over_t"] == KNOCKDOWN_CHECK["amplitude"])
    measured = THESIS["measured_volume"][SPECIMEN]
    summary = {"specimen": SPECIMEN, "p_bifurcation_kPa": p_c, "bifurcation": mode_info,
               "imperfection": [{k: r[k] for k in ("amplitude_over_t", "p_max_volume_kPa", "p_max_pressure_kPa",
                                                    "knockdown_pressure", "ended")} for r in default],
               "koiter": koiter_fit(default, p_c),
               "measured_volume_kPa": measured,
               "amplitude_for_measured": amplitude_for(default, "p_max_volume_kPa", measured),
               "knockdown_check": {"amplitude_over_t": KNOCKDOWN_CHECK["amplitude"], "variant": check["variant"],
                                   "p_max_kPa": check["p_max_pressure_kPa"], "default_p_max_kPa": same["p_max_pressure_kPa"],
                                   "rel_diff": (check["p_max_pressure_kPa"] - same["p_max_pressure_kPa"])
                                   / same["p_max_pressure_kPa"]},
               "truncation_check": {"variant": TRUNCATION_CHECK["variant"], "rows": [
                   {"amplitude_over_t": r["amplitude_over_t"], "p_max_kPa": r["p_max_pressure_kPa"],
                    "default_p_max_kPa": next(d["p_max_pressure_kPa"] for d in default
                                              if d["amplitude_over_t"] == r["amplitude_over_t"]),
                    "p_max_volume_kPa": r["p_max_volume_kPa"]} for r in truncated],
                   "amplitude_for_measured": amplitude_for(truncated, "p_max_volume_kPa", measured)},
               "other_specimens": [near_misses(s) for s in ("B18", "B22")]}
    for r in summary["truncation_check"]["rows"]:
        r["rel_diff"] = (r["p_max_kPa"] - r["default_p_max_kPa"]) / r["default_p_max_kPa"]
    out = rs.path
    write_csv(out / "peaks.csv", table, ["variant", "amplitude_over_t", "amplitude_mm", "p_max_pressure_kPa",
                                         "p_max_volume_kPa", "p_highest_held_kPa", "held_to_end", "dV_at_p_max_ml", "knockdown_pressure", "ended", "failure",
                                         "steps"], comm)
    write_csv(out / "paths.csv", paths, ["amplitude_over_t"] + ROW_COLUMNS, comm)
    write_json(out / "summary.json", summary, comm)
    write_meta(out, {"amplitudes": list(AMPLITUDES), "koiter_fit": KOITER_FIT, "knockdown_check": KNOCKDOWN_CHECK,
                     "truncation_check": {**TRUNCATION_CHECK, "amplitudes": list(TRUNCATION_CHECK["amplitudes"])},
                     "waves": list(WAVES), "angles": ANGLES, "step_max": STEP_MAX}, time.perf_counter() - t0, comm)
    rs.commit()


# --- command line ----------------------------------------------------------------------------------

def build_parser() -> Parser:
    parser = Parser("python -m workflows.studies.b26_branch", __doc__)
    parser.add_argument("part", choices=PARTS, help="branch (part 2) or imperfection (part 3)")
    parser.add_argument("--quiet", action="store_true")
    return parser


def plan(argv=None):
    """The validated command line (nothing written)."""
    return build_parser().parse(argv)


def main(argv=None) -> None:
    args = plan(argv)
    comm = MPI.COMM_WORLD
    if args.part == "branch":
        run_branch(comm, args.quiet)
    else:
        run_imperfection(comm, args.quiet)


if __name__ == "__main__":
    run_cli(main)
