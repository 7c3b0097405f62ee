# softdrop: set up, run, test. GNU make. A fresh machine needs only python3 (>= 3.11).

PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: venv run test test-all bench figures figures-clean

venv: $(STAMP)

# Reinstall whenever pyproject.toml changes (dependencies, entry points).
$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/pip install -e '.[test]'
	touch $@

# The README's main job: the paper's default scene (a quick first step), then the full paper
# reproduction (= make figures).
run: venv
	$(VENV)/bin/softdrop scene configs/default.toml
	$(VENV)/bin/softdrop scene configs/default.toml --json
	$(MAKE) figures

# the suite on two worker processes, a test file to a worker (its module fixtures built once);
# TEST_WORKERS=0 runs it in one process
TEST_WORKERS ?= 2
test: venv
	$(PY) -m pytest -q -n $(TEST_WORKERS) --dist loadfile

# everything, including tests marked slow (pyproject's addopts deselects them by default)
test-all: venv
	$(PY) -m pytest -q -m '' -n $(TEST_WORKERS) --dist loadfile

bench: venv
	$(PY) -m softdrop_cli.bench

# ---------------------------------------------------------------------------------------------
# figures: every figure of the paper and the reproduction report, from the shipped configs,
# through HDF5 (out/), in one command. A rerun is cheap: sweeps --resume from their journals
# (points recorded as failed are retried: --retry-failed). Results are discarded when the
# solver's sources change (stamp below).
# ---------------------------------------------------------------------------------------------
SOFTDROP    := $(VENV)/bin/softdrop
OUT         := out
FIGDIR      := figures
RIDGES      := $(sort $(wildcard configs/fig_ridge_*.toml))
# grids without [model] energy, swept once per functional (--energy; docs/model.md 7.1)
FUNCTIONAL_GRIDS := $(sort $(wildcard configs/fig_functionals_*.toml))
FUNCTIONALS := paper deformed_arc free_energy
GRIDS       := $(filter-out $(RIDGES) $(FUNCTIONAL_GRIDS),$(sort $(wildcard configs/fig_*.toml)))
SOLVER_SRC  := $(wildcard softdrop_cli/physics/*.py softdrop_cli/numerics/*.py)

# results computed by older solver code are stale: start those sweeps over
$(OUT)/.solver-stamp: $(SOLVER_SRC) | $(STAMP)
	mkdir -p $(OUT)
	rm -f $(OUT)/fig_*.h5 $(OUT)/fig_*.h5.journal $(OUT)/bench.h5
	rm -rf $(STATIC_CACHE)
	touch $@

$(OUT)/bench.h5: $(OUT)/.solver-stamp softdrop_cli/bench.py
	$(PY) -m softdrop_cli.bench --quick --only static --only graded --only velocity --out $@

# every sweep and scene of the reproduction, one make target each; make figures runs them
# FIGURE_JOBS at a time with one worker each (the sweeps' tails and the few-point sweeps
# overlap instead of leaving a core idle; measured: docs/method.md "Costs"). They always run
# (FORCE): --resume makes a rerun cheap and --retry-failed retries points recorded as failed.
# exit 1 = some points failed or not available (recorded, shown as such); 2 = bad input: stop
FIGURE_JOBS ?= 2
# the velocity grids share their resting states (static equilibrium + driving force) through
# STATIC_CACHE: the paper-dissipation grids re-use those of the full-dissipation ones
STATIC_CACHE := $(OUT)/static-cache
SWEEP_ARGS  := --resume --retry-failed --checkpoint-every 30 --workers 1 --static-cache $(STATIC_CACHE)
GRID_H5     := $(patsubst configs/%.toml,$(OUT)/%.h5,$(GRIDS))
RIDGE_H5    := $(patsubst configs/%.toml,$(OUT)/%.h5,$(RIDGES))
FUNCTIONAL_H5 := $(foreach e,$(FUNCTIONALS),$(patsubst configs/%.toml,$(OUT)/%_$(e).h5,$(FUNCTIONAL_GRIDS)))

.PHONY: FORCE figure-results
FORCE:

$(GRID_H5): $(OUT)/%.h5: configs/%.toml FORCE | $(OUT)/.solver-stamp
	@rc=0; $(SOFTDROP) sweep $< --out $@ $(SWEEP_ARGS) || rc=$$?; [ $$rc -le 1 ]

$(RIDGE_H5): $(OUT)/%.h5: configs/%.toml FORCE | $(OUT)/.solver-stamp
	@rc=0; $(SOFTDROP) scene $< --out $@ --force > /dev/null || rc=$$?; [ $$rc -le 1 ]

# the functional is the file name's last part: out/fig_functionals_<grid>_<functional>.h5
define functional_rule
$(patsubst configs/%.toml,$(OUT)/%_$(1).h5,$(FUNCTIONAL_GRIDS)): $(OUT)/%_$(1).h5: configs/%.toml FORCE | $(OUT)/.solver-stamp
	@rc=0; $$(SOFTDROP) sweep $$< --energy $(1) --out $$@ $$(SWEEP_ARGS) || rc=$$$$?; [ $$$$rc -le 1 ]
endef
$(foreach e,$(FUNCTIONALS),$(eval $(call functional_rule,$(e))))

# longest first (make -j starts prerequisites in this order): the velocity, threshold and
# asymmetry grids, then the rest
# (the paper-dissipation velocity grids after the others: make -j defers a target whose
# order-only prerequisite still runs to the very end of the list)
PAPER_VELOCITY_H5 := $(filter $(OUT)/fig_velplots_%_paper.h5,$(GRID_H5))
LONG_H5 := $(filter-out $(PAPER_VELOCITY_H5),$(foreach k,velplots threshold dalpha,$(filter $(OUT)/fig_$(k)%,$(GRID_H5)))) $(PAPER_VELOCITY_H5)
# a paper-dissipation velocity grid after its full-dissipation twin: same resting states, read
# from STATIC_CACHE instead of solved again (its moving solves remain)
$(OUT)/fig_velplots_stiffness_paper.h5: | $(OUT)/fig_velplots_stiffness.h5
$(OUT)/fig_velplots_surface_energy_paper.h5: | $(OUT)/fig_velplots_surface_energy.h5
# the benchmarks (one core, ~1 min) run in the same pool, after the longest sweeps have started
figure-results: $(LONG_H5) $(OUT)/bench.h5 $(filter-out $(LONG_H5),$(GRID_H5)) $(FUNCTIONAL_H5) $(RIDGE_H5)

figures: venv $(OUT)/.solver-stamp
	mkdir -p $(FIGDIR)
	$(MAKE) -j$(FIGURE_JOBS) --output-sync=target --no-print-directory figure-drawings
	$(SOFTDROP) report $(OUT)/fig_*.h5 $(OUT)/bench.h5 --out $(FIGDIR)/REPORT.md

# the drawings, in the same pool as the sweeps (each reads the HDF5 files only): the ridge and
# the work-precision figures read only the ridge scenes and the benchmark file, so they start
# as soon as those are written, while the last sweeps still run; the others after every result.
# The report, which links the figures it finds, after them all
DRAWINGS := dalpha velplots ridge work_precision
.PHONY: figure-drawings $(addprefix draw-,$(DRAWINGS)) draw-deformed_arc
# longest first: the drawings after every result are the run's tail (deformed_arc 4.6 s, dalpha
# 3.8 s, velplots 3.3 s, work_precision 3.4 s, ridge 2.6 s measured)
figure-drawings: draw-deformed_arc draw-dalpha draw-work_precision draw-velplots draw-ridge
draw-dalpha draw-velplots: draw-%: figure-results
	$(SOFTDROP) figures $(OUT)/fig_*.h5 $(OUT)/bench.h5 --only $* --out $(FIGDIR)
draw-ridge: $(RIDGE_H5)
	$(SOFTDROP) figures $(RIDGE_H5) --only ridge --out $(FIGDIR)
draw-work_precision: $(OUT)/bench.h5
	$(SOFTDROP) figures $(OUT)/bench.h5 --only work_precision --out $(FIGDIR)
draw-deformed_arc: figure-results
	$(SOFTDROP) figures $(OUT)/fig_*.h5 --energy deformed_arc --only dalpha --only velplots --out $(FIGDIR)

# discard every computed figure result (the next make figures computes everything again)
figures-clean:
	rm -rf $(OUT)/fig_*.h5 $(OUT)/fig_*.h5.journal $(OUT)/bench.h5 $(OUT)/.solver-stamp $(STATIC_CACHE)
