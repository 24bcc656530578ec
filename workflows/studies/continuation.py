"""Study: the path follower's settings against what they cost and what they get right.

    python -m workflows.studies.continuation [--specimens B18,B22,B26,B22_coarse] [--quiet]

For each dome (the thesis' three on the default mesh, and B = 22 on the 1 × 12 mesh of the tests,
whose pressure maximum is sharper in the arc length), every setting of the step controller is
swept one at a time around the defaults (solvers.continuation.settings): each run goes from the
unloaded state to the stop depth and records its Newton iterations (all: rejected attempts and
the located extrema included), factorisations, steps, rejections, the path's wall time, and the
relative error of every critical point (P_cr, ΔV at P_cr, the volume maximum, the pressure minimum
after the snap) against a reference: the same dome traced with Newton to 1e-10 (steps of at most
1 in the scaled arc length, path tolerance 0.05) past the farthest any run went, its critical
points solved for to 1e-8 in the arc length (REFERENCE: as accurate as steps of 0.1, measured).

The defaults are the choice rule applied to these sweeps: among settings whose every run
completes with every critical point within 1e-5 of its reference (a tenth of the 1e-4 asked of
the located points), the fewest Newton iterations over the thesis' three domes, where counts
within 3 % are a tie won by the more cautious value (each sweep lists its values cautious
first: smaller steps and tolerances, lower predictor order). `summary.json` says, for each
setting, which swept value that rule picks and whether it is the default.

Writes results/studies/continuation/{runs.csv, references.csv, summary.json, meta.json}.
"""

from __future__ import annotations

import time
from dataclasses import asdict, replace

from mpi4py import MPI

from parameters import ParameterError
from scenes.dome import SPECIMENS, DomeParams, DomeScene
from scenes.dome_path import critical_points
from solvers.continuation import ContinuationSettings, PathFollower
from workflows.run.cli import Parser, check_interrupt, run_cli, say
from workflows.run.output import begin_set, write_csv, write_json
from workflows.run.provenance import write_meta

CASES = {**{k: {**v} for k, v in SPECIMENS.items()},
         "B22_coarse": {**SPECIMENS["B22"], "n_thickness": 1, "n_meridian": 12, "corner_refinement": 4.0}}
# The reference: Newton to 1e-10 on every step, steps of at most 1 and path tolerance 0.05 (half the
# smallest swept step_max and path tolerance), and its critical points solved for to 1e-8 in the
# scaled arc length with Newton to 1e-11. A critical point
# is a point of the discrete equations, not of the steps that reach it: measured (scratch run, 4
# cases) against steps of 0.1 throughout with path tolerance 1e-3 and the same extremum solve
# (255–967 steps, 29 s CPU for the four), P_cr, the volume maximum and the pressure minimum agree
# to ≤ 3e-14 and ΔV at P_cr to ≤ 1.3e-8 (B22_coarse; ≤ 1e-9 on the thesis' domes), in 9.4 s. The
# previous reference (those steps of 0.1, but the default extremum solve, 1e-4 / 1e-9) was itself
# 2e-9–4e-8 off in ΔV at P_cr; against this one the study's errors moved by ≤ 5e-8, every count of
# iterations and steps and every choice unchanged.
REFERENCE = {"step": 0.5, "step_max": 1.0, "path_tolerance": 0.05, "tolerance": 1e-10, "max_steps": 3000,
             "extremum_tolerance": 1e-8, "extremum_newton_tolerance": 1e-11}
# how much deeper than the runs' stop depth workflows.benchmarks.peer_benchmark traces its reference,
# so that it holds every extremum a run's last (long) step may carry it past (this study traces its
# own past the farthest any of its runs went: a fixed 0.15 left B18's and B22_coarse's short of
# some runs and B26's 2.3 ml of ΔV beyond the farthest)
REFERENCE_EXTRA_DEPTH = 0.15
SWEEPS = {
    # each sweep keeps the default's nearest neighbours on either side, which decide the choice; the
    # values beyond them, swept until 5d08c12, decided nothing (Newton iterations on the thesis'
    # domes, default 147, every error ≤ 1e-5): path tolerance 0.05 (183; 0.1: 169), Newton 1e-7
    # (178; 1e-6: 164) and 1e-4 (144, the count of 3e-5: a tie the more cautious default wins), the
    # tangent predictor (180; quadratic: 163) and ψ = 0 (264; 0.5: 214)
    "path_tolerance": [0.1, 0.2, 0.4],
    "turn_deg": [10.0, 20.0, 30.0],
    "step_max": [2.0, 4.0, 8.0],
    "tolerance": [1e-6, 1e-5, 3e-5],
    "predictor": ["quadratic", "cubic"],
    "psi": [0.5, 1.0, 2.0],
    "step": [0.1, 0.5, 1.0],
    "locate_extrema": [True, False],
}
CRITICAL = ("p_cr_kPa", "dV_cr_ml", "dV_volume_max_ml", "p_min_after_snap_kPa")
# where along the path each critical point lies, as the cavity volume change there
WHERE = {"p_cr_kPa": "dV_cr_ml", "dV_cr_ml": "dV_cr_ml", "dV_volume_max_ml": "dV_volume_max_ml",
         "p_min_after_snap_kPa": "dV_at_p_min_ml"}
ADMISSIBLE_ERROR = 1e-5
TIE = 0.03            # iteration counts this close are a tie (the machine does not rank them)
THESIS_DOMES = ("B18", "B22", "B26")


class DomeBench:
    """One dome's scene and loaded system, traced again and again from the unloaded state."""

    def __init__(self, case: str, comm: MPI.Comm):
        self.params = DomeParams(**CASES[case])
        self.scene = DomeScene(self.params, comm)
        self.system = self.scene.loaded_system()

    def trace(self, extra_depth: float = 0.0, path: list | None = None, past_dV_ml: float | None = None,
              **settings) -> dict:
        """One path from the unloaded state to the stop depth (plus `extra_depth`; and, if given,
        at least to a cavity volume change of `past_dV_ml`); its accepted points are appended to
        `path` if given."""
        sc, p = self.scene, self.params
        sc.reset()
        cfg = replace(p.continuation(), **settings)
        pf = PathFollower(self.system, cfg, load_scale=sc.load_scale, prefix="study_path_")

        def stop(record: dict) -> str | None:
            deep = sc.pole_depth(sc.pole_displacement()[0]) >= p.stop_depth + extra_depth
            if deep and past_dV_ml is not None:
                deep = (record["response"] - sc.V0) * 1e-3 >= past_dV_ml
            return "pole_below_base" if deep else None

        t0 = time.perf_counter()
        pf.start()
        ended, failure = pf.run(stop)
        wall = time.perf_counter() - t0
        if path is not None:
            path += [{"step": 0, "dV_ml": 0.0, "p_kPa": 0.0}] + [
                {"step": h["step"], "dV_ml": (h["response"] - sc.V0) * 1e-3, "p_kPa": h["load"] * 1e-3}
                for h in pf.state.history]
        crit = critical_points(pf.records(), sc.V0, pf.state.extrema if cfg.locate_extrema else None)
        out = {"ended": ended, "failure": None if failure is None else failure.diagnosis["last_reason"],
               "steps": pf.state.step, "newton_its": pf.state.newton_its, "factorisations": pf.factorisations,
               "rejected": pf.state.rejected, "path_wall_s": wall,
               "final_dV_ml": (pf.state.response - sc.V0) * 1e-3,
               **{k: crit[k] for k in {*CRITICAL, *WHERE.values()}}}
        pf.destroy()
        return out


def _error(key: str, run: dict, ref: dict) -> float | None:
    """Relative error of a critical point; 1 (wrong) if the run missed a point of the reference
    that lies inside the run's traced part, or found one the reference does not have; None if
    neither has it or the run simply ended before it."""
    value, reference = run[key], ref[key]
    if value is not None and reference is not None:
        return abs(value / reference - 1.0)
    if value is None and reference is None:
        return None
    if value is None and ref[WHERE[key]] > run["final_dV_ml"]:
        return None           # beyond where this run stopped (the post-snap branch only grows in ΔV)
    return 1.0


def sweep_runs(defaults: ContinuationSettings) -> list[tuple[str, object]]:
    """(setting, value) of every run: the defaults once, then each sweep's other values."""
    runs = [("default", None)]
    for name, values in SWEEPS.items():
        runs += [(name, v) for v in values if v != getattr(defaults, name)]
    return runs


def choose(rows: list[dict], defaults: ContinuationSettings) -> dict:
    """Per setting, the swept value the choice rule picks (see the module docstring)."""
    out = {}
    for name, values in SWEEPS.items():
        scored = []
        for v in values:
            sel = [r for r in rows if (r["setting"] == name and r["value"] == str(v))
                   or (r["setting"] == "default" and getattr(defaults, name) == v)]
            thesis = [r for r in sel if r["case"] in THESIS_DOMES]
            ok = all(r["ended"] == "pole_below_base" and r["max_error"] is not None
                     and r["max_error"] <= ADMISSIBLE_ERROR for r in sel)
            scored.append({"value": v, "admissible": ok, "newton_its_thesis_domes": sum(r["newton_its"] for r in thesis),
                           "max_error": max((r["max_error"] for r in sel if r["max_error"] is not None), default=None)})
        admissible = [x for x in scored if x["admissible"]]
        best = None
        if admissible:
            fewest = min(x["newton_its_thesis_domes"] for x in admissible)
            # within TIE of the fewest: the first listed (each sweep lists its values cautious first)
            best = next(x for x in admissible if x["newton_its_thesis_domes"] <= (1 + TIE) * fewest)
        out[name] = {"default": getattr(defaults, name), "chosen": None if best is None else best["value"],
                     "default_is_chosen": best is not None and best["value"] == getattr(defaults, name),
                     "candidates": scored}
    return out


def plan(argv=None):
    """The validated command line (nothing run or written): (args, cases)."""
    parser = Parser("python -m workflows.studies.continuation", __doc__)
    parser.add_argument("--specimens", default=",".join(CASES), help="comma-separated, of " + ", ".join(CASES))
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse(argv)
    cases = [c.strip() for c in args.specimens.split(",") if c.strip()]
    if not cases:
        raise ParameterError("specimens", args.specimens, "some of " + ", ".join(CASES))
    for c in cases:
        if c not in CASES:
            raise ParameterError("specimens", c, "one of " + ", ".join(CASES))
    return args, cases


def main(argv=None) -> None:
    args, cases = plan(argv)
    comm = MPI.COMM_WORLD
    t_start = time.perf_counter()
    defaults = DomeParams().continuation()
    rows, references = [], []
    for case in cases:
        bench = DomeBench(case, comm)
        bench.trace(max_steps=2)                       # compile (or load) every form before timing
        runs = []
        for setting, value in sweep_runs(defaults):
            runs.append((setting, value, bench.trace(**({} if value is None else {setting: value}))))
            check_interrupt(comm)
        # the reference, traced after the runs: past the stop depth and past the farthest any run's
        # last (long) step went, so that it holds every extremum a run may have found
        ref = bench.trace(past_dV_ml=max(r["final_dV_ml"] for _, _, r in runs), **REFERENCE)
        references.append({"case": case, "dofs": bench.scene.num_dofs(), **ref})
        say(comm, f"{case}: reference {ref['steps']} steps, P_cr = {ref['p_cr_kPa']:.6f} kPa")
        for setting, value, r in runs:
            errors = {f"error_{k}": _error(k, r, ref) for k in CRITICAL}
            known = [e for e in errors.values() if e is not None]
            row = {"case": case, "setting": setting, "value": "" if value is None else str(value), **r, **errors,
                   "max_error": max(known) if known else None}
            rows.append(row)
            if not args.quiet:
                say(comm, f"  {case} {setting} = {value}: {r['newton_its']} its, {r['steps']} steps, "
                          f"{r['path_wall_s']:.2f} s, max error {row['max_error']}")
    choice = choose(rows, defaults)
    totals = {c: next(r for r in rows if r["case"] == c and r["setting"] == "default") for c in cases}
    summary = {"defaults": asdict(defaults), "admissible_error": ADMISSIBLE_ERROR, "choice": choice,
               "at_defaults": {c: {k: totals[c][k] for k in ("ended", "steps", "newton_its", "factorisations",
                                                              "rejected", "path_wall_s", "max_error")} for c in cases},
               "reference_settings": REFERENCE}
    result_set = begin_set("studies", "continuation", comm=comm)
    out = result_set.path
    write_csv(out / "runs.csv", rows, comm=comm)
    write_csv(out / "references.csv", references, comm=comm)
    write_json(out / "summary.json", summary, comm)
    write_meta(out, {"cases": {c: CASES[c] for c in cases}, "sweeps": SWEEPS, "reference": REFERENCE},
               time.perf_counter() - t_start, comm, results={c: summary["at_defaults"][c] for c in cases})
    result_set.commit()
    for name, c in choice.items():
        say(comm, f"{name}: default {c['default']}, rule picks {c['chosen']}"
                  + ("" if c["default_is_chosen"] else "  ← the default is NOT the rule's choice"))


if __name__ == "__main__":
    run_cli(main)
