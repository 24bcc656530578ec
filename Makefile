# softshell — every target runs inside the dolfinx Debian container through container/run
# (host dolfinx if it imports, else a cached Debian 13 rootfs, else docker/podman).
#
# `make help` lists the targets and what each costs.

SHELL := /bin/bash
RUN := container/run
# every python step is counted by container/make-step ("[k/N] workflows.x …" under make figures)
STEP := container/make-step
PY := $(STEP) $(RUN) python3
MPIRUN := mpirun -n 2
export OMP_NUM_THREADS ?= 1

# The code each result depends on is derived from the imports (container/make-deps): a rule that
# runs `python3 -m workflows.x` lists $(DEPS_workflows.x), every repository file that module
# imports, directly or not. .deps.mk is remade whenever a Python file changes.
PY_FILES := $(shell find parameters geometry forms solvers scenes workflows examples -name '*.py' 2>/dev/null)
.deps.mk: $(PY_FILES) container/make-deps
	@container/make-deps > $@.$$$$.part && mv $@.$$$$.part $@    # one temporary per make: two makes may race here
include .deps.mk
# A fresh clone's files all carry the time of the checkout, so make would take every result for
# older than its code: before the first build, each tracked file gets the time of its last commit
# (container/restore-mtimes), so that a result is stale exactly when its code was committed later.
ifeq ($(wildcard .scratch/.mtimes-restored),)
$(shell container/restore-mtimes >/dev/null 2>&1 && mkdir -p .scratch && touch .scratch/.mtimes-restored)
endif

.PHONY: all env test test-serial test-mpi figures report verification snap-through unfolding unfolding-reference studies atlas atlas-figures \
        bench bench-figures peer check-3d examples lint clean help
comma := ,
space := $(empty) $(empty)
.DELETE_ON_ERROR:

all: figures

help:
	@printf '%s\n' \
	'softshell: soft axisymmetric shells in dolfinx 0.9. Every target runs in the project environment' \
	'(container/run: host dolfinx, else a cached Debian 13 rootfs, else docker/podman).' \
	'' \
	'  make figures     the whole report: every figure and table under results/, and results/README.md;' \
	'                   remakes only what is out of date, says [step/of] and each step'"'"'s time as it goes' \
	'                   (every step remade, make -B figures: 44 steps: 110 s wall on 2 idle cores in a fast hour, results/benchmarks/figures_wall.json)' \
	'  make test        the physics tests, serially and under mpirun -n 2 (with the forms compiled: 2.5–3 min in a fast hour, 4–6.5 in slower ones)' \
	'  make examples    the examples: a new energy in UFL on the B = 22 dome, a new scene (the bulge test), a dome from a parameter file; ~20 s' \
	'  make bench       speed benchmarks and the peers (dolfiny, SNESNEWTONAL) -> results/benchmarks/ (the benchmarks 19 s, the peers 9.6 min, idle machine)' \
	'  make bench-figures   make -B figures, timed: each step, and how many ran at once -> results/benchmarks/figures_wall.json' \
	'  make check-3d    the 3D B = 26 dome against the Fourier-harmonic prediction (4.4–10.7 min by the hour; not in figures)' \
	'  make atlas       the design atlas of the domes on Dask -> results/atlas/ (the sweep 3.1–10 min on 2 cores, by the hour; resumes; not in figures)' \
	'  make b26         issue 14: B = 26 P_cr under refinement, the pump, the n = 2 branch, imperfections, measured vs modelled (15 min; not in figures)' \
	'  make unfolding-reference   the unfolding headlines'"'"' converged reference and the runs that chose the default, results/unfolding/history (185 s + 13 s in the committed runs; not in figures)' \
	'  make env         build or check the environment, print its versions (first build ~2 min, 3 GB)' \
	'  make lint        pyflakes over the code' \
	'  make clean       remove caches and the bulky regenerated fields (keeps the committed results)' \
	'' \
	'  make snap-through | unfolding | studies | verification   one part of the report' \
	'  make results/snap_through/B22/summary.json               one run (any result file is a target)' \
	'' \
	'One scene by hand: container/run python3 -m workflows.snap_through --help (README: "Run one scene").'

env:
env:
	@$(RUN) python3 -c "import sys, dolfinx, basix, ufl, ffcx, petsc4py, gmsh, pyvista; \
	print('python  ', sys.version.split()[0]); print('dolfinx ', dolfinx.__version__); \
	print('basix   ', basix.__version__); print('ufl     ', ufl.__version__); \
	print('ffcx    ', ffcx.__version__); print('petsc4py', petsc4py.__version__); \
	print('gmsh    ', gmsh.__version__); print('pyvista ', pyvista.__version__)"

test: test-serial test-mpi

test-serial:
	$(PY) -m pytest -q

test-mpi:
	$(RUN) $(MPIRUN) python3 -m pytest -q -m mpi -p no:cacheprovider

lint:
	$(PY) -m pyflakes parameters forms geometry solvers scenes workflows tests examples

# --- verification ---------------------------------------------------------------------------
VERIF := results/verification
verification: $(VERIF)/sphere_inflation.png $(VERIF)/stepper.png

$(VERIF)/sphere_inflation/path.csv: $(DEPS_workflows.sphere_inflation)
	$(PY) -m workflows.sphere_inflation

# --- Scene S: snap-through of the thesis' domes ---------------------------------------------
SNAP := results/snap_through
SPECIMENS := B18 B22 B26
SNAP_FIG := $(addprefix $(SNAP)/,assembly.png pv_paths.png meridians.png render_B22.png snap_B22.gif controls_B26.png table_6_7_bars.png \
            table_6_7_errors.png equivalent_circle.png mesh_study.png energy_released.png ring_vs_clamped.png)
RING_MESH := --n-thickness 4 --n-meridian 48 --max-steps 150 --accept-failure
snap-through: $(SNAP_FIG)

$(SNAP)/%/summary.json: $(DEPS_workflows.snap_through)
	$(PY) -m workflows.snap_through $(SNAP_ARGS_$*) --quiet
SNAP_ARGS_B18 := --specimen B18
SNAP_ARGS_B22 := --specimen B22
SNAP_ARGS_B26 := --specimen B26
# the ring held above and below at twice the elements in each direction: its P_cr moves with the mesh
SNAP_ARGS_B22_ring_sandwich_fine := --specimen B22 --ring --ring-support sandwich --n-thickness 8 --n-meridian 96 \
    --max-steps 150 --accept-failure --no-fields --out $(SNAP)/B22_ring_sandwich_fine
SNAP_ARGS_B26_pressure := --specimen B26 --control pressure --no-fields
SNAP_ARGS_B26_volume := --specimen B26 --control volume --no-fields
$(foreach s,$(SPECIMENS),$(eval SNAP_ARGS_$(s)_ring := --specimen $(s) --ring $(RING_MESH) --no-fields))
$(foreach s,$(SPECIMENS),$(eval SNAP_ARGS_$(s)_ring_sandwich := --specimen $(s) --ring --ring-support sandwich $(RING_MESH) --no-fields))

$(SNAP)/summary.csv: $(foreach s,$(SPECIMENS),$(SNAP)/$(s)/summary.json) $(DEPS_workflows.studies.snap_through)
	$(PY) -m workflows.studies.snap_through summary
$(SNAP)/summary_ring.csv: $(foreach s,$(SPECIMENS),$(SNAP)/$(s)_ring/summary.json) $(DEPS_workflows.studies.snap_through)
	$(PY) -m workflows.studies.snap_through summary --cases $(subst $(space),$(comma),$(addsuffix _ring,$(SPECIMENS))) --name summary_ring.csv
$(SNAP)/summary_ring_sandwich.csv: $(foreach s,$(SPECIMENS),$(SNAP)/$(s)_ring_sandwich/summary.json) $(DEPS_workflows.studies.snap_through)
	$(PY) -m workflows.studies.snap_through summary --cases $(subst $(space),$(comma),$(addsuffix _ring_sandwich,$(SPECIMENS))) --name summary_ring_sandwich.csv
$(SNAP)/analytic/summary.json: $(DEPS_workflows.models.thesis)
	$(PY) -m workflows.models.thesis
$(SNAP)/mesh_study/study.csv: $(DEPS_workflows.studies.snap_through)
	$(PY) -m workflows.studies.snap_through mesh

SNAP_PATHS := $(foreach s,$(SPECIMENS),$(SNAP)/$(s)/summary.json)
# the figures of the clamped specimens' paths
$(SNAP)/assembly.png $(SNAP)/pv_paths.png $(SNAP)/meridians.png $(SNAP)/energy_released.png $(SNAP)/snap_B22.gif $(SNAP)/controls_B26.png &: $(SNAP_PATHS) $(SNAP)/B26_pressure/summary.json $(SNAP)/B26_volume/summary.json $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.snap_assembly) $(DEPS_workflows.figures.snap_paths) $(DEPS_workflows.figures.snap_meridians) $(DEPS_workflows.figures.snap_energy) $(DEPS_workflows.figures.animate_snap) $(DEPS_workflows.figures.snap_controls)
	$(PY) -m workflows.figures.batch snap_assembly snap_paths snap_meridians snap_energy animate_snap:B22 snap_controls
# the tables against the thesis and the ring supports
$(SNAP)/table_6_7_bars.png $(SNAP)/table_6_7_errors.png $(SNAP)/equivalent_circle.png $(SNAP)/ring_vs_clamped.png &: $(SNAP_PATHS) $(SNAP)/summary.csv $(SNAP)/summary_ring.csv $(SNAP)/summary_ring_sandwich.csv $(SNAP)/analytic/summary.json $(SNAP)/B22_ring_sandwich_fine/summary.json $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.snap_table) $(DEPS_workflows.figures.snap_equivalent_circle) $(DEPS_workflows.figures.snap_ring)
	$(PY) -m workflows.figures.batch snap_table snap_equivalent_circle snap_ring

$(VERIF)/stepper/summary.json: $(DEPS_workflows.studies.stepper_verification)
	$(PY) -m workflows.studies.stepper_verification
# the figures are drawn a group to a process (workflows.figures.batch: a process of its own would cost
# each figure ~1.5 s of CPU before it draws); a group is remade when any of its data or code is newer
$(VERIF)/sphere_inflation.png $(VERIF)/stepper.png &: $(VERIF)/sphere_inflation/path.csv $(VERIF)/stepper/summary.json $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.sphere_inflation) $(DEPS_workflows.figures.stepper_verification)
	$(PY) -m workflows.figures.batch sphere_inflation stepper_verification

# --- Scene U: unfolding of the opened shell ---------------------------------------------------
UNF := results/unfolding
UNF_FIG := $(addprefix $(UNF)/,collapse.png forward.png sweeps.png convergence.png model_only.png unfolding.gif render.png)
unfolding: $(UNF_FIG) $(UNF)/summary.json

$(UNF)/paper/summary.json: $(DEPS_workflows.unfolding)
	$(PY) -m workflows.unfolding --frames 100 --quiet
$(UNF)/clamped/summary.json: $(DEPS_workflows.unfolding)
	$(PY) -m workflows.unfolding --support clamped --quiet
$(UNF)/paper_model/summary.json: $(DEPS_workflows.models.paper)
	$(PY) -m workflows.models.paper
$(UNF)/forward/load_sweep.csv: $(DEPS_workflows.studies.unfolding)
	$(PY) -m workflows.studies.unfolding forward
$(UNF)/sweeps/study.csv: $(UNF)/paper/summary.json $(DEPS_workflows.studies.unfolding)
	$(PY) -m workflows.studies.unfolding sweeps
# the converged reference of the headlines (mesh, thickness and tolerance refined together; 185 s
# in the committed run) and with it the runs that say why the default is what it is (ρ∞, the
# previous default; 13 s), results/unfolding/history: committed, not part of figures, remade only
# by `make unfolding-reference` (their rules name no code, so that a change of the unfolding's code
# does not make figures rebuild them). What reads them is remade when they are newer: the
# convergence and fidelity studies and the summary (the reference), the speed–accuracy figure (both).
unfolding-reference:
	$(MAKE) -B $(UNF)/reference/reference.json $(UNF)/history/study.csv
$(UNF)/reference/reference.json:
	$(PY) -m workflows.studies.unfolding reference
$(UNF)/history/study.csv: $(UNF)/reference/reference.json
	$(PY) -m workflows.studies.unfolding history
# the default row is the default run, read (as the sweeps' default points)
$(UNF)/convergence/study.csv: $(UNF)/paper/summary.json $(UNF)/reference/reference.json $(DEPS_workflows.studies.unfolding)
	$(PY) -m workflows.studies.unfolding convergence
$(UNF)/summary.json: $(UNF)/paper/summary.json $(UNF)/clamped/summary.json $(UNF)/paper_model/summary.json $(UNF)/sweeps/study.csv $(UNF)/convergence/study.csv $(UNF)/reference/reference.json $(DEPS_workflows.studies.unfolding)
	$(PY) -m workflows.studies.unfolding summary

# the collapse, the forward model and the animation
$(UNF)/collapse.png $(UNF)/forward.png $(UNF)/model_only.png $(UNF)/unfolding.gif &: $(UNF)/paper/summary.json $(UNF)/clamped/summary.json $(UNF)/paper_model/summary.json $(UNF)/forward/load_sweep.csv $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.unfold_collapse) $(DEPS_workflows.figures.unfold_forward) $(DEPS_workflows.figures.unfold_model_only) $(DEPS_workflows.figures.animate_unfolding)
	$(PY) -m workflows.figures.batch unfold_collapse unfold_forward unfold_model_only animate_unfolding:paper

# --- cross-scene studies ---------------------------------------------------------------------
STUDY := results/studies
STUDY_FIG := $(addprefix $(STUDY)/,stability.png pareto.png ogden.png harmonic_stability.png dynamic_snap.png pcr_methods.png \
             continuation.png b26.png b26_branch.png b26_branch_render.png)
studies: $(STUDY_FIG)
$(STUDY)/stability/series.csv: $(DEPS_workflows.studies.cross_scene)
	$(PY) -m workflows.studies.cross_scene stability
$(STUDY)/fidelity/study.csv: $(UNF)/paper/summary.json $(UNF)/reference/reference.json $(DEPS_workflows.studies.cross_scene)
	$(PY) -m workflows.studies.cross_scene fidelity
$(STUDY)/ogden/table.csv: $(DEPS_workflows.studies.cross_scene)
	$(PY) -m workflows.studies.cross_scene ogden
$(STUDY)/pcr_methods/study.csv: $(SNAP)/mesh_study/study.csv $(DEPS_workflows.studies.pcr_methods)
	$(PY) -m workflows.studies.pcr_methods --quiet
$(STUDY)/continuation/summary.json: $(DEPS_workflows.studies.continuation)
	$(PY) -m workflows.studies.continuation --quiet
$(STUDY)/harmonic_stability/summary.json: $(DEPS_workflows.studies.harmonic_stability)
	$(PY) -m workflows.studies.harmonic_stability --quiet
$(STUDY)/dynamic_snap/summary.json: $(DEPS_workflows.studies.dynamic_snap)
	$(PY) -m workflows.studies.dynamic_snap --quiet

# issue 14: B = 26 under refinement, the pump at 400 ml/min, the n = 2 branch and the imperfection
# sensitivity (coupled harmonics), the branch's 3D check, measured against modelled (too long for the
# report: ~9 + 8 + 12 + 4 + 10 min on one core); `make figures` redraws b26.png, b26_branch.png and
# b26_branch_render.png from the committed results/studies/b26*/ (no rule makes them there: run `make b26`)
.PHONY: b26
b26:
	$(PY) -m workflows.studies.b26 levels --quiet
	$(PY) -m workflows.studies.b26 loading --quiet
	$(PY) -m workflows.studies.b26_branch branch --quiet
	$(PY) -m workflows.studies.b26_branch imperfection --quiet
	$(PY) -m workflows.studies.b26_branch_3d --quiet
	$(PY) -m workflows.studies.b26 table
	$(PY) -m workflows.figures.study_b26
	$(PY) -m workflows.figures.study_b26_branch
	$(STEP) $(RUN) xvfb-run -a python3 -m workflows.figures.b26_branch_render

# the cross-scene figures, a group to a process (workflows.figures.batch)
# the unfolding's sweeps and convergence, and the cost-accuracy front they feed
$(UNF)/sweeps.png $(UNF)/convergence.png $(STUDY)/pareto.png &: $(UNF)/sweeps/study.csv $(UNF)/paper_model/summary.json $(UNF)/convergence/study.csv $(UNF)/history/study.csv $(STUDY)/fidelity/study.csv $(SNAP)/mesh_study/study.csv $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.unfold_sweeps) $(DEPS_workflows.figures.unfold_convergence) $(DEPS_workflows.figures.study_pareto)
	$(PY) -m workflows.figures.batch unfold_sweeps unfold_convergence study_pareto
# the mesh study and the methods that locate P_cr on it
$(SNAP)/mesh_study.png $(STUDY)/pcr_methods.png &: $(SNAP)/mesh_study/study.csv $(STUDY)/pcr_methods/study.csv $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.snap_mesh) $(DEPS_workflows.figures.study_pcr_methods)
	$(PY) -m workflows.figures.batch snap_mesh study_pcr_methods
# the renders (pyvista under xvfb-run): the B = 22 dome, the unfolding, the B = 26 n = 2 branch
$(SNAP)/render_B22.png $(UNF)/render.png $(STUDY)/b26_branch_render.png &: $(SNAP)/B22/summary.json $(UNF)/paper/summary.json $(STUDY)/b26_branch/summary.json $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.snap_render) $(DEPS_workflows.figures.unfold_render) $(DEPS_workflows.figures.b26_branch_render)
	$(STEP) $(RUN) xvfb-run -a python3 -m workflows.figures.batch snap_render:B22 unfold_render:paper b26_branch_render

# the long studies: harmonic stability, the dynamic snap, the continuation methods
$(STUDY)/harmonic_stability.png $(STUDY)/dynamic_snap.png $(STUDY)/continuation.png &: $(STUDY)/harmonic_stability/summary.json $(STUDY)/dynamic_snap/summary.json $(SNAP)/B22/summary.json $(STUDY)/continuation/summary.json $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.study_harmonics) $(DEPS_workflows.figures.study_dynamic_snap) $(DEPS_workflows.figures.study_continuation)
	$(PY) -m workflows.figures.batch study_harmonics study_dynamic_snap study_continuation
# the short ones and the committed B = 26 results
$(STUDY)/stability.png $(STUDY)/ogden.png $(STUDY)/b26.png $(STUDY)/b26_branch.png &: $(STUDY)/stability/series.csv $(STUDY)/ogden/table.csv $(STUDY)/b26/summary.json $(STUDY)/b26/measured_vs_model.csv $(STUDY)/b26_branch/summary.json $(STUDY)/b26_imperfection/summary.json $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.study_stability) $(DEPS_workflows.figures.study_ogden) $(DEPS_workflows.figures.study_b26) $(DEPS_workflows.figures.study_b26_branch)
	$(PY) -m workflows.figures.batch study_stability study_ogden study_b26 study_b26_branch

# the 3D check of the harmonic study (too long for the report: 4.4–10.7 min on one core, by the hour)
check-3d: $(STUDY)/dome_3d_check/summary.json
$(STUDY)/dome_3d_check/summary.json: $(STUDY)/harmonic_stability/summary.json $(DEPS_workflows.studies.dome_3d)
	$(PY) -m workflows.studies.dome_3d --quiet

# --- the design atlas of the domes (workflows.studies.atlas, on Dask) ---------------------------
# `make atlas` runs the sweep (not part of figures: 3.1–10 min on this 2-core machine, by the hour; a rerun skips
# every finished case, so an interrupted sweep resumes); `make figures` redraws its figures from the
# committed table results/atlas/atlas.csv
ATLAS := results/atlas
ATLAS_FIGS := pcr snap_back phase energy models design
ATLAS_FIG := $(foreach f,$(ATLAS_FIGS),$(ATLAS)/atlas_$(f).png)
atlas: $(DEPS_workflows.studies.atlas)
	$(PY) -m workflows.studies.atlas
atlas-figures: $(ATLAS_FIG)
$(ATLAS_FIG) &: $(ATLAS)/atlas.csv $(ATLAS)/summary.json $(DEPS_workflows.figures.batch) $(DEPS_workflows.figures.atlas_pcr) $(DEPS_workflows.figures.atlas_snap_back) $(DEPS_workflows.figures.atlas_phase) $(DEPS_workflows.figures.atlas_energy) $(DEPS_workflows.figures.atlas_models) $(DEPS_workflows.figures.atlas_design)
	$(PY) -m workflows.figures.batch atlas_pcr atlas_snap_back atlas_phase atlas_energy atlas_models atlas_design

# --- the report -----------------------------------------------------------------------------
# `figures` counts the commands a dry run of `report` would run, then runs them, each announcing
# itself as [k/N] (container/make-step), on every core the machine has (JOBS=…, or make's own -j,
# overrides it: the steps are independent but for the files they share, which make orders)
STEPS_FILE := .scratch/make-steps
# the cores present: nproc honours OMP_NUM_THREADS (=1 here, exported above) and would answer 1
JOBS ?= $(shell env -u OMP_NUM_THREADS -u OMP_THREAD_LIMIT nproc 2>/dev/null || echo 1)
PARALLEL = $(if $(findstring -j,$(MAKEFLAGS))$(findstring jobserver,$(MAKEFLAGS)),,-j$(JOBS))
# a dry run (make -n figures) only lists the steps: the counting recipe below would run under -n
# (it calls $(MAKE)) and reset the step files
DRY_RUN := $(findstring n,$(firstword -$(MAKEFLAGS)))
figures:
ifneq ($(DRY_RUN),)
	$(MAKE) --no-print-directory report
else
	@mkdir -p .scratch && rm -f $(STEPS_FILE) $(STEPS_FILE).times $(STEPS_FILE).wall; start=$$(date +%s); \
	total=$$($(MAKE) --no-print-directory -n report | grep -c '^container/make-step '); \
	echo "make figures: $$total steps"; \
	SOFTSHELL_STEPS_FILE=$(CURDIR)/$(STEPS_FILE) SOFTSHELL_STEPS_TOTAL=$$total $(MAKE) --no-print-directory $(PARALLEL) report && \
	end=$$(date +%s) && printf '%s\t%s\t%s\t%s\n' "$$start" "$$end" "$$total" "$(PARALLEL)" > $(STEPS_FILE).wall && \
	echo "make figures: $$total steps in $$(( end - start )) s wall (each step's time: $(STEPS_FILE).times)"
endif
# The longest steps first (each with what it waits for): under -j the two cores then end on the
# short figure steps, not with one long study running alone (a lone step leaves the second core idle)
LONGEST_FIRST := $(UNF)/paper/summary.json $(STUDY)/harmonic_stability/summary.json $(UNF)/convergence/study.csv \
    $(UNF)/sweeps/study.csv $(STUDY)/continuation/summary.json $(SNAP)/mesh_study/study.csv \
    $(STUDY)/dynamic_snap/summary.json $(STUDY)/fidelity/study.csv $(STUDY)/pcr_methods/study.csv \
    $(SNAP)/B22_ring_sandwich_fine/summary.json
report: $(LONGEST_FIRST) verification snap-through unfolding studies atlas-figures results/README.md

results/README.md: $(VERIF)/sphere_inflation.png $(VERIF)/stepper.png $(SNAP_FIG) $(UNF_FIG) $(STUDY_FIG) $(ATLAS_FIG) $(UNF)/summary.json $(DEPS_workflows.figures.gallery)
	$(PY) -m workflows.figures.gallery

bench: results/benchmarks/bench.png peer
# issue 10's make-figures target, measured: every step remade (make -B figures, as from a clean
# results/), its wall time and each step's, and how many steps ran at once -> results/benchmarks/figures_wall.json
bench-figures:
	$(MAKE) --no-print-directory -B figures
	$(PY) -m workflows.benchmarks.figures_wall
results/benchmarks/snap_through.json: $(DEPS_workflows.benchmarks.bench)
	$(PY) -m workflows.benchmarks.bench
results/benchmarks/bench.png: results/benchmarks/snap_through.json $(DEPS_workflows.figures.bench)
	$(PY) -m workflows.figures.bench

# --- peers side by side with ours: dolfiny 0.9.0 (pip-installed into the container's
# ~/.cache/softshell/peer at benchmark time, not vendored; PEER_WHEELS=DIR installs offline from
# `pip download`ed wheels) and PETSc's own SNESNEWTONAL
PEER := results/benchmarks
peer: $(PEER)/peer_front.png $(PEER)/peer_unfolding.png
$(PEER)/peers/summary.json: $(DEPS_workflows.benchmarks.peer_benchmark)
	$(PY) -m workflows.benchmarks.peer_benchmark --install-only $(if $(PEER_WHEELS),--wheels $(PEER_WHEELS))
	$(PY) -m workflows.benchmarks.peer_benchmark --quiet
$(PEER)/peer_front.png: $(PEER)/peers/summary.json $(DEPS_workflows.figures.peer_front)
	$(PY) -m workflows.figures.peer_front
$(PEER)/peer_unfolding.png: $(PEER)/peers/summary.json $(DEPS_workflows.figures.peer_unfolding)
	$(PY) -m workflows.figures.peer_unfolding

# the examples a user would start from, run as they are (each must finish without error)
examples:
	@echo "== examples/new_energy_b22.py"; $(RUN) python3 examples/new_energy_b22.py
	@echo "== examples/bulge.py (a new scene)"; $(RUN) python3 -m examples.bulge --out runs/examples/bulge --quiet
	@echo "== examples/my_dome.toml (a dome from a parameter file)"; $(RUN) python3 -m workflows.snap_through --params examples/my_dome.toml --out runs/examples/my_dome --no-fields --quiet

clean:
	rm -rf .pytest_cache .hypothesis
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
	find results \( -name fields -o -name '*.bp' \) -type d -prune -exec rm -rf {} + 2>/dev/null || true
