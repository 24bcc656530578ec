"""What `make figures` cost: its wall time, each step's, and how many steps ran at once.

    python -m workflows.benchmarks.figures_wall [--times .scratch/make-steps.times] [--quiet]
    make bench-figures      # make -B figures (every step remade, as from a clean results/), then this

Reads what the last `make figures` left in .scratch/: make-steps.wall (its start, end, step count
and -j) and make-steps.times (one line per step: seconds, what, start, end; container/make-step).
The concurrency profile says how the two cores were used: the seconds during which 0, 1, 2, …
steps ran (a step running alone leaves the second core idle; two at once share this machine's
two vCPUs). Issue 10's target is the wall time: ≤ 300 s from a clean results/ on this 2-core
machine. Writes results/benchmarks/figures_wall.json (with its provenance).
"""

from __future__ import annotations

import time
from pathlib import Path

from mpi4py import MPI

from parameters import ParameterError
from workflows.run.cli import Parser, run_cli, say
from workflows.run.output import results_dir, write_json
from workflows.run.provenance import provenance

TARGET_WALL_S = 300.0
LARGEST = 12          # the steps listed by name, the longest first


def read_steps(times: Path) -> list[dict]:
    """The steps of `times` (container/make-step's lines: seconds, what, start, end)."""
    steps = []
    for n, line in enumerate(times.read_text().splitlines(), 1):
        fields = line.split("\t")
        if len(fields) != 4:
            raise ParameterError("times", f"{times}:{n}", "lines of seconds, what, start and end (tab-separated) "
                                 "as container/make-step writes them: rerun make figures")
        seconds, what, start, end = fields
        steps.append({"what": what, "seconds": float(seconds), "start": float(start), "end": float(end)})
    if not steps:
        raise ParameterError("times", str(times), "the step times of a finished make figures (the file is empty)")
    return steps


def concurrency(steps: list[dict], start: float, end: float) -> dict[int, float]:
    """Seconds of [start, end] during which k steps ran, for every k that occurs."""
    events = sorted([(s["start"], 1) for s in steps] + [(s["end"], -1) for s in steps] + [(end, 0)])
    out: dict[int, float] = {}
    running, t = 0, start
    for when, change in events:
        when = min(max(when, start), end)
        out[running] = out.get(running, 0.0) + (when - t)
        running, t = running + change, when
    return {k: round(v, 1) for k, v in sorted(out.items()) if v > 0.05}


def summarise(steps: list[dict], start: float, end: float, total: int, parallel: str) -> dict:
    wall = end - start
    busy = sum(s["seconds"] for s in steps)
    largest = sorted(steps, key=lambda s: -s["seconds"])[:LARGEST]
    return {"wall_s": round(wall, 1), "target_wall_s": TARGET_WALL_S, "met": wall <= TARGET_WALL_S,
            "steps": len(steps), "steps_planned": total, "make_jobs": parallel or "(from MAKEFLAGS)",
            "step_seconds_sum": round(busy, 1), "mean_steps_running": round(busy / wall, 2) if wall > 0 else None,
            "seconds_with_k_steps_running": {str(k): v for k, v in concurrency(steps, start, end).items()},
            "largest_steps": [{"what": s["what"], "seconds": s["seconds"],
                               "started_after_s": round(s["start"] - start, 1)} for s in largest]}


def plan(argv=None):
    parser = Parser("python -m workflows.benchmarks.figures_wall", __doc__)
    parser.add_argument("--times", type=Path, default=Path(".scratch/make-steps.times"),
                        help="the step times of the last make figures (default .scratch/make-steps.times; its "
                             ".wall beside it)")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse(argv)
    wall = args.times.with_suffix(".wall")
    for path in (args.times, wall):
        if not path.is_file():
            raise ParameterError("times", str(path), "the files a finished make figures leaves (run make bench-figures)")
    return args


def main(argv=None) -> None:
    args = plan(argv)
    comm = MPI.COMM_WORLD
    t0 = time.perf_counter()
    start, end, total, parallel = (args.times.with_suffix(".wall").read_text().strip("\n").split("\t") + [""])[:4]
    steps = read_steps(args.times)
    if int(total) != len(steps):
        raise ParameterError("times", str(args.times), f"the {total} steps make figures planned ({len(steps)} "
                             "finished: the run was interrupted or failed; rerun make bench-figures)")
    summary = summarise(steps, float(start), float(end), int(total), parallel)
    out = results_dir("benchmarks", comm=comm)
    summary["provenance"] = provenance({"times": str(args.times)}, time.perf_counter() - t0, comm)
    write_json(out / "figures_wall.json", summary, comm)
    if not args.quiet:
        say(comm, f"make figures: {summary['wall_s']} s wall for {summary['steps']} steps "
                  f"({summary['step_seconds_sum']} s of step time; k steps running: "
                  f"{summary['seconds_with_k_steps_running']}) → {out / 'figures_wall.json'}")


if __name__ == "__main__":
    run_cli(main)
