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

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from mpi4py import MPI

from geometry.opened_shell import ShellMarker
from forms.energies.base import energy_help
from parameters import Range, check, check_choice, check_field_types, check_tables, load_parameter_file
from solvers.functionals import BoundaryValues, ScalarFunctional
from solvers.generalized_alpha import SCHEMES, Scheme, TimeStepper
from solvers.modes import modal_participation, natural_modes
from solvers.snes import NonlinearProblem, SolverError
from workflows.cases import Folder, folder_for
from workflows.checkpoint import Checkpoint, check_resumable, staging_or_final_checkpoints
from workflows.cli import (Parser, apply_petsc_options, check_budget, check_interrupt, energy_params_from, integer,
                           interrupt_requested, petsc_identity, real, run_cli, say, validate_out, with_unit)
from workflows.fields import FIELD_FORMATS, FieldOutput
from workflows.output import ResultSet, atomic_write, write_csv, write_json
from workflows.progress import Progress, teller
from workflows.provenance import write_meta
from workflows.run_identity import RunIdentity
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
        check_field_types(self, owner)
        check_choice("scheme", self.scheme, SCHEMES, owner)
        check("rho_inf", self.rho_inf, Range.closed(0.0, 1.0), owner)
        check("t_max", self.t_max, Range.positive(), owner)
        check("dt", self.dt, Range(0.0, self.t_max, False, True), owner)
        check("fields_every", self.fields_every, Range(0, 1e9, True, True), owner)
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
    if p.energy != d.energy or p.energy_params:
        parts.append(p.energy)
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
    try:
        report = problem.solve()
    except SolverError as exc:
        scale = float(scene.load_scale.value)
        raise exc.with_context(stage="forward (static) solve", load=f"p_hat = {scene.params.p_hat * scale:g}",
                               min_J=f"{scene.solid.min_J():.6g}",
                               last_good_state="the unloaded shell (nothing was written)") from None
    finally:
        problem.destroy()
    return report.as_dict()


def loaded_shell(params: ShellParams, comm: MPI.Comm = MPI.COMM_WORLD) -> tuple[ShellScene, np.ndarray, dict]:
    """The scene with its forward picture solved: (scene, the forward state's local array, the
    solve's report); the scene's load is left switched on."""
    scene = ShellScene(params, comm)
    scene.load_scale.value = 1.0
    report = forward(scene)
    return scene, scene.solid.w.x.array.copy(), report


def shell_identity(params: ShellParams, settings: CollapseSettings, modes: int = 8, newton: dict | None = None,
                   petsc: dict | None = None) -> RunIdentity:
    """What an unfolding run's numbers and files depend on (workflows.run_identity)."""
    return RunIdentity("unfolding", {"shell": asdict(params), "collapse": asdict(settings), "modes": modes,
                                     "newton": newton or {}, "petsc": petsc_identity(petsc or {})})


def run(params: ShellParams, settings: CollapseSettings, comm: MPI.Comm = MPI.COMM_WORLD, out: Path | None = None,
        resume: bool = False, quiet: bool = False, modes: int = 8, checkpoint_every: int = 50,
        newton: dict | None = None, field_format: str = "vtx", identity: RunIdentity | None = None) -> dict:
    t_start = time.perf_counter()
    identity = identity or shell_identity(params, settings, modes, newton)
    folder = Path(out) if out is not None else folder_for("unfolding", identity).path
    case = case_name(params, settings) if out is not None else folder.name
    result_set = ResultSet(folder, identity, comm, resume=resume)
    out = result_set.path                  # everything is written into the staging folder, then swapped in
    if resume:
        check_resumable(out / "checkpoints", identity, comm)   # before any work: this run's, intact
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

    ckpt = Checkpoint(out / "checkpoints", s.space, comm, identity)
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
    result_set.commit()
    tell(f"unfolding {case}: t*_polar = {_f(summary['t_star_polar'])}, t*_radial = {_f(summary['t_star_radial'])}, "
              f"rim half time {_f(summary['relaxation_half_time'])}, T1 = {_f(summary.get('mode_periods', [None])[0])}, "
              f"{stepper.step_count} steps, {wall:.1f} s → {folder}")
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


PETSC_PREFIXES = ("fwd_", "collapse_", "modes_")   # forward solve, time steps, natural modes
SHELL_NUMBERS = {"nu": ("1", "Poisson's ratio (of an energy that has one)"), "thickness": ("R_I", "shell thickness"),
                 "mu_r": ("μ0", "shear modulus"), "p_hat": ("1", "rim traction / μ"),
                 "grading": ("1", "element growth toward the rim"), "bump": ("1", "< 1: refined toward the support "
                                                                               "edge and the rim"),
                 "theta_s": ("rad", "edge of the polar support"), "theta_op": ("rad", "the rim (opening angle)"),
                 "rho": ("ρ0", "density")}
SHELL_COUNTS = {"n_thickness": "elements through the wall", "n_meridian": "elements along the meridian",
                "n_support": "elements on the polar support (0: the uniform size)"}
COLLAPSE_NUMBERS = {"rho_inf": ("1", "spectral radius at infinite frequency"), "dt": ("γ", "time step"),
                    "t_end": ("γ", "end time (default: both collapse times found, plus 10 %)"),
                    "t_max": ("γ", "latest end time")}


def build_parser() -> Parser:
    dp, dc = ShellParams(), CollapseSettings()
    parser = Parser("python -m workflows.unfolding", __doc__, PETSC_PREFIXES, budget=True,
                    epilog=energy_help("μ0 (the scene's unit of stress)").replace(
                        "strain energies (", "strain energies (compressible ones only; "))
    parser.add_argument("--params", help="a .json/.toml file with [shell] and/or [collapse] tables (nothing else)")
    for name, (unit, text) in SHELL_NUMBERS.items():
        parser.add_argument(f"--{name.replace('_', '-')}", type=real, help=with_unit(text, unit, f"{getattr(dp, name):g}"))
    for name, text in SHELL_COUNTS.items():
        parser.add_argument(f"--{name.replace('_', '-')}", type=integer, help=with_unit(text, "1", getattr(dp, name)))
    parser.add_argument("--support", help="paper (u_Θ = 0 on the polar region, default) or clamped")
    parser.add_argument("--energy", help=f"a registered compressible strain energy (below; default {dp.energy})")
    parser.add_argument("--energy-param", action="append", default=[], metavar="NAME=VALUE[,VALUE]",
                        help="a further parameter of the energy (repeatable; units below)")
    parser.add_argument("--scheme", help=f"one of {', '.join(SCHEMES)} (default {dc.scheme})")
    for name, (unit, text) in COLLAPSE_NUMBERS.items():
        parser.add_argument(f"--{name.replace('_', '-')}", type=real, help=with_unit(text, unit, getattr(dc, name)))
    parser.add_argument("--full-newton", action="store_true", help="re-assemble the tangent at every iteration")
    parser.add_argument("--fields-every", type=integer, help=with_unit("field output every n steps (0: none)", "1",
                                                                       dc.fields_every))
    parser.add_argument("--field-format", default="vtx", choices=FIELD_FORMATS,
                        help="vtx (ADIOS2, ParaView; default), vtk (.pvd: ParaView and pyvista) or xdmf (ParaView)")
    parser.add_argument("--frames", type=integer, help=with_unit("record the outer and inner surfaces at up to N evenly "
                                                                 "spaced times into frames.npz (0: none)", "1", dc.frames))
    parser.add_argument("--resume", action="store_true", help="continue from the case's last checkpoint (refused "
                                                              "unless it is this run's, intact)")
    parser.add_argument("--out", help="output folder (default results/unfolding/<case>)")
    parser.add_argument("--quiet", action="store_true")
    return parser


def _parse(argv):
    args = build_parser().parse(argv)
    shell, collapse = {}, {}
    if args.params:
        data = load_parameter_file(args.params)
        check_tables(data, {"shell": tuple(ShellParams.__dataclass_fields__),
                            "collapse": tuple(CollapseSettings.__dataclass_fields__)})
        shell.update(data.get("shell", {}))
        collapse.update(data.get("collapse", {}))
    for k in (*SHELL_NUMBERS, *SHELL_COUNTS, "support", "energy"):
        v = getattr(args, k, None)
        if v is not None:
            shell[k] = v
    if args.energy_param:
        shell["energy_params"] = {**shell.get("energy_params", {}), **energy_params_from(args.energy_param)}
    for k in ("scheme", *COLLAPSE_NUMBERS, "fields_every", "frames"):
        v = getattr(args, k, None)
        if v is not None:
            collapse[k] = v
    if args.full_newton:
        collapse["reuse_tangent"] = False
    params, settings = ShellParams(**shell), CollapseSettings(**collapse)
    return args, params, settings, shell_identity(params, settings, petsc=args.petsc)


def parse(argv=None):
    """(ShellParams, CollapseSettings, args) of a command line."""
    args, params, settings, _ = _parse(argv)
    return params, settings, args


def identity_for(argv) -> RunIdentity:
    """The identity of the run a command line asks for (workflows.cases: the canonical cases)."""
    return _parse(argv)[3]


@dataclass(frozen=True)
class Plan:
    """A validated command line: what to run and where (nothing has been written)."""

    args: object
    params: ShellParams
    settings: CollapseSettings
    identity: RunIdentity
    folder: Folder


def plan(argv=None) -> Plan:
    """Parse and validate a command line completely, without meshing, solving or writing."""
    args, params, settings, identity = _parse(argv)
    n_support = params.n_support or round(params.n_meridian * params.theta_s / (params.theta_op - params.theta_s))
    dofs = 2.0 * (2 * params.n_thickness + 1) * (2 * (params.n_meridian + n_support) + 1)
    mesh = f"n_thickness = {params.n_thickness}, n_meridian = {params.n_meridian}, n_support = {n_support}"
    check_budget("mesh", mesh, dofs, "dofs", args.allow_large, "unknowns")
    check_budget("dt", settings.dt, (settings.t_end or settings.t_max) / settings.dt, "time_steps", args.allow_large,
                 "time steps (t_end, else t_max, over dt)")
    folder = folder_for("unfolding", identity, validate_out(args.out))
    if args.resume:
        check_resumable(staging_or_final_checkpoints(folder.path), identity)
    return Plan(args, params, settings, identity, folder)


def main(argv=None) -> None:
    p = plan(argv)
    apply_petsc_options(p.args.petsc)
    summary = run(p.params, p.settings, MPI.COMM_WORLD, p.folder.path if p.args.out else None, resume=p.args.resume,
                  quiet=p.args.quiet, field_format=p.args.field_format, identity=p.identity)
    if p.args.quiet:   # run() printed nothing: the result in one line
        say(MPI.COMM_WORLD, f"unfolding {summary['case']}: t*_polar = {_f(summary['t_star_polar'])}, t*_radial = "
                            f"{_f(summary['t_star_radial'])}, {summary['steps']} steps, {summary['wall_s']:.1f} s")


if __name__ == "__main__":
    run_cli(main)
