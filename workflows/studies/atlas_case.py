"""One case of the design atlas (workflows.studies.atlas): a dome's path and its first
non-axisymmetric bifurcation, run inside a Dask worker on MPI.COMM_SELF.

The axisymmetric path is workflows.snap_through.run, unchanged (fields and checkpoints off): its
summary.json is the atlas row's axisymmetric part. While it runs, `HarmonicCheck` keeps the
accepted states up to just past the pressure maximum (the limit point plus `margin` × ΔV_cr);
after the path it asks, harmonic by harmonic (n = 1…8, solvers.harmonic_stability), whether any of
those states is unstable against a non-axisymmetric perturbation:

1. the inertia of the harmonic-n Hessian (one LDLᵀ factorisation, no eigenvalues) at the limit
   point's state (the kept state of highest pressure), for every n: a harmonic stable there is
   taken as stable on the way up to it;
2. for each harmonic unstable there: a coarse scan backward (`coarse_states` states) to a stable
   state, then bisection over the kept states down to two adjacent accepted states; a harmonic
   that cannot come before the earliest found so far is dismissed with one factorisation (two
   when it ties). If none is unstable at the limit point, the states past it (up to the margin)
   are scanned forward at `post_states` coarse states, and bisected where one turns unstable
   (after P_cr a harmonic may turn unstable and stable again: B = 26 is stable again in n ≥ 2
   once it has snapped back, which is why the search is anchored at the limit point);
3. the eigenvalue nearest zero at those two states (SLEPc, solvers.harmonic_stability), and its
   zero linearly interpolated between them (`first_instability`): p, ΔV and arc length of the
   bifurcation. Every wave number at once (n = 1…8 between the same two states) selects none:
   that is a short-wave, local instability where det F collapses at the clamped corner, reported
   as `first = local` at the first unstable state.

A harmonic that turns unstable and stable again on the way up to P_cr, or between two coarse
states past it, is missed: the price of the budget (8 + 16 factorisations for a dome with no
bifurcation, instead of 8 per accepted state). The atlas says up to which ΔV the check looked
(`harmonic_to_dV_ml`).
Adds harmonic.json, harmonic_checks.csv and code.json (the code it ran with) to the case's result set.
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict
from pathlib import Path

from scenes.dome import DomeParams
from workflows.run.identity import RunIdentity, code_identity
from workflows.run.output import write_csv, write_json

HARMONICS = tuple(range(1, 9))
CHECK_DEFAULTS = {"harmonics": list(HARMONICS), "margin": 0.25, "coarse_states": 4, "post_states": 2}
CHECK_COLUMNS = ["state", "step", "p_kPa", "dV_ml", "s", "n", "unstable", "phase"]


def case_identity(params: DomeParams, check: dict) -> RunIdentity:
    """What an atlas case's numbers depend on: the dome run's parameters (as workflows.snap_through
    fingerprints them, without fields) and the harmonic check's settings."""
    return RunIdentity("atlas_case", {"dome": asdict(params), "outputs": {"fields": False}, "petsc": {},
                                      "harmonic_check": dict(check)})


class HarmonicCheck:
    """The observer of workflows.snap_through.run that looks for the first harmonic bifurcation."""

    def __init__(self, harmonics=HARMONICS, margin: float = 0.25, coarse_states: int = 4, post_states: int = 2):
        self.harmonics = [int(n) for n in harmonics]
        self.post_states = int(post_states)
        self.margin = float(margin)
        self.coarse_states = int(coarse_states)
        self.states: list[dict] = []         # kept accepted states: w, load, and the row's numbers
        self.keeping = True
        self.p_max_row: dict | None = None
        self.result: dict = {}
        self.checks: list[dict] = []

    # --- during the path --------------------------------------------------------------------
    def accepted(self, scene, row: dict) -> None:
        if not self.keeping:
            return
        if self.p_max_row is None or row["p_kPa"] >= self.p_max_row["p_kPa"]:
            self.p_max_row = row
        elif row["dV_ml"] > (1.0 + self.margin) * self.p_max_row["dV_ml"]:
            self.keeping = False              # past the limit point by the margin: enough
        self.states.append({"w": scene.solid.w.x.array.copy(), "load": float(scene.pressure.value),
                            "step": row["step"], "p_kPa": row["p_kPa"], "dV_ml": row["dV_ml"], "s": row["s"],
                            "min_J": row["min_J"], "extra_pivots": row["extra_pivots"]})

    # --- after the path ---------------------------------------------------------------------
    def finish(self, scene, out: Path, summary: dict) -> None:
        t0 = time.perf_counter()
        self.result = self._search(scene, summary)
        self.result["harmonic_wall_s"] = round(time.perf_counter() - t0, 3)
        write_csv(out / "harmonic_checks.csv", self.checks, CHECK_COLUMNS, scene.comm)
        write_json(out / "harmonic.json", self.result, scene.comm)
        # the modules and libraries the case ran with: a rerun after they change runs it again
        write_json(out / "code.json", code_identity(), scene.comm)

    def _search(self, scene, summary: dict) -> dict:
        from geometry.dome import DomeMarker
        from solvers.harmonic_stability import HarmonicStability, first_instability

        base = {"harmonics": self.harmonics, "margin": self.margin, "coarse_states": self.coarse_states,
                "post_states": self.post_states,
                "kept_states": len(self.states), "harmonic_to_dV_ml": self.states[-1]["dV_ml"] if self.states else None,
                "harmonic_to_p_kPa": self.states[-1]["p_kPa"] if self.states else None,
                "bif_n": None, "bif_p_kPa": None, "bif_dV_ml": None, "bif_s": None, "bif_tied": [],
                "local": False, "bif_min_J": None, "bif_extra_pivots": None,
                "factorisations": 0, "eigen_solves": 0}
        if not self.states:
            return {**base, **_first(summary, None)}
        hs = HarmonicStability(scene.solid, [(scene.pressure, scene.solid.ds(int(DomeMarker.OUTER)), -1.0)],
                               clamped=scene.clamped, axis=DomeMarker.AXIS, prefix="atlas_h_")
        w = scene.solid.w
        saved_w, saved_load = w.x.array.copy(), float(scene.pressure.value)

        def restore(i: int) -> dict:
            """Put the solid back in kept state i (its displacement and pressure)."""
            st = self.states[i]
            w.x.array[:] = st["w"]
            w.x.scatter_forward()
            scene.pressure.value = st["load"]
            return st

        def unstable(i: int, n: int, phase: str) -> int:
            st = restore(i)
            count = hs.unstable_count(n)
            base["factorisations"] += 1
            self.checks.append({"state": i, "step": st["step"], "p_kPa": st["p_kPa"], "dV_ml": st["dV_ml"],
                                "s": st["s"], "n": n, "unstable": count, "phase": phase})
            return count

        last = len(self.states) - 1
        # the limit point's state (the kept state of highest pressure; the last one if p never falls)
        anchor = max(range(len(self.states)), key=lambda i: self.states[i]["p_kPa"])
        firsts: dict[int, int] = {}       # harmonic → index of its first unstable kept state
        best = None

        def bisect(n: int, lo: int, hi: int) -> int:
            """The first unstable state of n in (lo, hi], lo stable and hi unstable."""
            while hi - lo > 1:
                mid = (lo + hi) // 2
                if unstable(mid, n, "bisect") > 0:
                    hi = mid
                else:
                    lo = mid
            return hi

        # before the limit point: every harmonic at the limit point's state, then backward
        for n in [n for n in self.harmonics if unstable(anchor, n, "limit") > 0]:
            if best is not None:          # can it come before the earliest found so far?
                if best == 0 or unstable(best - 1, n, "prune") == 0:
                    if best == anchor or unstable(best, n, "prune") > 0:
                        firsts[n] = best  # tied with it
                    continue
                hi = best - 1
            else:
                hi = anchor
            step = max(1, math.ceil(hi / self.coarse_states))
            lo, i = 0, hi - step
            while i > 0:                  # coarse, backward: a stable state below hi
                if unstable(i, n, "coarse") == 0:
                    lo = i
                    break
                hi, i = i, i - step
            if lo == 0 and unstable(0, n, "coarse") > 0:
                hi = 0
            firsts[n] = bisect(n, lo, hi)
            best = firsts[n] if best is None else min(best, firsts[n])
        # none before it: past the limit point (up to the margin), forward over a few coarse states
        if not firsts and anchor < last:
            step = max(1, math.ceil((last - anchor) / self.post_states))
            lo = anchor
            for i in sorted(set(range(anchor + step, last, step)) | {last}):
                crossed = [n for n in self.harmonics if unstable(i, n, "past_limit") > 0]
                if crossed:
                    firsts = {n: bisect(n, lo, i) for n in crossed}
                    break
                lo = i
        found = None
        if firsts:
            earliest = min(firsts.values())
            tied = sorted(n for n, i in firsts.items() if i == earliest)
            st = self.states[earliest]
            if len(tied) == len(self.harmonics) and len(tied) > 2:
                # every wave number at once: no harmonic is selected, a short-wave (local) instability
                # where det F collapses (its smallest value here), reported at the first unstable state
                found = {"bif_n": None, "bif_p_kPa": st["p_kPa"], "bif_dV_ml": st["dV_ml"], "bif_s": st["s"],
                         "bif_tied": tied, "local": True}
            else:
                candidates = []
                for n in tied:
                    pair = []
                    for i in ([earliest - 1, earliest] if earliest > 0 else [earliest]):
                        sti = restore(i)
                        r = hs.analyse(n)
                        base["eigen_solves"] += 1
                        pair.append({"s": float(sti["s"]), "p_kPa": float(sti["p_kPa"]), "dV_ml": float(sti["dV_ml"]),
                                     "unstable": r["unstable"], "lambda": float(r["eigenvalues"][0])})
                    c = first_instability(pair) if len(pair) == 2 else None
                    if c is None:           # the first kept state is already unstable (or the counts disagree)
                        c = pair[-1]
                    candidates.append((c["s"], n, c))
                candidates.sort(key=lambda x: x[0])
                s_b, n_b, c = candidates[0]
                found = {"bif_n": n_b, "bif_p_kPa": c["p_kPa"], "bif_dV_ml": c["dV_ml"], "bif_s": s_b,
                         "bif_tied": [n for _, n, _ in candidates[1:]], "local": False}
            found["bif_min_J"] = st["min_J"]
            found["bif_extra_pivots"] = st["extra_pivots"]
        w.x.array[:] = saved_w
        w.x.scatter_forward()
        scene.pressure.value = saved_load
        hs.destroy()
        return {**base, **(found or {}), **_first(summary, found)}


def _first(summary: dict, found: dict | None) -> dict:
    """Which comes first along the path: the axisymmetric limit point (P_cr) or a harmonic bifurcation."""
    s_cr = summary["critical_points"].get("s_cr")
    if found is None:
        return {"first": "limit_point" if s_cr is not None else "none"}
    if s_cr is None or found["bif_s"] < s_cr:
        return {"first": "local" if found["local"] else "bifurcation"}
    return {"first": "limit_point"}


def run_case(spec: dict, root: str) -> dict:
    """The Dask task: trace case `spec` ({'case', 'params', 'check'}) into root/cases/<case>/ and
    return its atlas record. Raises whatever the run raises (Dask records it; the sweep goes on)."""
    from mpi4py import MPI

    from workflows.snap_through import run

    params = DomeParams(**spec["params"])
    check = {**CHECK_DEFAULTS, **spec.get("check", {})}
    identity = case_identity(params, check)
    observer = HarmonicCheck(check["harmonics"], check["margin"], check["coarse_states"], check["post_states"])
    folder = Path(root) / "cases" / spec["case"]
    summary = run(params, MPI.COMM_SELF, out=folder, quiet=True, write_fields=False, checkpoint=False,
                  identity=identity, observer=observer)
    return {"case": spec["case"], "fingerprint": identity.fingerprint, "status": summary["status"],
            "p_cr_kPa": summary["p_cr_kPa"], "first": observer.result.get("first"),
            "wall_s": summary["wall_s"], "harmonic_wall_s": observer.result.get("harmonic_wall_s")}
