# softshell — every target runs inside the dolfinx Debian container through container/run
# (host dolfinx if it imports, else a cached Debian 13 rootfs, else docker/podman).
#
#   make figures   the whole report: every figure and table under results/ (the main job)
#   make test      the physics test suite, serially and under mpirun -n 2
#   make env       build or check the environment and print its versions
#   make bench     speed benchmarks → results/benchmarks/
#   make lint      pyflakes over the code
#   make clean     remove caches and bulky regenerated fields (keeps committed results)

SHELL := /bin/bash
RUN := container/run
PY := $(RUN) python3
MPIRUN := mpirun -n 2
export OMP_NUM_THREADS ?= 1

CORE := $(wildcard parameters/*.py forms/*.py forms/energies/*.py geometry/*.py solvers/*.py) \
        workflows/output.py workflows/provenance.py workflows/cli.py workflows/closed_forms.py
FIGSTYLE := workflows/figures/style.py

.PHONY: all env test test-serial test-mpi figures verification bench lint clean help
.DELETE_ON_ERROR:

all: figures

help:
	@sed -n '2,12p' Makefile

env:
	@$(PY) -c "import sys, dolfinx, basix, ufl, ffcx, petsc4py, gmsh, pyvista; \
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
	$(PY) -m pyflakes parameters forms geometry solvers workflows tests

# --- verification ---------------------------------------------------------------------------
VERIF := results/verification
verification: $(VERIF)/sphere_inflation.png

$(VERIF)/sphere_inflation/path.csv: $(CORE) workflows/sphere_inflation.py geometry/sphere.py
	$(PY) -m workflows.sphere_inflation

$(VERIF)/sphere_inflation.png: $(VERIF)/sphere_inflation/path.csv workflows/figures/sphere_inflation.py $(FIGSTYLE)
	$(PY) -m workflows.figures.sphere_inflation

# --- the report -----------------------------------------------------------------------------
figures: verification

bench:
	@echo "no benchmarks yet"

clean:
	rm -rf .pytest_cache .hypothesis
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
	find results -name '*.bp' -type d -prune -exec rm -rf {} + 2>/dev/null || true
