"""Scene U: the opened shell loaded at its rim (forward picture), released, and integrated in time.

    python -m workflows.unfolding --nu 0.49 --thickness 0.02 --support paper --rho-inf 0.8 \\
        --dt 0.02 [--t-end 20] [--scheme generalized_alpha|newmark|backward_euler] [--frames 100] [--resume]

writes results/unfolding/<case>/{timeseries.csv, forward.csv, modes.csv, summary.json, meta.json}
and the fields of the collapse in <case>/fields/ (not committed; workflows.fields, time = t in γ,
--field-format vtx|vtk|xdmf); with --frames N also
<case>/frames.npz, the displacement of the outer and inner surfaces at up to N evenly spaced
times (for animations). Times are in units of γ = sqrt(ρ0 R_I²/μ0). Measured: t*_polar (first
zero crossing of the rim's mean meridional displacement), t*_radial (of the radial displacement
at (R_I, Θ_op)), the rim's relaxation half time, the dominant periods (FFT of the signals and
the natural modes, with the forward state's modal content). PETSc options: -fwd_snes_monitor,
-collapse_snes_monitor, …
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from mpi4py import MPI

from geometry.opened_shell import ShellMarker
from parameters import Range, check, check_choice, load_parameter_file
from solvers.functionals import BoundaryValues, ScalarFunctional
from solvers.generalized_alpha import SCHEMES, Scheme, TimeStepper
from solvers.modes import modal_participation, natural_modes
from solvers.snes import NonlinearProblem, SolverError
from workflows.checkpoint import Checkpoint
from workflows.fields import FIELD_FORMATS, FieldOutput
from workflows.cli import check_interrupt, interrupt_requested, run_cli, say
from workflows.output import atomic_write, results_dir, write_csv, write_json
from workflows.progress import Progress, teller
from workflows.provenance import write_meta
from workflows.shell_scene import ShellParams, ShellScene

TIMESERIES_COLUMNS = ["t", "rim_u_theta", "rim_u_theta_elastic", "rim_u_R_inner", "rim_u_R_outer", "pole_u_z",
                      "kinetic", "strain", "total", "newton_its"]
# Newton on ~1e-4 strains: the residual of μF − μJ^(−2β)F^(−T) has a floor near 1e-8 relative
# (atol: the residual of the released or converged state sits at ~1e-14 in these units)
NEWTON = {"snes_rtol": 1e-7, "snes_atol": 1e-13, "snes_max_it": 10}


@dataclass(frozen=True)
class CollapseSettings:
    scheme: str = "generalized_alpha"
    rho_inf: float = 0.8
    dt: float = 0.02
    t_end: float | None = None       # None: until both collapse times are found, plus 10 %
    t_max: float = 60.0
    reuse_tangent: bool = True
    fields_every: int = 10           # VTX output of every n-th step (0: none)
    frames: int = 0                  # surfaces recorded at up to this many evenly spaced times (0: none)

    def __post_init__(self):
        owner = "unfolding"
        check_choice("scheme", self.scheme, SCHEMES, owner)
        check("rho_inf", self.rho_inf, Range.closed(0.0, 1.0), owner)
        check("dt", self.dt, Range.positive(), owner)
        check("t_max", self.t_max, Range.positive(), owner)
        if self.frames:
            check("frames", self.frames, Range.closed(2, 10_000), owner)
        if self.t_end is not None:
            check("t_end", self.t_end, Range(0.0, self.t_max, False, True), owner)

    def make_scheme(self) -> Scheme:
        return Scheme.named(self.scheme, self.rho_inf)


def case_name(p: ShellParams, c: CollapseSettings) -> str:
    d, dc = ShellParams(), CollapseSettings()
    parts = [f"{k}{getattr(p, k):g}" for k in ("nu", "thickness", "mu_r", "p_hat", "n_thickness", "n_meridian",
                                              "n_support", "grading", "bump") if getattr(p, k) != getattr(d, k)]
    parts += [f"{k}{getattr(c, k):g}" for k in ("rho_inf", "dt") if getattr(c, k) != getattr(dc, k)]
    if c.scheme != dc.scheme:
        parts.append(c.scheme)
    if not c.reuse_tangent:
        parts.append("full_newton")
    return "_".join([p.support] + parts)


def first_crossing(t: np.ndarray, y: np.ndarray, level: float = 0.0) -> float | None:
    """First time y(t) crosses `level` (linear interpolation), or None."""
    s = np.sign(y - level)
    idx = np.flatnonzero(s[1:] * s[:-1] <= 0)
    idx = idx[(s[idx] != 0) | (s[idx + 1] != 0)]
    if idx.size == 0:
        return None
    k = idx[0]
    if y[k + 1] == y[k]:
        return float(t[k])
    return float(t[k] + (level - y[k]) * (t[k + 1] - t[k]) / (y[k + 1] - y[k]))


def fft_periods(t: np.ndarray, y: np.ndarray, n: int = 3) -> list[float]:
    """Periods of the n strongest peaks of the spectrum of y − mean (window = the run)."""
    if len(t) < 8:
        return []
    dt = float(np.mean(np.diff(t)))
    spec = np.abs(np.fft.rfft((y - y.mean()) * np.hanning(len(y))))
    freq = np.fft.rfftfreq(len(y), dt)
    peaks = [i for i in range(1, len(spec) - 1) if spec[i] >= spec[i - 1] and spec[i] >= spec[i + 1]]
    peaks.sort(key=lambda i: -spec[i])
    return [float(1.0 / freq[i]) for i in peaks[:n] if freq[i] > 0]


class SurfaceRecorder:
    """Displacement (u_r, u_z) of the outer and inner surfaces at up to `capacity` evenly
    spaced steps of a run whose length is not known in advance: every `stride`-th step is kept,
    and when the record is full every other state is dropped and the stride doubled (so between
    capacity/2 and capacity states, always evenly spaced). Every rank keeps the steps and times
    (they decide when to record), rank 0 the values."""

    def __init__(self, scene: ShellScene, capacity: int):
        self.scene = scene
        self.capacity = capacity + capacity % 2     # even, so thinning keeps the latest state
        V = scene.solid.displacement().function_space
        polar = lambda x: np.arctan2(x[:, 0], x[:, 1])  # noqa: E731  (Θ: pole → rim)
        self.surfaces = {name: BoundaryValues(V, scene.domain.facet_tags, marker, order_by=polar)
                         for name, marker in (("outer", ShellMarker.OUTER), ("inner", ShellMarker.INNER))}
        self.steps: list[int] = []
        self.times: list[float] = []
        self.values: dict[str, list] = {"outer": [], "inner": []}
        self.stride = 1

    def record(self, step: int, t: float) -> None:
        if self.steps and (step - self.steps[0]) % self.stride:
            return
        u = self.scene.solid.displacement()
        for name, surface in self.surfaces.items():
            values = surface(u)
            if self.scene.comm.rank == 0:
                self.values[name].append(values.astype(np.float32))
        self.steps.append(step)
        self.times.append(t)
        if len(self.steps) > self.capacity:
            self.steps, self.times = self.steps[::2], self.times[::2]
            self.values = {k: v[::2] for k, v in self.values.items()}
            self.stride *= 2

    def arrays(self) -> dict:
        """The checkpoint's share: steps and times on every rank, the values on rank 0."""
        out = {"frame_steps": np.array(self.steps, dtype=np.int64), "frame_t": np.array(self.times)}
        if self.scene.comm.rank == 0:
            out.update({f"frame_u_{k}": np.array(v, dtype=np.float32) for k, v in self.values.items()})
        return out

    def restore(self, arrays: dict) -> None:
        if "frame_steps" not in arrays:   # a checkpoint without a record: record from here on
            return
        self.steps = [int(k) for k in arrays["frame_steps"]]
        self.times = [float(t) for t in arrays["frame_t"]]
        if self.scene.comm.rank == 0:
            self.values = {k: list(arrays[f"frame_u_{k}"]) for k in self.values}
        self.stride = self.steps[1] - self.steps[0] if len(self.steps) > 1 else 1

    def write(self, path: Path) -> None:
        if self.scene.comm.rank != 0:
            return
        with atomic_write(path, "wb") as fh:
            np.savez_compressed(fh, reference_outer=self.surfaces["outer"].coordinates,
                                reference_inner=self.surfaces["inner"].coordinates,
                                u_outer=np.array(self.values["outer"]),
                                u_inner=np.array(self.values["inner"]),
                                t=np.array(self.times), steps=np.array(self.steps, dtype=np.int64))


def forward(scene: ShellScene) -> dict:
    """The static forward picture under the rim traction (scaled by scene.load_scale)."""
    problem = NonlinearProblem(scene.residual, scene.solid.w, scene.bcs, prefix="fwd_", options=NEWTON)
    report = problem.solve()
    problem.destroy()
    return report.as_dict()


def loaded_shell(params: ShellParams, comm: MPI.Comm = MPI.COMM_WORLD) -> tuple[ShellScene, np.ndarray, dict]:
    """The scene with its forward picture solved: (scene, the forward state's local array, the
    solve's report); the scene's load is left switched on."""
    scene = ShellScene(params, comm)
    scene.load_scale.value = 1.0
    report = forward(scene)
    return scene, scene.solid.w.x.array.copy(), report


def run(params: ShellParams, settings: CollapseSettings, comm: MPI.Comm = MPI.COMM_WORLD, out: Path | None = None,
        resume: bool = False, quiet: bool = False, modes: int = 8, checkpoint_every: int = 50,
        newton: dict | None = None, field_format: str = "vtx") -> dict:
    t_start = time.perf_counter()
    case = case_name(params, settings)
    out = out or results_dir("unfolding", case, comm=comm)
    scene, u_forward, fwd = loaded_shell(params, comm)
    s = scene.solid
    forward_row = {"rim_u_theta": scene.rim_meridional(), "rim_u_R_mean": scene.rim_radial_mean(),
                   **scene.probes(), "newton_its": fwd["iterations"]}
    # natural modes about the reference state and the forward state's modal content
    mode_rows = []
    if modes:
        uf = s.w.copy()
        s.w.x.array[:] = 0.0
        scene.load_scale.value = 0.0
        pairs = natural_modes(scene.residual, s.w, scene.inertia, scene.bcs, n=modes, prefix="modes_")
        coeffs = modal_participation(uf, pairs, scene.inertia)
        norm2 = ScalarFunctional(scene.inertia(uf, uf), comm)()
        mode_rows = [{"mode": i, "omega": om, "period": 2 * math.pi / om if om > 0 else 0.0,
                      "participation": c, "energy_share": c**2 / norm2} for i, ((om, _), c) in
                     enumerate(zip(pairs, coeffs))]
        s.w.x.array[:] = u_forward
    # collapse: traction removed, from rest
    scene.load_scale.value = 0.0
    stepper = TimeStepper(s.w, scene.residual_at, scene.inertia, scene.bcs, settings.make_scheme(), settings.dt,
                          stored_energy=scene.stored_energy, prefix="collapse_", options={**NEWTON, **(newton or {})},
                          reuse_tangent=settings.reuse_tangent)
    sin_op = math.sin(params.theta_op)
    rows: list[dict] = []

    def record(its: int) -> None:
        e = stepper.energies()
        pr = scene.probes()
        u_theta = scene.rim_meridional()
        # the rim's meridional displacement without the axial translation u_z(pole) e_z
        # (e_z·e_Θ = −sin Θ at the rim) that the small polar support allows
        rows.append({"t": stepper.t, "rim_u_theta": u_theta, "rim_u_theta_elastic": u_theta + pr["pole_u_z"] * sin_op,
                     **pr, "kinetic": e["kinetic"], "strain": e["strain"], "total": e["total"], "newton_its": its})
        if frames is not None:
            frames.record(stepper.step_count, stepper.t)

    frames = SurfaceRecorder(scene, settings.frames) if settings.frames else None

    def save_checkpoint() -> None:
        ckpt.save({"w": stepper.w_n.x.array, "v": stepper.v_n.x.array, "a": stepper.a_n.x.array,
                   **(frames.arrays() if frames is not None else {})},
                  {"t": stepper.t, "step": stepper.step_count, "rows": rows})

    ckpt = Checkpoint(out / "checkpoints", s.space, comm)
    if resume:
        arrays, saved = ckpt.load()
        if settings.reuse_tangent:  # the kept tangent of the original run: at its first predictor
            stepper.freeze_tangent_at(u_forward)
        stepper.w_n.x.array[:], stepper.v_n.x.array[:], stepper.a_n.x.array[:] = arrays["w"], arrays["v"], arrays["a"]
        s.w.x.array[:] = arrays["w"]
        stepper.t, stepper.step_count = saved["t"], saved["step"]
        rows.extend(saved["rows"])
        if frames is not None:
            frames.restore(arrays)
        teller(quiet, comm)(f"resumed {case} at t = {stepper.t:.4f} (step {stepper.step_count})")
    else:
        stepper.set_initial_state(u_forward, None, acceleration="solve")
        record(0)
    # fields every fields_every-th step at the physical time (workflows.fields; stresses in units of μ0)
    fields = (FieldOutput(s, out / "fields" / ("collapse_resumed" if resume else "collapse"), field_format,
                          stress_unit=("mu0", 1.0), comm=comm) if settings.fields_every else None)
    if fields is not None and not resume:
        fields.write(stepper.t)   # the released forward state
    progress = Progress(settings.t_end or settings.t_max, f"unfolding {case}", quiet, comm)
    tell = teller(quiet, comm)
    tell(f"unfolding {case}: {scene.num_dofs()} dofs, {settings.scheme} ρ∞ = {settings.rho_inf:g}, "
              f"Δt = {settings.dt:g}; forward rim u_Θ = {forward_row['rim_u_theta']:.4e}")
    # first zero crossings, found on each new segment (and on the restored series after a resume)
    crossing = {k: first_crossing(np.array([r["t"] for r in rows]), np.array([r[k] for r in rows]))
                for k in ("rim_u_theta", "rim_u_R_inner")}
    t_found = None
    while True:
        if len(rows) >= 2:
            for k in crossing:
                if crossing[k] is None:
                    crossing[k] = first_crossing(np.array([rows[-2]["t"], rows[-1]["t"]]),
                                                 np.array([rows[-2][k], rows[-1][k]]))
        tp, tr = crossing["rim_u_theta"], crossing["rim_u_R_inner"]
        if settings.t_end is not None:
            if stepper.t >= settings.t_end - 1e-12:
                break
        elif tp is not None and tr is not None:
            t_found = t_found or 1.1 * max(tp, tr)
            if stepper.t >= t_found:
                break
        if stepper.t >= settings.t_max - 1e-12:
            break
        try:
            report = stepper.step()
        except SolverError as exc:
            # keep the last converged state (u_n, v_n, a_n are still the previous step's)
            save_checkpoint()
            raise exc.with_context(step=stepper.step_count + 1, t=round(stepper.t + stepper.dt, 12),
                                   min_J=s.min_J(), saved_state=f"t = {stepper.t:g} in {ckpt.dir}") from None
        record(report.iterations)
        if fields is not None and stepper.step_count % settings.fields_every == 0:
            fields.write(stepper.t)
        stop_requested = interrupt_requested()
        if stepper.step_count % checkpoint_every == 0 or stop_requested:
            save_checkpoint()
        check_interrupt()
        r = rows[-1]
        if t_found is not None:
            progress.set_total(t_found)   # the ETA is an upper bound (t_max) until both crossings are found
        progress.update(r["t"], None if stepper.step_count % 100 else
                        f"  t = {r['t']:8.3f}  rim u_Θ = {r['rim_u_theta']: .4e}  rim u_R = {r['rim_u_R_inner']: .4e}  "
                        f"E = {r['total']:.6e}  its {r['newton_its']}", t=f"{r['t']:.3f}")
    progress.close()
    if fields is not None:
        fields.close()
    stepper.destroy()
    wall = time.perf_counter() - t_start
    summary = measures(rows, forward_row, mode_rows)
    summary.update({"case": case, "support": params.support, "dt": settings.dt, "rho_inf": settings.rho_inf,
                    "scheme": settings.scheme, "reuse_tangent": settings.reuse_tangent,
                    "mesh": {"n_thickness": params.n_thickness, "n_meridian": params.n_meridian,
                             "n_support": params.n_support, "grading": params.grading, "bump": params.bump},
                    "dofs": scene.num_dofs(), "steps": stepper.step_count,
                    "t_simulated": stepper.t, "wall_s": round(wall, 3),
                    "newton_its_mean": float(np.mean([r["newton_its"] for r in rows[1:]])) if len(rows) > 1 else 0.0})
    write_csv(out / "timeseries.csv", rows, TIMESERIES_COLUMNS, comm)
    write_csv(out / "forward.csv", [forward_row], comm=comm)
    if mode_rows:
        write_csv(out / "modes.csv", mode_rows, comm=comm)
    if frames is not None:
        frames.write(out / "frames.npz")
    write_json(out / "summary.json", summary, comm)
    write_meta(out, {"shell": params.as_dict(), "collapse": asdict(settings)}, wall, comm,
               mesh=scene.domain.description, dofs=scene.num_dofs(), results=summary)
    tell(f"unfolding {case}: t*_polar = {_f(summary['t_star_polar'])}, t*_radial = {_f(summary['t_star_radial'])}, "
              f"rim half time {_f(summary['relaxation_half_time'])}, T1 = {_f(summary.get('mode_periods', [None])[0])}, "
              f"{stepper.step_count} steps, {wall:.1f} s → {out}")
    return summary


def _f(v):
    return "not reached" if v is None else f"{v:.5g}"


def measures(rows: list[dict], forward_row: dict, mode_rows: list[dict]) -> dict:
    """The collapse times and periods of a time series (see the module docstring)."""
    t = np.array([r["t"] for r in rows])
    u_th = np.array([r["rim_u_theta"] for r in rows])
    u_el = np.array([r["rim_u_theta_elastic"] for r in rows])
    u_r = np.array([r["rim_u_R_inner"] for r in rows])
    E = np.array([r["total"] for r in rows])
    out = {"t_star_polar": first_crossing(t, u_th), "t_star_radial": first_crossing(t, u_r),
           "t_star_polar_elastic": first_crossing(t, u_el),
           "relaxation_half_time": first_crossing(t, u_th, 0.5 * u_th[0]) if len(t) > 1 else None,
           "forward": forward_row,
           "energy_drift": float(np.max(np.abs(E - E[0])) / abs(E[0])) if E[0] else 0.0,
           "fft_periods_rim_u_theta": fft_periods(t, u_th), "fft_periods_rim_u_R": fft_periods(t, u_r)}
    if mode_rows:
        out["mode_periods"] = [m["period"] for m in mode_rows]
        out["mode_energy_shares"] = [m["energy_share"] for m in mode_rows]
        out["dominant_periods"] = [m["period"] for m in sorted(mode_rows, key=lambda m: -m["energy_share"])[:3]]
    return out


def parse(argv=None):
    parser = argparse.ArgumentParser(prog="python -m workflows.unfolding", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    dp, dc = ShellParams(), CollapseSettings()
    parser.add_argument("--params", help="a .json/.toml file with 'shell' and/or 'collapse' tables")
    for name in ("nu", "thickness", "mu_r", "p_hat", "grading", "bump", "theta_s", "theta_op", "rho"):
        parser.add_argument(f"--{name.replace('_', '-')}", type=float, help=f"default {getattr(dp, name):g}")
    for name in ("n_thickness", "n_meridian", "n_support"):
        parser.add_argument(f"--{name.replace('_', '-')}", type=int, help=f"default {getattr(dp, name)}")
    parser.add_argument("--support", help="paper (u_Θ = 0 on the polar region, default) or clamped")
    parser.add_argument("--scheme", help=f"one of {', '.join(SCHEMES)} (default {dc.scheme})")
    for name in ("rho_inf", "dt", "t_end", "t_max"):
        parser.add_argument(f"--{name.replace('_', '-')}", type=float, help=f"default {getattr(dc, name)}")
    parser.add_argument("--full-newton", action="store_true", help="re-assemble the tangent at every iteration")
    parser.add_argument("--fields-every", type=int, help="field output every n steps (0: none)")
    parser.add_argument("--field-format", default="vtx", choices=FIELD_FORMATS,
                        help="vtx (ADIOS2, ParaView; default), vtk (.pvd: ParaView and pyvista) or xdmf (ParaView)")
    parser.add_argument("--frames", type=int, help="record the outer and inner surfaces at up to N evenly "
                                                   "spaced times into frames.npz (default 0: none)")
    parser.add_argument("--resume", action="store_true")
    parser.add_argument("--out")
    parser.add_argument("--quiet", action="store_true")
    args, _petsc = parser.parse_known_args(argv)
    shell, collapse = {}, {}
    if args.params:
        data = load_parameter_file(args.params)
        shell.update(data.get("shell", {}))
        collapse.update(data.get("collapse", {}))
    for k in ShellParams.__dataclass_fields__:
        v = getattr(args, k, None)
        if v is not None:
            shell[k] = v
    for k in ("scheme", "rho_inf", "dt", "t_end", "t_max", "fields_every", "frames"):
        v = getattr(args, k, None)
        if v is not None:
            collapse[k] = v
    if args.full_newton:
        collapse["reuse_tangent"] = False
    return ShellParams(**shell), CollapseSettings(**collapse), args


def main(argv=None) -> None:
    params, settings, args = parse(argv)
    summary = run(params, settings, MPI.COMM_WORLD, Path(args.out) if args.out else None, resume=args.resume,
                  quiet=args.quiet, field_format=args.field_format)
    if args.quiet:   # run() printed nothing: the result in one line
        say(MPI.COMM_WORLD, f"unfolding {summary['case']}: t*_polar = {_f(summary['t_star_polar'])}, t*_radial = "
                            f"{_f(summary['t_star_radial'])}, {summary['steps']} steps, {summary['wall_s']:.1f} s")


if __name__ == "__main__":
    run_cli(main)
