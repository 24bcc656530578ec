"""Model adequacy of the axisymmetric dome: does a non-axisymmetric mode come before the
axisymmetric limit point? A Fourier-harmonic stability check along the traced path.

    python -m workflows.studies.harmonic_stability [--specimens B18,B22,B26] [--harmonics 0-8]

At every accepted arc-length step of each specimen's path (the default dome model, at the path's
own steps) and at its located limit point, the Hessian of the total potential for each
circumferential wave number n is factorised (solvers.harmonic_stability): its inertia counts the
unstable harmonic-n modes and its eigenvalue nearest zero, λ_n = ω_n² of the dry dome, is tracked
(divided by its value in the unloaded state). Where a harmonic turns unstable between two samples
the state where λ_n = 0 is solved for (equilibria on the path at trial arc lengths); a low minimum
of a stable harmonic is located the same way. n = 0 must turn unstable exactly where the path's own
inertia does, at the pressure maximum: a built-in check, at every state and between n = 0's solved
zero and the follower's located limit point. Writes results/studies/harmonic_stability/{modes.csv
(kind: state, limit_point, zero, minimum), crossings.csv, summary.json, meta.json}.
"""

from __future__ import annotations

import math
import time

from mpi4py import MPI

from geometry.dome import DomeMarker
from parameters import ParameterError, check_choice
from scenes.dome import SPECIMENS, DomeParams, DomeScene, check_specimen
from scenes.dome import KPA, ML
from scenes.dome_path import critical_points
from solvers.continuation import PathFollower
from solvers.continuation.extrema import equilibrium_in_step
from solvers.continuation.path import PathPoint
from solvers.harmonic_stability import HarmonicStability
from workflows.run.cases import folder_for
from workflows.run.cli import Parser, apply_petsc_options, check_interrupt, petsc_identity, run_cli, say, validate_out
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, write_csv, write_json
from workflows.run.provenance import write_meta

MODE_COLUMNS = ["specimen", "model", "kind", "step", "s", "p_kPa", "dV_ml", "pole_depth", "n", "unstable", "lambda",
                "lambda_ratio", "lambda_2", "path_extra_pivots"]


# The model variants a check may use: the default mesh, one twice as fine, and the thesis' ring
# (tied under the cap, or also held below) on the ring runs' mesh (as the Makefile's ring runs).
VARIANTS = {
    "default": {},
    "refined": {"n_thickness": 2 * DomeParams.n_thickness, "n_meridian": 2 * DomeParams.n_meridian},
    "ring": {"ring": True, "n_thickness": 4, "n_meridian": 48, "max_steps": 150},
    "ring_sandwich": {"ring": True, "ring_support": "sandwich", "n_thickness": 4, "n_meridian": 48, "max_steps": 150},
}
STOPS = ("path", "all_crossed", "limit_point")

# Sampling: the path at its own (the scene's default) steps. Every harmonic's λ_n is computed at
# each accepted state and at the located limit point (P_cr itself), up to the harmonic's first
# zero (past a bifurcation the axisymmetric path is no longer the dome's); past its zero n = 0's
# inertia is still counted at every state, to the end of the path, against the path's own (the
# built-in check). The checks (`curves=False`: no eigenvalue curve is drawn for them) count only
# the inertia at the states and compute λ_n where the count changes.
#
# Where a harmonic turns unstable between two samples its zero is solved for, not interpolated:
# each trial is an equilibrium on the path at that arc length (a corrector from the step's Hermite
# interpolant, as the follower locates its extrema), the next trial the root of the parabola
# through the bracket's ends and the nearest other sample (else the secant), until the predicted
# correction is below ZERO_TOL (scaled arc length: p to better than 1e-4 kPa). Sampled at
# step_max 4, B26's n = 2 zero is 5.493 kPa by linear interpolation; at step_max 1 and 0.5 it is
# 5.580 and 5.582; the solved zero is 5.583, the limit of these (tests).
ZERO_TOL = 1e-4
ZERO_SOLVES = 10
# A harmonic could turn unstable and stable again between two samples (B26's n = 5 is unstable only
# over ~2 units of arc length around P_cr, where the path's own steps are short, ~0.7, and P_cr
# itself is a sample). So a sampled local minimum of a stable harmonic's λ_n/λ_n(0) below MIN_RATIO
# is located by successive parabolas (to MIN_TOL in arc length): its value is the harmonic's
# closest approach (B22's n = 1: 0.0170 past the snap), and a minimum below zero is a crossing.
MIN_RATIO = 0.5
MIN_TOL = 1e-2
MIN_SOLVES = 6


def _parabola_root(points: list[tuple[float, float]], lo: float, hi: float) -> float | None:
    """The root in (lo, hi) of the parabola through three (s, f) points, if there is one."""
    (x0, f0), (x1, f1), (x2, f2) = points
    d01, d12 = (f1 - f0) / (x1 - x0), (f2 - f1) / (x2 - x1)
    a = (d12 - d01) / (x2 - x0)
    b = d01 - a * (x0 + x1)
    c = f0 - x0 * (d01 - a * x1)
    if abs(a) < 1e-14 * (abs(b) + abs(c) / max(abs(hi), 1.0)):
        roots = [-c / b] if b != 0.0 else []
    else:
        disc = b * b - 4 * a * c
        if disc < 0:
            return None
        q = -0.5 * (b + math.copysign(math.sqrt(disc), b))
        roots = [q / a] + ([c / q] if q != 0.0 else [])
    inside = [x for x in roots if lo < x < hi]
    return inside[0] if len(inside) == 1 else None


class _Walk:
    """One path's harmonic analysis: the harmonics at each accepted state and at the located limit
    point; each harmonic's first zero, and each low minimum, solved for between them."""

    def __init__(self, scene: DomeScene, hs: HarmonicStability, follower, specimen: str, variant: str,
                 harmonics: list[int], curves: bool, quiet: bool):
        self.scene, self.hs, self.follower = scene, hs, follower
        self.specimen, self.variant, self.harmonics, self.curves, self.quiet = specimen, variant, harmonics, curves, quiet
        self.samples: dict[int, list[dict]] = {n: [] for n in harmonics}   # every analysed row of n, by s
        self.reference: dict[int, float] = {}
        self.zeros: dict[int, dict] = {}       # n → its first located zero
        self.points: list[PathPoint] = []      # the last three accepted points (the solves between them)
        self.state_rows: list[dict] = []       # the last accepted state's rows
        self.timing = {"analysis_s": 0.0, "analyses": 0, "inertias": 0, "solves": 0}
        self._w = scene.solid.w.x.petsc_vec.duplicate()

    # --- states -------------------------------------------------------------------------------
    def _eigen(self, row: dict) -> None:
        """λ_n (SLEPc, with the inertia) at the scene's current state into `row`."""
        t0 = time.perf_counter()
        r = self.hs.analyse(row["n"])
        # the lower of the two eigenvalues nearest zero: the lowest positive one while the
        # harmonic is stable, the negative one once it is not
        lam = r["eigenvalues"][0]
        ref = self.reference.get(row["n"])     # λ_n of the unloaded state (none for the checks: no curves)
        row.update(unstable=r["unstable"], **{"lambda": lam}, lambda_ratio=None if ref is None else lam / ref,
                   lambda_2=r["eigenvalues"][1])
        self.timing["analysis_s"] += time.perf_counter() - t0
        self.timing["analyses"] += 1

    def _analyse(self, harmonics, kind: str, step: int, s: float, load: float, response: float,
                 extra_pivots: int, eigen: bool = True) -> list[dict]:
        uz, _ = self.scene.pole_displacement()
        out = []
        for n in harmonics:
            row = {"specimen": self.specimen, "model": self.variant, "kind": kind, "step": step, "s": float(s),
                   "p_kPa": load * KPA, "dV_ml": (response - self.scene.V0) * ML,
                   "pole_depth": self.scene.pole_depth(uz), "n": n, "unstable": None, "lambda": None,
                   "lambda_ratio": None, "lambda_2": None, "path_extra_pivots": extra_pivots}
            if eigen:
                self._eigen(row)
            else:
                t0 = time.perf_counter()
                row["unstable"] = self.hs.unstable_count(n)
                self.timing["analysis_s"] += time.perf_counter() - t0
                self.timing["inertias"] += 1
            out.append(row)
            series = self.samples[n]
            series.append(row)
            series.sort(key=lambda q: q["s"])
        return out

    def _go(self, s: float) -> int:
        """The equilibrium at arc length s (a kept accepted point, or solved for between two of them)
        into the scene; returns the step of the accepted point at or before it."""
        pts = self.points
        for p in pts:
            if abs(p.s - s) <= 1e-12 * max(1.0, abs(s)):
                self.follower.restore_point(p)
                return p.step
        j = next((i for i in range(len(pts) - 1) if pts[i].s < s < pts[i + 1].s), None)
        if j is None:
            raise RuntimeError(f"{self.specimen}: s = {s:.6g} is outside the kept steps")
        a, b = pts[j], pts[j + 1]
        length, rho = b.s - a.s, s - a.s
        result, found = equilibrium_in_step(self.follower, a, rho, a, b, length, rho / length, self._w)
        self.timing["solves"] += 1
        if not found:
            raise RuntimeError(f"{self.specimen} ({self.variant}): no equilibrium found at s = {s:.6g} "
                               f"between steps {a.step} and {b.step} ({result.reason})")
        return a.step

    def _at(self, s: float, n: int, kind: str) -> dict:
        """Harmonic n at the equilibrium at arc length s."""
        step = self._go(s)
        f = self.follower
        row, = self._analyse([n], kind, step, s, float(f.sys.load.value), f.sys.r(),
                             f.negative_pivots() - f.start_pivots)
        return row

    # --- searches -----------------------------------------------------------------------------
    def _zero(self, n: int, lo: dict, hi: dict) -> None:
        """The first zero of λ_n between a stable row `lo` and an unstable row `hi`."""
        for row in (lo, hi):
            if row["lambda"] is None:
                self._go(row["s"])
                self._eigen(row)
        if not lo["lambda"] > 0 > hi["lambda"]:
            # the eigenvalue nearest zero does not bracket the change of inertia: no zero to solve for
            raise RuntimeError(f"{self.specimen} ({self.variant}) n = {n}: the inertia changes between s = "
                               f"{lo['s']:.6g} and {hi['s']:.6g} but λ_n goes {lo['lambda']:.4g} → {hi['lambda']:.4g}")
        known = [q for q in self.samples[n] if q["lambda"] is not None]
        trial = None
        for solves in range(ZERO_SOLVES + 1):
            s_lo, s_hi = lo["s"], hi["s"]
            mid = 0.5 * (s_lo + s_hi)
            third = min((q for q in known if q is not lo and q is not hi), key=lambda q: abs(q["s"] - mid), default=None)
            x = None if third is None else _parabola_root(
                sorted([(q["s"], q["lambda"]) for q in (lo, hi, third)]), s_lo, s_hi)
            if x is None:
                x = s_hi - hi["lambda"] * (s_hi - s_lo) / (hi["lambda"] - lo["lambda"])
            if trial is not None and abs(x - trial["s"]) < ZERO_TOL:
                break
            if solves == ZERO_SOLVES:
                raise RuntimeError(f"{self.specimen} ({self.variant}) n = {n}: the zero of λ_n did not converge "
                                   f"in {ZERO_SOLVES} solves (bracket {s_lo:.8g}–{s_hi:.8g})")
            trial = self._at(x, n, "search")
            known.append(trial)
            if trial["lambda"] > 0:
                lo = trial
            else:
                hi = trial
        trial["kind"] = "zero"
        self.zeros[n] = {"row": trial, "solves": solves}

    def _minimum(self, n: int, left: dict, mid: dict, right: dict) -> None:
        """Successive parabolas through the lowest sample and its neighbours; a trial below zero is
        a crossing (its zero solved for from the stable sample before it)."""
        x1, x2, x3 = left["s"], mid["s"], right["s"]
        f1, f2, f3 = left["lambda"], mid["lambda"], right["lambda"]
        best = mid
        for _ in range(MIN_SOLVES):
            d = (x2 - x1) * (f2 - f3) - (x2 - x3) * (f2 - f1)
            if d == 0.0:
                break
            x = x2 - 0.5 * ((x2 - x1) ** 2 * (f2 - f3) - (x2 - x3) ** 2 * (f2 - f1)) / d
            margin = 0.05 * (x3 - x1)
            x = min(max(x, x1 + margin), x3 - margin)
            if abs(x - x2) < MIN_TOL:
                break
            row = self._at(x, n, "search")
            if row["unstable"] > 0 or row["lambda"] < 0:
                before = max((q for q in self.samples[n] if q["s"] < x and q["lambda"] is not None
                              and q["lambda"] > 0), key=lambda q: q["s"])
                self._zero(n, before, row)
                return
            fx = row["lambda"]
            if fx < f2:
                if x < x2:
                    x3, f3 = x2, f2
                else:
                    x1, f1 = x2, f2
                x2, f2, best = x, fx, row
            elif x < x2:
                x1, f1 = x, fx
            else:
                x3, f3 = x, fx
        if best is not mid:
            best["kind"] = "minimum"

    # --- the follower's callback ---------------------------------------------------------------
    def start(self) -> None:
        f = self.follower
        f.start()
        self.points.append(f.point.copy())
        self.state_rows = self._analyse(self.harmonics, "state", 0, 0.0, 0.0, self.scene.V0, 0, eigen=self.curves)
        if self.curves:
            self.reference = {r["n"]: r["lambda"] for r in self.state_rows}
            for r in self.state_rows:
                r["lambda_ratio"] = 1.0
        self.stable_pivots, self.pole_depth = 0, self.state_rows[0]["pole_depth"]

    def accepted(self, record: dict) -> None:
        f = self.follower
        self.points.append(f.point.copy())
        if len(self.points) > 3:
            self.points.pop(0).destroy()
        a_step = self.points[-2].step
        stable_before, self.stable_pivots = self.stable_pivots, record["extra_pivots"]
        self.pole_depth = self.scene.pole_depth(self.scene.pole_displacement()[0])
        live = [n for n in self.harmonics if n not in self.zeros]
        self.state_rows = self._analyse(live, "state", record["step"], record["s"], record["load"],
                                        record["response"], record["extra_pivots"], eigen=self.curves)
        if 0 in self.zeros:          # past its zero, n = 0's inertia only, on to the end of the path
            self.state_rows += self._analyse([0], "state", record["step"], record["s"], record["load"],
                                             record["response"], record["extra_pivots"], eigen=False)
        # the limit point (P_cr) inside this step, located by the follower: the harmonics there
        new = [record["s"]]
        for e in f.state.extrema:
            if e["of"] == "load" and e["kind"] == "max" and e["after_step"] == a_step:
                self._go(e["s"])
                # at the limit point the path is still stable: it turns unstable past it
                self._analyse(live, "limit_point", a_step, e["s"], float(f.sys.load.value), f.sys.r(), stable_before,
                              eigen=self.curves)
                new.append(e["s"])
        for n in live:
            series = self.samples[n]
            for lo, hi in zip(series, series[1:]):
                if lo["unstable"] == 0 and hi["unstable"] > 0:
                    self._zero(n, lo, hi)
                    break
            if n in self.zeros or not self.curves:
                continue
            # the low minima of the samples completed by this step's samples
            for left, mid, right in zip(series, series[1:], series[2:]):
                if right["s"] not in new or mid["kind"] not in ("state", "limit_point"):
                    continue
                if left["lambda"] > mid["lambda"] < right["lambda"] and 0 < mid["lambda_ratio"] < MIN_RATIO:
                    self._minimum(n, left, mid, right)
                    if n in self.zeros:
                        break
        self.follower.restore_point(self.points[-1])   # back at the accepted state, where the follower goes on from
        check_interrupt(self.follower.comm)     # a requested stop happens here, between two accepted steps
        if not self.quiet:
            say(self.follower.comm, f"  {self.specimen} step {record['step']:3d} p = {record['load'] * KPA:.3f} kPa  "
                                    "unstable: " + " ".join(f"n{row['n']}:{row['unstable']}" for row in self.state_rows))

    def all_rows(self) -> list[dict]:
        rows = [r for n in self.harmonics for r in self.samples[n] if r["kind"] != "search"]
        return sorted(rows, key=lambda r: (r["s"], r["n"]))

    def destroy(self) -> None:
        for p in self.points:
            p.destroy()
        self._w.destroy()


def trace(specimen: str, harmonics: list[int], comm: MPI.Comm, variant: str = "default", stop_at: str = "path",
          quiet: bool = True, step_max: float | None = None) -> tuple[list[dict], dict]:
    """The specimen's path with the harmonic analysis at every accepted state (and the unloaded
    one) and at its limit point, for a model `variant`; `stop_at`: the whole path (to the
    scene's stop depth), until every harmonic has turned unstable (a mesh check needs no more),
    or just past the pressure maximum (is any harmonic first?). The path is the scene's own
    (its default steps), or capped at `step_max`. Returns (rows, info); info["zeros"] holds each
    harmonic's first located zero."""
    check_choice("variant", variant, tuple(VARIANTS), "harmonic_stability")
    check_choice("stop_at", stop_at, STOPS, "harmonic_stability")
    params = DomeParams(**check_specimen(specimen), **VARIANTS[variant])
    scene = DomeScene(params, comm)
    hs = HarmonicStability(scene.solid, [(scene.pressure, scene.solid.ds(int(DomeMarker.OUTER)), -1.0)],
                           clamped=scene.clamped, axis=DomeMarker.AXIS, prefix="hstab_")
    caps = {} if step_max is None else {"step_max": step_max, "step": min(params.step, step_max)}
    follower = scene.path_follower("hpath_", **caps)
    walk = _Walk(scene, hs, follower, specimen, variant, harmonics, curves=variant == "default", quiet=quiet)
    t_start, cpu_start = time.perf_counter(), time.process_time()
    walk.start()
    follower.on_accept = walk.accepted

    def stop(record: dict) -> str | None:
        crossed = set(walk.zeros) | {r["n"] for r in walk.state_rows if r["unstable"] > 0}
        if stop_at == "all_crossed" and crossed >= set(harmonics):
            return "all_harmonics_crossed"
        if stop_at == "limit_point" and record["dload_ds"] < 0:
            return "past_limit_point"
        return "pole_below_base" if walk.pole_depth >= params.stop_depth else None

    ended, failure = follower.run(stop)
    crit = critical_points(follower.state.history, scene.V0, follower.state.extrema if follower.cfg.locate_extrema else None)
    info = {"specimen": specimen, "model": variant, "ended": ended, "failure": None if failure is None else str(failure),
            "p_cr_kPa": crit["p_cr_kPa"], "dV_cr_ml": crit["dV_cr_ml"], "s_cr": crit["s_cr"], "steps": follower.state.step,
            "step_max": follower.cfg.step_max, "dofs_path": scene.num_dofs(),
            "dofs_harmonic": hs.space.dofmap.index_map.size_global * hs.space.dofmap.index_map_bs,
            "wall_s": round(time.perf_counter() - t_start, 2), "cpu_s": round(time.process_time() - cpu_start, 2), "analysis_s": round(walk.timing["analysis_s"], 2),
            "analyses": walk.timing["analyses"], "inertias": walk.timing["inertias"],
            "equilibrium_solves": walk.timing["solves"],
            "zeros": walk.zeros}
    rows = walk.all_rows()
    walk.destroy()
    follower.destroy()
    hs.destroy()
    return rows, info


def crossings(rows: list[dict], harmonics: list[int], info: dict) -> list[dict]:
    """Per harmonic: the first loss of stability along the path (its solved zero), against the
    limit point."""
    out = []
    for n in harmonics:
        z = info["zeros"].get(n)
        row = {"specimen": info["specimen"], "model": info["model"], "n": n, "bifurcates": z is not None,
               "p_kPa": None, "dV_ml": None, "pole_depth": None, "before_limit_point": None,
               "p_over_p_cr": None, "s": None, "solves": None}
        if z is not None:
            c = z["row"]
            # n = 0 under pressure control is the limit point itself
            # (a path stopped once all harmonics crossed, before any pressure maximum, is before it)
            before = None if n == 0 else (c["s"] < info["s_cr"] if info["s_cr"] is not None
                                          else info["ended"] == "all_harmonics_crossed")
            row.update(p_kPa=c["p_kPa"], dV_ml=c["dV_ml"], pole_depth=c["pole_depth"], before_limit_point=before,
                       p_over_p_cr=c["p_kPa"] / info["p_cr_kPa"] if info["p_cr_kPa"] else None, s=c["s"],
                       solves=z["solves"])
        out.append(row)
    return out


def consistency(rows: list[dict], info: dict) -> dict:
    """n = 0 against the path's own inertia (the same physics, two independent assemblies): the
    unstable count at every accepted state, and n = 0's solved zero against the located P_cr."""
    n0 = [r for r in rows if r["n"] == 0 and r["kind"] == "state"]
    mismatched = [r["step"] for r in n0 if r["unstable"] != r["path_extra_pivots"]]
    zero = info["zeros"].get(0)
    ds = None if zero is None or info["s_cr"] is None else zero["row"]["s"] - info["s_cr"]
    dp = None if ds is None else zero["row"]["p_kPa"] / info["p_cr_kPa"] - 1.0
    return {"n0_steps": len(n0), "n0_count_mismatches": mismatched, "n0_zero_s_minus_s_cr": ds,
            "n0_zero_p_over_p_cr_minus_1": dp}


DEFAULT_CHECKS = "B26:2,3:refined;B26:1-4:ring_sandwich;B26:1-4:ring;B22:1-4:ring_sandwich"


def parse_checks(text: str) -> list[tuple]:
    """'B26:2,3:refined;…' → [(specimen, harmonics, variant, stop_at), …]."""
    if text == "none":
        return []
    runs = []
    for item in text.split(";"):
        parts = item.split(":")
        if len(parts) != 3:
            raise ParameterError("checks", item, "SPECIMEN:HARMONICS:VARIANT, e.g. B26:2,3:refined")
        sp, harm, variant = parts
        check_specimen(sp)
        check_choice("check variant", variant, tuple(v for v in VARIANTS if v != "default"), "harmonic_stability")
        runs.append((sp, parse_harmonics(harm), variant, "all_crossed" if variant == "refined" else "limit_point"))
    return runs


def parse_harmonics(text: str) -> list[int]:
    try:
        if "-" in text:
            a, b = (int(v) for v in text.split("-"))
            values = list(range(a, b + 1))
        else:
            values = [int(v) for v in text.split(",")]
    except ValueError:
        raise ParameterError("harmonics", text, "a range like 0-8 or a list like 0,2,4") from None
    if not values or min(values) < 0 or max(values) > 64:
        raise ParameterError("harmonics", text, "wave numbers in [0, 64]")
    return values


PETSC_PREFIXES = ("hpath_", "hstab_")   # the path's SNES and K, the harmonic Hessians' factorisation


def build_parser() -> Parser:
    parser = Parser("python -m workflows.studies.harmonic_stability", __doc__, PETSC_PREFIXES)
    parser.add_argument("--specimens", default="B18,B22,B26", help="comma-separated, of B18, B22, B26")
    parser.add_argument("--harmonics", default="0-8", help="wave numbers, e.g. 0-8 or 0,2,4 (default 0-8)")
    parser.add_argument("--checks", default=DEFAULT_CHECKS,
                        help="SPECIMEN:HARMONICS:VARIANT[;…] further runs: 'refined' (a mesh twice as fine, up to "
                             "where all harmonics have turned unstable) or 'ring'/'ring_sandwich' (the thesis' "
                             f"ring, up to just past its pressure maximum); default {DEFAULT_CHECKS!r}; 'none' to skip")
    parser.add_argument("--out", help="output folder (default results/studies/harmonic_stability)")
    parser.add_argument("--quiet", action="store_true")
    return parser


def _parse(argv):
    args = build_parser().parse(argv)
    specimens = [check_specimen(s) and s for s in args.specimens.split(",")]
    harmonics = parse_harmonics(args.harmonics)
    checks = parse_checks(args.checks)
    identity = RunIdentity("harmonic_stability", {"specimens": specimens, "harmonics": harmonics,
                                                  "checks": [list(c) for c in checks],
                                                  "petsc": petsc_identity(args.petsc)})
    return args, specimens, harmonics, checks, identity


def identity_for(argv) -> RunIdentity:
    return _parse(argv)[4]


def plan(argv=None):
    """The validated command line and its folder (nothing written)."""
    args, specimens, harmonics, checks, identity = _parse(argv)
    return args, specimens, harmonics, checks, identity, folder_for("studies.harmonic_stability", identity,
                                                                    validate_out(args.out))


def main(argv=None) -> None:
    args, specimens, harmonics, checks, identity, folder = plan(argv)
    apply_petsc_options(args.petsc, [PathFollower.factorisation("hpath_"),
                                     HarmonicStability.factorisation("hstab_")])
    comm = MPI.COMM_WORLD
    result_set = ResultSet(folder.path, identity, comm)
    t0 = time.perf_counter()
    runs = [(sp, harmonics, "default", "path") for sp in specimens] + checks
    all_rows, all_cross, infos = [], [], []
    for sp, harm, variant, stop_at in runs:
        rows, info = trace(sp, harm, comm, variant=variant, stop_at=stop_at, quiet=args.quiet)
        info.update(consistency(rows, info))
        cross = crossings(rows, harm, info)
        info.pop("zeros")
        all_rows += rows
        all_cross += cross
        infos.append(info)
        first = min((c for c in cross if c["bifurcates"] and c["n"] > 0), key=lambda c: c["dV_ml"], default=None)
        limit = ("not reached" if info["p_cr_kPa"] is None else
                 f"{info['p_cr_kPa']:.3f} kPa at ΔV = {info['dV_cr_ml']:.3f} ml")
        say(comm, f"{sp} ({info['model']} model): P_cr {limit}; first harmonic "
                  + ("none" if first is None else
                     f"n = {first['n']} at p = {first['p_kPa']:.3f} kPa, ΔV = {first['dV_ml']:.3f} ml "
                     f"({'before' if first['before_limit_point'] else 'after'} the limit point)")
                  + f"; n = 0 vs path inertia mismatches: {info['n0_count_mismatches']}; path {info['ended']}"
                  + (f" ({info['failure']})" if info["failure"] else "") + f"; {info['wall_s']} s")
    out = result_set.path
    write_csv(out / "modes.csv", all_rows, MODE_COLUMNS, comm)
    write_csv(out / "crossings.csv", all_cross, list(all_cross[0]), comm)
    write_json(out / "summary.json", {"specimens": infos, "harmonics": harmonics, "crossings": all_cross}, comm)
    wall = time.perf_counter() - t0
    write_meta(out, {"specimens": specimens, "harmonics": harmonics, "checks": args.checks, "variants": VARIANTS,
                     "searches": {"zero_tol": ZERO_TOL, "zero_solves": ZERO_SOLVES, "min_ratio": MIN_RATIO,
                                  "min_tol": MIN_TOL, "min_solves": MIN_SOLVES}, "dome": DomeParams().as_dict(),
                     "specimen_geometry": {s: SPECIMENS[s] for s in specimens}}, wall, comm)
    result_set.commit()


if __name__ == "__main__":
    run_cli(main)
