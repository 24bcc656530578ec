"""Scene U: the opened shell loaded at its rim (forward picture), released, and integrated in time.

    python -m workflows.unfolding --nu 0.49 --thickness 0.02 --support paper --rho-inf 0.8 \\
        [--tol 1e-4 | --dt 0.02] [--t-end 20] [--scheme generalized_alpha|newmark|backward_euler] \\
        [--frames 100] [--resume]

(--rho-inf: generalized_alpha only; --tol, --dt-initial, --error-norm: the adaptive step only, not
with --dt; backward_euler: with --dt only, it has no error estimate for the adaptive step)

writes results/unfolding/<case>/{timeseries.csv, forward.csv, modes.csv, summary.json, meta.json}
and the fields of the collapse in <case>/fields/ (not committed; workflows.run.fields, time = t in γ,
--field-format vtk|vtx|xdmf, vtk by default); with --frames N also
<case>/frames.npz, the displacement of the outer and inner surfaces at up to N evenly spaced
times (for animations). Times are in units of γ = sqrt(ρ0 R_I²/μ0). The step is adaptive by
default (a local error tolerance `--tol`, relative to the forward displacement's largest nodal
value: solvers.generalized_alpha.StepControl); `--dt` runs a fixed step instead. Measured:
t*_polar (first zero crossing of the rim's mean meridional displacement), t*_radial (of the
radial displacement at (R_I, Θ_op)), the rim's relaxation half time (its meridional displacement
at half the released value), each located between steps by the cubic Hermite interpolant of the
signal and its rate (the stepper's velocity), so the measure does not depend on the step at first
order; the dominant periods (FFT of the signals and the natural modes, with the forward state's
modal content). PETSc options: -fwd_snes_monitor, -collapse_snes_monitor, …
"""

from __future__ import annotations

import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from mpi4py import MPI

from forms.energies.base import energy_help
from forms.energies.checks import check_energy
from forms.functionals import ScalarFunctional
from parameters import (CoupledParameterError, ParameterError, Range, check, check_choice, check_positive_int,
                        check_tables, checked_fields, load_parameter_file)
from parameters.declare import setting
from scenes.shell import RimSignals, ShellParams, ShellScene, SurfaceRecorder
from solvers.generalized_alpha import ADAPTIVE_SCHEMES, ERROR_NORMS, SCHEMES, Scheme, StepControl, TimeStepper
from solvers.modes import factorisation as shift_invert_factorisation, modal_participation, natural_modes
from solvers.snes import NonlinearProblem, SolverError, factorisation
from solvers.time_series import fft_periods, first_crossing, hermite_root
from workflows.run.cases import Folder, folder_for, run_name
from workflows.run.checkpoint import Checkpoint, check_resumable, check_resume, finished_run
from workflows.run.cli import (Parser, add_settings, apply_petsc_options, check_budget, check_interrupt,
                               given_settings, merge_energy_params, interrupt_requested, petsc_identity,
                               run_cli, say, saying_file_energy_params, validate_out)
from workflows.run.fields import DEFAULT_FORMAT, FIELD_FORMATS, FORMAT_HELP, FieldOutput, format_identity
from workflows.run.identity import RunIdentity
from workflows.run.output import ResultSet, atomic_write, read_finished, read_json, write_csv, write_json
from workflows.run.progress import Progress, teller
from workflows.run.provenance import write_meta

TIMESERIES_COLUMNS = ["t", "dt", "rim_u_theta", "rim_v_theta", "rim_u_theta_elastic", "rim_v_theta_elastic",
                      "rim_u_R_inner", "rim_v_R_inner", "rim_u_R_outer", "pole_u_z", "kinetic", "strain", "total",
                      "newton_its", "rejected"]
# the energies of the time series (kinetic, strain and their balance: the stepper's bookkeeping)
# are evaluated at every ENERGY_EVERY-th step, at the released state and at the last step; the
# rows between leave the three cells empty. The reported strain energy (evaluated without
# cancellation, forms.energy_evaluation) costs as much as a residual: at every step it was a fifth
# of the default run. Its balance decays (generalized-α's dissipation, ~1e-4 of it per step), so
# the drift max |E − E_0| / |E_0| is that of the last row: the same number as over every step
ENERGY_COLUMNS = ("kinetic", "strain", "total")
ENERGY_EVERY = 10
# a checkpoint every CHECKPOINT_EVERY steps (~0.6 s of the default run; each costs ~10 ms of
# writes and syncs), at a stop (SIGINT/SIGTERM: the step reached) and at the end
CHECKPOINT_EVERY = 250
# Newton on ~1e-4 strains: the residual of μF − μJ^(−2β)F^(−T) has a floor near 1e-8 relative to
# the released load, so rtol 1e-7 at a fixed step (the stepper sets atol = 1e-7 × that load's
# residual norm; an adaptive step sets its own rtol, see solvers.generalized_alpha)
NEWTON = {"snes_max_it": 10}
NEWTON_FIXED_STEP = {"snes_rtol": 1e-7}
# the forward (static) solve: from zero to the loaded state, the released load's residual ~1e-6
# stol: a nearly incompressible energy's residual floor (round-off of the bulk term) lies above
# rtol × ‖R(0)‖; Newton has converged when its step no longer moves the state
FORWARD_NEWTON = {"snes_rtol": 1e-7, "snes_atol": 1e-13, "snes_stol": 1e-10, "snes_max_it": 10}
# the adaptive step's defaults (chosen by `unfolding_studies convergence`, see README)
DEFAULT_TOL = 1e-3
DEFAULT_DT_INITIAL = 1e-3
DEFAULT_ERROR_NORM = "max"
# generalized-α's spectral radius at infinite frequency (the other schemes have their own fixed one)
DEFAULT_RHO_INF = 0.8


def collapse_newton(comm: MPI.Comm, fixed_step: bool = False) -> dict:
    """The collapse's Newton (NEWTON, and NEWTON_FIXED_STEP at a fixed step). Its LU is PETSc's
    own on one process: at these sizes its back-substitutions, one or two per step, cost less
    than MUMPS' (stepping_cpu_s of this CLI with -collapse_pc_factor_mat_solver_type mumps or
    petsc, three interleaved repeats, not a committed benchmark: the default run −10 %, 4 × 192
    −14 % and 8 × 384 (29 k dofs) −8 % to t = 2; `make bench`: 272 → 235 floors); MUMPS across
    processes (PETSc's own LU is serial)."""
    return {**NEWTON, **(NEWTON_FIXED_STEP if fixed_step else {}),
            "pc_factor_mat_solver_type": "petsc" if comm.size == 1 else "mumps"}


@dataclass(frozen=True)
class CollapseSettings:
    scheme: str = setting("generalized_alpha", "the time integrator", choices=SCHEMES)
    rho_inf: float = setting(DEFAULT_RHO_INF, "spectral radius at infinite frequency (generalized_alpha only)")
    dt: float | None = setting(None, "a fixed time step instead of the adaptive one (default: adaptive)", "γ")
    tol: float | None = setting(None, "local error tolerance of the adaptive step", shown_default=DEFAULT_TOL)
    dt_initial: float = setting(DEFAULT_DT_INITIAL, "first step of the adaptive step (not with --dt)", "γ")
    error_norm: str = setting(DEFAULT_ERROR_NORM, "the adaptive step's error norm (max: the largest nodal error; mass: "
                              "sqrt(eᵀMe); not with --dt)", choices=ERROR_NORMS)
    t_end: float | None = setting(None, "end time (default: both collapse times found, plus 10 %)", "γ")
    t_max: float = setting(60.0, "latest end time", "γ")
    reuse_tangent: bool = setting(True, "reuse the tangent across Newton iterations (--full-newton: no)",
                                  option=False)
    fields_every: int = setting(10, "field output every n steps (0: none)")
    frames: int = setting(0, "record the outer and inner surfaces at up to N evenly spaced times into "
                          "frames.npz (0: none)")

    def __post_init__(self):
        """Every refusal of a collapse's settings, so that plan() makes them before anything is
        written. A setting the run would ignore is refused too, not accepted: it would be echoed
        as if it applied and give a case folder of its own (another fingerprint) with the numbers
        of the run without it. Such a setting is refused only when it differs from its default,
        so that no default (and no canonical case's fingerprint) moves."""
        with checked_fields(self, "unfolding"):   # a NaN or an infinity: refused by its range check
            self._check_ranges()

    def _check_ranges(self) -> None:
        owner = "unfolding"
        check_choice("scheme", self.scheme, SCHEMES, owner)
        check("rho_inf", self.rho_inf, Range.closed(0.0, 1.0), owner)
        if self.scheme != "generalized_alpha" and self.rho_inf != DEFAULT_RHO_INF:
            # Scheme.named takes ρ∞ for generalized-α only (newmark's is 1, backward_euler's 0)
            raise ParameterError("rho_inf", self.rho_inf, f"unset (or its default {DEFAULT_RHO_INF:g}) with scheme "
                                 f"{self.scheme}: only generalized_alpha has a ρ∞ to set", owner)
        check_choice("error_norm", self.error_norm, ERROR_NORMS, owner)
        check("t_max", self.t_max, Range.positive(), owner)
        if self.dt is not None:
            check("dt", self.dt, Range(0.0, self.t_max, False, True), owner)
            if self.tol is not None:
                raise ParameterError("tol", self.tol, "unset when a fixed step dt is given (dt: a fixed step, "
                                     "tol: the adaptive step's error tolerance)", owner)
            if self.dt_initial != DEFAULT_DT_INITIAL:
                raise ParameterError("dt_initial", self.dt_initial, f"unset (or its default {DEFAULT_DT_INITIAL:g}) "
                                     "when a fixed step dt is given: a fixed step has no initial adaptive step", owner)
            if self.error_norm != DEFAULT_ERROR_NORM:
                raise ParameterError("error_norm", self.error_norm, f"unset (or its default {DEFAULT_ERROR_NORM}) "
                                     "when a fixed step dt is given: a fixed step has no error control", owner)
        else:
            if self.scheme not in ADAPTIVE_SCHEMES:
                # the adaptive step needs the scheme's local error estimate (Scheme.error_constant)
                raise ParameterError("scheme", self.scheme, f"{' or '.join(ADAPTIVE_SCHEMES)} for the adaptive "
                                     f"step ({self.scheme} has no local error estimate); with a fixed step "
                                     "(dt, --dt) every scheme is valid", owner)
            check("tol", self.error_tol, Range.open(0.0, 1.0), owner)
            check("dt_initial", self.dt_initial, Range(0.0, self.t_max, False, True), owner)
        check_positive_int("fields_every", self.fields_every, owner, minimum=0, maximum=10**9)
        if self.frames and not 2 <= self.frames <= 10_000:
            raise ParameterError("frames", self.frames, "0 (none) or an integer in [2, 10000]", owner)
        if self.t_end is not None:
            check("t_end", self.t_end, Range(0.0, self.t_max, False, True), owner)
            self._check_step_within_t_end(owner)

    def _check_step_within_t_end(self, owner: str) -> None:
        """A fixed dt, or the adaptive step's first dt_initial, no longer than t_end: the stepper
        steps past t_end by what is left of a step (--dt 0.01 --t-end 0.005 ran to t = 0.01;
        --dt-initial 10 --t-end 1 to t = 1.0045 after 10 rejections)."""
        name, step, what = (("dt", self.dt, "a fixed step") if self.dt is not None else
                            ("dt_initial", self.dt_initial, "the adaptive step's first step"))
        if step <= self.t_end:
            return
        raise CoupledParameterError(name, {
            name: (step, f"{name} <= t_end = {self.t_end:g} ({what} no longer than the run)"),
            "t_end": (self.t_end, f"t_end >= {name} = {step:g} (a run no shorter than {what}; or a smaller "
                                  f"{name})")}, owner)

    def make_scheme(self) -> Scheme:
        return Scheme.named(self.scheme, self.rho_inf)

    @property
    def adaptive(self) -> bool:
        return self.dt is None

    @property
    def error_tol(self) -> float:
        return DEFAULT_TOL if self.tol is None else self.tol

    def make_control(self) -> StepControl | None:
        """The step control of an adaptive run (None: fixed step)."""
        return StepControl(tol=self.error_tol, dt_initial=self.dt_initial, norm=self.error_norm) if self.adaptive else None

    def describe_step(self) -> str:
        return f"Δt = {self.dt:g}" if not self.adaptive else f"adaptive Δt, tol = {self.error_tol:g}"


def forward(scene: ShellScene) -> dict:
    """The static forward picture under the rim traction (scaled by scene.rim_load)."""
    problem = NonlinearProblem(scene.residual, scene.solid.w, scene.bcs, prefix="fwd_", options=FORWARD_NEWTON)
    try:
        report = problem.solve()
    except SolverError as exc:
        scale = float(scene.rim_load.value)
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
    scene.rim_load.value = 1.0
    report = forward(scene)
    return scene, scene.solid.w.x.array.copy(), report


def shell_identity(params: ShellParams, settings: CollapseSettings, modes: int = 8, newton: dict | None = None,
                   petsc: dict | None = None, field_format: str = DEFAULT_FORMAT) -> RunIdentity:
    """What an unfolding run's numbers and files depend on (workflows.run.identity)."""
    outputs = format_identity(field_format, bool(settings.fields_every))
    return RunIdentity("unfolding", {"shell": asdict(params), "collapse": asdict(settings), "modes": modes,
                                     "newton": newton or {}, "petsc": petsc_identity(petsc or {}),
                                     **({"outputs": outputs} if outputs else {})})


def natural_mode_rows(scene: ShellScene, u_forward: np.ndarray, modes: int) -> list[dict]:
    """The shell's lowest `modes` natural modes about the reference state and the forward state's
    modal content (its participation and energy share in each); leaves the state at u_forward."""
    s = scene.solid
    uf = s.w.copy()
    s.w.x.array[:] = 0.0
    scene.rim_load.value = 0.0
    pairs = natural_modes(scene.residual, s.w, scene.inertia, scene.bcs, n=modes, prefix="modes_")
    coeffs = modal_participation(uf, pairs, scene.inertia)
    norm2 = ScalarFunctional(scene.inertia(uf, uf), scene.comm)()
    s.w.x.array[:] = u_forward
    return [{"mode": i, "omega": om, "period": 2 * math.pi / om if om > 0 else 0.0,
             "participation": c, "energy_share": c**2 / norm2} for i, ((om, _), c) in enumerate(zip(pairs, coeffs))]


def collapse_options(comm: MPI.Comm, settings: CollapseSettings, newton: dict | None = None) -> dict:
    """The options the collapse's stepper gives its Newton (over the stepper's own, SNES options only)."""
    return {**collapse_newton(comm, fixed_step=not settings.adaptive), **(newton or {})}


def collapse_stepper(scene: ShellScene, settings: CollapseSettings, newton: dict | None = None) -> TimeStepper:
    """The time stepper of the collapse, from the settings (scheme, fixed or adaptive step)."""
    options = collapse_options(scene.comm, settings, newton)
    return TimeStepper(scene.solid.w, scene.residual_at, scene.inertia, scene.bcs, settings.make_scheme(),
                       settings.dt, stored_energy=scene.stored_energy, prefix="collapse_", options=options,
                       reuse_tangent=settings.reuse_tangent, control=settings.make_control())


class CollapseSeries:
    """The collapse's record: a row per step (time, step, the rim signals and their rates, the
    energies at every ENERGY_EVERY-th step and at the first and last, Newton's work) and the
    surfaces at up to `frames` times; with the stepper's state it is what a checkpoint holds."""

    COUNTS = ("newton_its", "rejected")

    def __init__(self, scene: ShellScene, stepper: TimeStepper, frames: int):
        self.stepper = stepper
        self.signals = RimSignals(scene, stepper.v)
        self.rows: list[dict] = []
        self.frames = SurfaceRecorder(scene, frames) if frames else None

    def record(self, report) -> None:
        st = self.stepper
        row = {"t": st.t, "dt": report.dt if report else 0.0, **self.signals(),
               "newton_its": report.iterations if report else 0, "rejected": report.rejected if report else 0}
        self.rows.append(row)
        if report is None or st.step_count % ENERGY_EVERY == 0:
            self._add_energies(row)
        if self.frames is not None:
            self.frames.record(st.step_count, st.t)

    def _add_energies(self, row: dict) -> None:
        e = self.stepper.energies()
        row.update({c: e[c] for c in ENERGY_COLUMNS})

    def finish(self) -> None:
        """The energies of the last row (the stepper's current state) when its step had none."""
        if self.rows and "total" not in self.rows[-1]:
            self._add_energies(self.rows[-1])

    @staticmethod
    def _pack(row: dict) -> list[float]:
        """A row of the checkpoint's table (NaN: no energies at this step)."""
        return [row.get(c, math.nan) for c in TIMESERIES_COLUMNS]

    def snapshot(self) -> tuple[dict, dict]:
        arrays, state = self.stepper.snapshot()
        series = np.array([self._pack(r) for r in self.rows], dtype=float)
        return ({**arrays, "series": series, **(self.frames.arrays() if self.frames is not None else {})},
                {"t": self.stepper.t, "step": self.stepper.step_count, "stepper": state})

    def restore(self, arrays: dict, saved: dict) -> None:
        self.stepper.restore(arrays, saved["stepper"])
        self.rows.extend({c: (int(x) if c in self.COUNTS else float(x)) for c, x in zip(TIMESERIES_COLUMNS, r)
                          if not (c in ENERGY_COLUMNS and math.isnan(x))} for r in arrays["series"])
        if self.frames is not None:
            self.frames.restore(arrays)

    def destroy(self) -> None:
        self.signals.destroy()


class CollapseEnd:
    """When the collapse has run far enough: at t_end if given, else 10 % past the later of the
    two first crossings (the rim's meridional and radial displacement through zero), and at t_max
    at the latest. The crossings are looked for on each new segment of the series."""

    SIGNALS = ("rim_u_theta", "rim_u_R_inner")

    def __init__(self, settings: CollapseSettings, rows: list[dict]):
        self.settings = settings
        self.crossing = {k: series_crossing(rows, k) for k in self.SIGNALS}   # (a resumed series)
        self.t_found: float | None = None

    def reached(self, t: float, rows: list[dict]) -> bool:
        for k in self.crossing:
            if self.crossing[k] is None:
                self.crossing[k] = segment_crossing(rows, k)
        tp, tr = self.crossing["rim_u_theta"], self.crossing["rim_u_R_inner"]
        if self.settings.t_end is not None:
            if t >= self.settings.t_end - 1e-12:
                return True
        elif tp is not None and tr is not None:
            self.t_found = self.t_found or 1.1 * max(tp, tr)
            if t >= self.t_found:
                return True
        return t >= self.settings.t_max - 1e-12


def run_description(params: ShellParams, settings: CollapseSettings, scene: ShellScene, stepper: TimeStepper,
                    rows: list[dict], wall: float, cpu: float, setup_cpu: float, stepping_cpu: float) -> dict:
    """How the run was made and what it cost, for its summary (the measures aside)."""
    steps = rows[1:]
    return {"support": params.support, "dt": settings.dt, "tol": settings.error_tol if settings.adaptive else None,
            "rho_inf": settings.rho_inf, "scheme": settings.scheme, "reuse_tangent": settings.reuse_tangent,
            "mesh": {"n_thickness": params.n_thickness, "n_meridian": params.n_meridian,
                     "n_support": params.n_support, "grading": params.grading, "bump": params.bump},
            "dofs": scene.num_dofs(), "steps": stepper.step_count, "rejected_steps": stepper.rejections,
            "tangent_assemblies": stepper.tangent_assemblies,
            "dt_range": [min(r["dt"] for r in steps), max(r["dt"] for r in steps)] if steps else None,
            "t_simulated": stepper.t, "wall_s": round(wall, 3), "cpu_s": round(cpu, 3),
            "setup_cpu_s": round(setup_cpu, 3), "stepping_cpu_s": round(stepping_cpu, 3),
            "newton_its_total": int(sum(r["newton_its"] for r in rows)),
            "newton_its_mean": float(np.mean([r["newton_its"] for r in steps])) if steps else 0.0}


def run(params: ShellParams, settings: CollapseSettings, comm: MPI.Comm = MPI.COMM_WORLD, out: Path | None = None,
        resume: bool = False, quiet: bool = False, modes: int = 8, checkpoint_every: int = CHECKPOINT_EVERY,
        newton: dict | None = None, field_format: str = DEFAULT_FORMAT, identity: RunIdentity | None = None,
        series_files: bool = True) -> dict:
    """One unfolding run into `out` (default: its case folder). cpu_s is the CPU time of the whole
    call; of it, setup_cpu_s that of the forward solve, the natural modes and the stepper's set-up
    (up to the released state), stepping_cpu_s that of the time steps themselves (the stepper's
    step(): Newton, the error estimate), the records, field output, frames and checkpoints aside —
    the same number whatever the run writes. series_files=False: no timeseries.csv, forward.csv,
    modes.csv (a study's own runs, whose rows are in the study's table: nobody reads them)."""
    t_start, cpu_start = time.perf_counter(), time.process_time()
    identity = identity or shell_identity(params, settings, modes, newton, field_format=field_format)
    folder = folder_for("unfolding", identity, None if out is None else Path(out), resume=resume,
                        check_contents=False).path
    case = folder.name if out is None else run_name("unfolding", identity)    # its name whatever the folder
    if resume and finished_run(folder, identity):
        # nothing to continue: the finished set stays as it is (its fields too), its summary is returned
        check_resumable(folder / "checkpoints", identity, comm, missing_ok=True)
        summary = finished_summary(folder, comm)
        tell = teller(quiet, comm)
        tell(f"nothing to resume: unfolding {summary['case']} in {folder} is finished; rerun without --resume to "
             "compute it again")
        tell(result_line(summary, folder))
        return summary
    result_set = ResultSet(folder, identity, comm, resume=resume)
    out = result_set.path                  # everything is written into the staging folder, then swapped in
    if resume:
        check_resumable(out / "checkpoints", identity, comm)   # before any work: this run's, intact
    try:
        scene, u_forward, fwd = loaded_shell(params, comm)
    except SolverError:
        result_set.abandon()       # nothing traced, nothing left (a resumed run's checkpoint stays)
        raise
    s = scene.solid
    forward_row = {"rim_u_theta": scene.rim_meridional(), "rim_u_R_mean": scene.rim_radial_mean(),
                   **scene.probes(), "newton_its": fwd["iterations"]}
    mode_rows = natural_mode_rows(scene, u_forward, modes) if modes else []
    # collapse: traction removed, from rest
    scene.rim_load.value = 0.0
    stepper = collapse_stepper(scene, settings, newton)
    series = CollapseSeries(scene, stepper, settings.frames)
    rows, frames, record = series.rows, series.frames, series.record
    # checkpoint_every = 0: none at all (a study's runs, never resumed: each checkpoint's code
    # identity and state write cost ~0.3 s of a 4 s run)
    ckpt = Checkpoint(out / "checkpoints", s.space, comm, identity) if (checkpoint_every or resume) else None

    def save_checkpoint() -> None:
        if ckpt is None:
            return
        arrays, scalars = series.snapshot()
        ckpt.save(arrays, scalars)

    if resume:
        series.restore(*ckpt.load())
        teller(quiet, comm)(f"resumed {case} at t = {stepper.t:.4f} (step {stepper.step_count})")
    else:
        stepper.set_initial_state(u_forward, None, acceleration="solve")
        record(None)
    # fields every fields_every-th step at the physical time (workflows.run.fields; stresses in units of μ0)
    fields = (FieldOutput(s, out / "fields" / ("collapse_resumed" if resume else "collapse"), field_format,
                          stress_unit=("mu0", 1.0), comm=comm) if settings.fields_every else None)
    if fields is not None and not resume:
        fields.write(stepper.t)   # the released forward state
    progress = Progress(settings.t_end or settings.t_max, f"unfolding {case}", quiet, comm)
    tell = teller(quiet, comm)
    tell(f"unfolding {case}: {scene.num_dofs()} dofs, {settings.scheme} ρ∞ = {settings.rho_inf:g}, "
         f"{settings.describe_step()}; forward rim u_Θ = {forward_row['rim_u_theta']:.4e}")
    # first crossings, found on each new segment (and on the restored series after a resume)
    end = CollapseEnd(settings, rows)
    setup_cpu, stepping_cpu = time.process_time() - cpu_start, 0.0
    try:
        while not end.reached(stepper.t, rows):
            try:
                c0 = time.process_time()
                report = stepper.step()
                stepping_cpu += time.process_time() - c0
            except SolverError as exc:
                # keep the last converged state (u_n, v_n, a_n are still the previous step's) and
                # nothing else: the checkpoint the diagnosis names (no result set is committed)
                save_checkpoint()
                if fields is not None:
                    fields.close()
                result_set.abandon()
                raise exc.with_context(step=stepper.step_count + 1, t=round(stepper.t + stepper.dt, 12),
                                       min_J=s.min_J(),
                                       saved_state=f"t = {stepper.t:g} in {ckpt.dir}" if ckpt else "none (no checkpoints)") from None
            record(report)
            if fields is not None and stepper.step_count % settings.fields_every == 0:
                fields.write(stepper.t)
            stop_requested = interrupt_requested()
            if (checkpoint_every and stepper.step_count % checkpoint_every == 0) or stop_requested:
                save_checkpoint()
            check_interrupt()
            r = rows[-1]
            if end.t_found is not None:
                progress.set_total(end.t_found)   # the ETA is an upper bound (t_max) until both crossings are found
            progress.update(r["t"], None if stepper.step_count % 100 else
                            f"  t = {r['t']:8.3f}  Δt = {r['dt']:.2e}  rim u_Θ = {r['rim_u_theta']: .4e}  "
                            f"rim u_R = {r['rim_u_R_inner']: .4e}  E = {r.get('total', math.nan):.6e}  "
                            f"its {r['newton_its']}",
                            t=f"{r['t']:.3f}")
    finally:
        progress.close()
        if fields is not None:
            fields.close()   # also when interrupted or failed: VTK writes its .pvd on close
    series.finish()
    save_checkpoint()     # the final state too: a --resume of a run stopped before its commit ends at once
    stepper.destroy()
    series.destroy()
    wall, cpu = time.perf_counter() - t_start, time.process_time() - cpu_start
    summary = {**measures(rows, forward_row, mode_rows), "case": case,
               **run_description(params, settings, scene, stepper, rows, wall, cpu, setup_cpu, stepping_cpu)}
    if series_files:
        write_csv(out / "timeseries.csv", rows, TIMESERIES_COLUMNS, comm)
        write_csv(out / "forward.csv", [forward_row], comm=comm)
        if mode_rows:
            write_csv(out / "modes.csv", mode_rows, comm=comm)
    if frames is not None and comm.rank == 0:
        with atomic_write(out / "frames.npz", "wb") as fh:
            np.savez_compressed(fh, **frames.frames())
    write_json(out / "summary.json", summary, comm)
    write_meta(out, {"shell": params.as_dict(), "collapse": asdict(settings)}, wall, comm,
               mesh=scene.domain.description, dofs=scene.num_dofs(), results=summary)
    result_set.commit()
    tell(result_line(summary, folder))
    return summary


def finished_summary(folder: Path, comm: MPI.Comm = MPI.COMM_WORLD) -> dict:
    """What run() returned for the finished run in `folder`: its summary, read back."""
    return read_finished(folder, lambda folder: read_json(folder / "summary.json"), comm)


def result_line(summary: dict, folder: Path) -> str:
    """A run's result in one line: its headlines, its steps and time, and where it is (the run's
    last line, and all that --quiet prints)."""
    periods = summary.get("mode_periods") or [None]
    return (f"unfolding {summary['case']}: t*_polar = {_f(summary['t_star_polar'])}, t*_radial = "
            f"{_f(summary['t_star_radial'])}, rim half time {_f(summary['relaxation_half_time'])}, "
            f"T1 = {_f(periods[0])}, {summary['steps']} steps ({summary['rejected_steps']} rejected), "
            f"{summary['wall_s']:.1f} s → {folder}")


# the rate column of each signal (rows of other integrators may lack them: linear crossings then)
RATES = {"rim_u_theta": "rim_v_theta", "rim_u_R_inner": "rim_v_R_inner", "rim_u_theta_elastic": "rim_v_theta_elastic"}


def series_crossing(rows: list[dict], key: str, level: float = 0.0) -> float | None:
    """first_crossing of the column `key` of `rows`, with its rate column when the rows have one."""
    if len(rows) < 2:
        return None
    t = np.array([r["t"] for r in rows])
    y = np.array([r[key] for r in rows])
    rate = RATES.get(key)
    v = np.array([r[rate] for r in rows]) if rate and rate in rows[0] else None
    return first_crossing(t, y, level, v)


def segment_crossing(rows: list[dict], key: str, level: float = 0.0) -> float | None:
    """series_crossing of the last two rows (the same number: the Hermite root of their one
    interval, or the linear crossing without rates), without building arrays (it runs every step)."""
    if len(rows) < 2:
        return None
    r0, r1 = rows[-2], rows[-1]
    rate = RATES.get(key)
    if rate is None or rate not in r0:
        return series_crossing(rows[-2:], key, level)
    return hermite_root(float(r0["t"]), float(r1["t"]), float(r0[key]) - level, float(r1[key]) - level,
                        float(r0[rate]), float(r1[rate]))


def _f(v):
    return "not reached" if v is None else f"{v:.5g}"


def measures(rows: list[dict], forward_row: dict, mode_rows: list[dict]) -> dict:
    """The collapse times and periods of a time series (see the module docstring)."""
    t = np.array([r["t"] for r in rows])
    u_th = np.array([r["rim_u_theta"] for r in rows])
    u_r = np.array([r["rim_u_R_inner"] for r in rows])
    E = np.array([r["total"] for r in rows if "total" in r])
    out = {"t_star_polar": series_crossing(rows, "rim_u_theta"), "t_star_radial": series_crossing(rows, "rim_u_R_inner"),
           "t_star_polar_elastic": series_crossing(rows, "rim_u_theta_elastic"),
           "relaxation_half_time": series_crossing(rows, "rim_u_theta", 0.5 * u_th[0]) if len(t) > 1 else None,
           "forward": forward_row,
           "energy_drift": float(np.max(np.abs(E - E[0])) / abs(E[0])) if E[0] else 0.0,
           "fft_periods_rim_u_theta": fft_periods(t, u_th), "fft_periods_rim_u_R": fft_periods(t, u_r)}
    if mode_rows:
        out["mode_periods"] = [m["period"] for m in mode_rows]
        out["mode_energy_shares"] = [m["energy_share"] for m in mode_rows]
        out["dominant_periods"] = [m["period"] for m in sorted(mode_rows, key=lambda m: -m["energy_share"])[:3]]
    return out


PETSC_PREFIXES = ("fwd_", "collapse_", "modes_")   # forward solve, time steps, natural modes
def build_parser() -> Parser:
    parser = Parser("python -m workflows.unfolding", __doc__, PETSC_PREFIXES, budget=True,
                    epilog=energy_help("μ0 (the scene's unit of stress)", incompressible=False))
    parser.add_argument("--params", help="a .json/.toml file with [shell] and/or [collapse] tables (nothing else)")
    add_settings(parser, ShellParams)
    parser.add_argument("--energy-param", action="append", default=[], metavar="NAME=VALUE[,VALUE]",
                        help="a further parameter of the energy (repeatable; units below)")
    add_settings(parser, CollapseSettings)
    parser.add_argument("--full-newton", action="store_true", help="re-assemble the tangent at every iteration")
    parser.add_argument("--field-format", default=DEFAULT_FORMAT, choices=FIELD_FORMATS, help=FORMAT_HELP)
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
    file_shell = dict(shell)
    command_line = given_settings(args, ShellParams)
    shell.update(command_line)
    from_file = merge_energy_params(shell, file_shell, command_line, args.energy_param, ShellParams.energy)
    rank = dict.fromkeys(collapse, 1)          # how explicitly each was given: 2 the command line, 1 the file
    given = given_settings(args, CollapseSettings)
    collapse.update(given)
    rank.update(dict.fromkeys(given, 2))
    if args.full_newton:
        collapse["reuse_tangent"] = False
    with saying_file_energy_params(args.params, from_file, "unfolding"):
        params = ShellParams(**shell)
    try:
        settings = CollapseSettings(**collapse)
    except CoupledParameterError as err:       # a rule over several names the one given, if only one was
        raise err.naming_given(rank) from None
    return args, params, settings, shell_identity(params, settings, petsc=args.petsc, field_format=args.field_format)


def parse(argv=None):
    """(ShellParams, CollapseSettings, args) of a command line."""
    args, params, settings, _ = _parse(argv)
    return params, settings, args


def identity_for(argv) -> RunIdentity:
    """The identity of the run a command line asks for (workflows.run.cases: the canonical cases)."""
    return _parse(argv)[3]


@dataclass(frozen=True)
class Plan:
    """A validated command line: what to run and where (nothing has been written)."""

    args: object
    params: ShellParams
    settings: CollapseSettings
    identity: RunIdentity
    folder: Folder


def time_span(settings: CollapseSettings) -> tuple[float, str]:
    """The time the run integrates to, for its step budget, and how that is known: t_end if given;
    else its collapse event (CollapseEnd), which no setting tells before the run, so t_max, the
    latest it can end, and the estimate is an upper bound."""
    if settings.t_end is not None:
        return settings.t_end, f"to t_end = {settings.t_end:g}"
    return settings.t_max, (f"to t_max = {settings.t_max:g}: an upper bound, the run ends at its collapse event "
                            "(both collapse times found, plus 10 %: t ≈ 14.7 γ for the default shell) if that comes "
                            "first; with --t-end T the estimate is to T")


def plan(argv=None) -> Plan:
    """Parse and validate a command line completely, without meshing, solving or writing."""
    args, params, settings, identity = _parse(argv)
    n_support = params.n_support or round(params.n_meridian * params.theta_s / (params.theta_op - params.theta_s))
    dofs = 2.0 * (2 * params.n_thickness + 1) * (2 * (params.n_meridian + n_support) + 1)
    mesh = f"n_thickness = {params.n_thickness}, n_meridian = {params.n_meridian}, n_support = {n_support}"
    check_budget("mesh", mesh, dofs, "dofs", args.allow_large, "unknowns")
    span, until = time_span(settings)
    if settings.adaptive:
        # generalized-α is second order: Δt ∝ tol^(1/3); the default (tol 1e-3) takes ~85 steps per γ
        check_budget("tol", settings.error_tol, 85.0 * span * (1e-3 / settings.error_tol) ** (1 / 3), "time_steps",
                     args.allow_large, f"time steps (estimated: 85 per unit of time at tol = 1e-3, ∝ tol^(−1/3), "
                                       f"{until})")
    else:
        check_budget("dt", settings.dt, span / settings.dt, "time_steps", args.allow_large,
                     f"time steps (over dt, {until})")
    folder = folder_for("unfolding", identity, validate_out(args.out), resume=args.resume)
    if args.resume:
        check_resume(folder.path, identity)       # (a finished run: run() then changes nothing)
    check_energy(params.make_energy(), "unfolding")        # a law written wrong is refused here, not by Newton
    return Plan(args, params, settings, identity, folder)


def main(argv=None) -> None:
    p = plan(argv)
    apply_petsc_options(p.args.petsc, [factorisation("fwd_", FORWARD_NEWTON), shift_invert_factorisation("modes_"),
                                       factorisation("collapse_", collapse_options(MPI.COMM_WORLD, p.settings))])
    summary = run(p.params, p.settings, MPI.COMM_WORLD, p.folder.path if p.args.out else None, resume=p.args.resume,
                  quiet=p.args.quiet, field_format=p.args.field_format, identity=p.identity)
    if p.args.quiet:   # run() printed nothing: the result in one line
        say(MPI.COMM_WORLD, result_line(summary, p.folder.path))


if __name__ == "__main__":
    run_cli(main)
