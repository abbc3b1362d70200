# forage: every entry point. `make deps` installs what is missing and is a prerequisite
# of everything else, so a fresh Debian machine needs only `make` and `git`.
PYTHON ?= /usr/bin/python3
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=

# Debian bookworm packages. libopenblas0-openmp: LibTorch computes through libblas.so.3,
# and the reference BLAS is about six times slower; with the OpenMP variant, torch's
# thread setting governs BLAS too (ci/deps.sh selects it). libopenblas0-pthread is what a
# minimal image gets besides: installed here so that the test of every BLAS variant
# (tests/run/numerics_test.sh) runs on every machine.
DEPS := g++ cmake make git python3 libtorch-dev libcli11-dev libtomlplusplus-dev catch2 \
        libbenchmark-dev libbenchmark-tools nlohmann-json3-dev libssl-dev libopenblas0-openmp libopenblas0-pthread python3-matplotlib \
        python3-numpy python3-pil python3-scipy python3-dev pybind11-dev python3-pytest python3-torch python3-statsmodels

# The paper suites (seeds 0-4 of every cell) and the seeds added for b3, x1 and d2
# (suites/seeds/: seeds 5-9 of the sharing splits, 5-7 of shared-dqn, 5 of the lr 0.01 cells).
PAPER_SUITES := suites/paper/sharing.toml suites/paper/approaches.toml suites/paper/paper-lr.toml \
                suites/seeds/sharing.toml suites/seeds/approaches.toml suites/seeds/paper-lr.toml
# Their names, as the reports' --suites takes them: the name of each file's [suite] table
# (not its file name: suites/seeds/sharing.toml is seeds-sharing).
comma := ,
space := $(subst ,, )
suite_names = $(subst $(space),$(comma),$(strip $(shell sed -s -n '/^\[suite\]/,/^\[/s/^name *= *"\([^"]*\)".*/\1/p' $(1))))
PAPER_SUITE_NAMES := $(call suite_names,$(PAPER_SUITES))
ifneq ($(words $(PAPER_SUITES)),$(words $(subst $(comma),$(space),$(PAPER_SUITE_NAMES))))
$(error PAPER_SUITES: every file needs a [suite] name; found $(PAPER_SUITE_NAMES))
endif

# $(call report,ROOT,PLOTS,CLAIMS,FLAGS,STEPS[,lines]): the report chain on the runs under
# ROOT, `python3 -m forage_report STEP` for each word of STEPS in its order, each with FLAGS:
# figures and pareto draw into the directory PLOTS, claims writes the prefix CLAIMS (.md,
# .csv, and cost.csv beside them). STEP:quiet sends that step's stdout to /dev/null. The
# steps are joined by && (one shell command: the first failure stops it), or with `lines`
# are one recipe line each. (Each step's spaces are held as ^ while the steps are joined.)
define newline


endef
report_step = PYTHONPATH=plots $(PYTHON) -m forage_report $(word 1,$(subst :, ,$(1))) --root $(2) \
  --out $(if $(filter claims claims:quiet,$(1)),$(4),$(3))$(if $(strip $(5)), $(strip $(5)))$(if $(filter %:quiet,$(1)), > /dev/null)
define report
$(subst ^,$(space),$(subst $(space),$(if $(filter lines,$(6)),$(newline),$(space)&&$(space)),$(strip \
  $(foreach s,$(5),$(subst $(space),^,$(call report_step,$(s),$(1),$(2),$(3),$(4)))))))
endef
# The quick suite's report: its comparison split is 4 x 15 (suites/quick.toml).
QUICK_FLAGS := --compare-split 4,15

.PHONY: deps build test ci golden bench bench-communication bench-baseline clean params-doc schema-doc reproduce reproduce-quick plots

deps:
	@bash ci/deps.sh $(DEPS)

# ci/check_build_dir.sh: a BUILD configured from another source tree is refused, not
# rebuilt from that tree's sources.
$(BUILD)/CMakeCache.txt: CMakeLists.txt | deps
	@bash ci/check_build_dir.sh $(BUILD) .
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: deps $(BUILD)/CMakeCache.txt
	@bash ci/check_build_dir.sh $(BUILD) .
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure

# CI regression checks: determinism across --jobs, the golden set (also part of make test).
ci: build
	bash ci/regression.sh $(BUILD)/forage $(PYTHON)

# A single-node Slurm cluster on this machine (Debian's slurmctld, slurmd, munge; needs
# root): forage submit runs the quick suite there, byte-identical to a local run. Not
# part of make test.
.PHONY: test-slurm
test-slurm: build
	bash ci/slurm_test.sh $(BUILD)/forage

# Refresh the golden set (the quick suite's committed record, with its claims)
# deliberately, and say why in the commit.
golden: build
	rm -rf tests/golden/quick.new
	$(BUILD)/forage run suites/quick.toml --out tests/golden/quick.new --jobs $(JOBS)
	$(call report,tests/golden/quick.new,tests/golden/quick.new/plots,tests/golden/quick.new/claims,$(QUICK_FLAGS) --suites quick,claims:quiet)
	rm -rf tests/golden/quick && mv tests/golden/quick.new tests/golden/quick
	@echo "golden set refreshed: say why in the commit message"

# Google Benchmark under --numerics portable (against the committed baseline) and, in
# interleaved rounds, portable against native (results/bench/modes.md).
BENCH_ROUNDS ?= 3
bench: build
	@mkdir -p results/bench
	$(BUILD)/forage_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
	  --benchmark_out=results/bench/bench.json.tmp --benchmark_out_format=json
	mv results/bench/bench.json.tmp results/bench/bench.json
	@if [ -f bench/baseline.json ]; then $(PYTHON) ci/bench_compare.py bench/baseline.json results/bench/bench.json; \
	else echo "no bench/baseline.json yet: make bench-baseline makes this run the baseline"; fi
	@rm -rf results/bench/modes.tmp && mkdir -p results/bench/modes.tmp
	@for r in $$(seq $(BENCH_ROUNDS)); do for m in portable native; do \
	  $(BUILD)/forage_bench --numerics $$m --benchmark_repetitions=2 --benchmark_filter='$(BENCH_MODES_FILTER)' \
	    --benchmark_out=results/bench/modes.tmp/$$m-$$r.json --benchmark_out_format=json > /dev/null || exit 1; \
	done; done
	$(PYTHON) ci/bench_modes.py results/bench/modes.md results/bench/modes.tmp/*.json
	@rm -rf results/bench/modes.tmp
	PYTHONPATH=$(BUILD)/python $(PYTHON) bench/python_env.py $(BUILD)/forage_bench results/bench/python_env.md
BENCH_MODES_FILTER = BM_Forward1$$|BM_ForwardTeamBatched|BM_Update|BM_Share$$|BM_TrainingStep

# The Python example (docs/python.md): independent DQN from Python on the quick world at its
# suite's settings, on 8 worlds at once, then its evaluation worlds; the learning curve and
# the evaluation committed in results/examples/ and plots/out/python_iql.png.
.PHONY: example-iql
# The IQL example on the quick world for the quick record's seeds: each seed's learning
# curve, and its evaluation as an external run under results/examples/iql (forage_env.evaluate).
IQL_SEEDS := 0 1
example-iql: build
	@mkdir -p results/examples
	for seed in $(IQL_SEEDS); do \
	  PYTHONPATH=$(BUILD)/python $(PYTHON) examples/python_iql.py --num-envs 8 --seed $$seed \
	    --out results/examples/python_iql_seed$$seed.csv.tmp --results results/examples/iql && \
	  mv results/examples/python_iql_seed$$seed.csv.tmp results/examples/python_iql_seed$$seed.csv \
	  || exit 1; \
	done
	PYTHONPATH=plots $(PYTHON) -m forage_report python-iql results/examples/python_iql_seed0.csv \
	  plots/out/python_iql.png --eval results/examples/iql/iql-py/seed-0/eval.csv
	$(MAKE) --no-print-directory example-iql-pareto

# The example's external runs beside the quick record in the Pareto figure, from a root of
# links to both (plots/out/example-iql/).
.PHONY: example-iql-pareto
example-iql-pareto:
	rm -rf $(BUILD)/example-iql-root && mkdir -p $(BUILD)/example-iql-root
	ln -s $(CURDIR)/tests/golden/quick $(BUILD)/example-iql-root/quick
	ln -s $(CURDIR)/results/examples/iql $(BUILD)/example-iql-root/iql
	PYTHONPATH=plots $(PYTHON) -m forage_report pareto --root $(BUILD)/example-iql-root \
	  --out plots/out/example-iql $(QUICK_FLAGS) --suites quick > /dev/null

# What the communication study's limits and channel cost, as ratios within one run
# (results/bench/communication.md; docs/communication-plan.md, "Cost").
COMMUNICATION_RATIOS = BM_EnvStepLimits/sensor_noise_0_1=BM_EnvStep BM_EnvStepLimits/actuator_failure_0_2=BM_EnvStep \
	BM_ShareChannel/fp16=BM_Share BM_ShareChannel/int8=BM_Share BM_ShareChannel/top_0_01=BM_Share
bench-communication: build
	@mkdir -p results/bench
	$(BUILD)/forage_bench --benchmark_filter='BM_EnvStep|BM_Share' --benchmark_repetitions=5 \
	  --benchmark_enable_random_interleaving=true --benchmark_report_aggregates_only=true \
	  --benchmark_out=results/bench/communication.json.tmp --benchmark_out_format=json > /dev/null
	mv results/bench/communication.json.tmp results/bench/communication.json
	$(PYTHON) ci/bench_ratios.py results/bench/communication.json $(COMMUNICATION_RATIOS) > results/bench/communication.md.tmp
	mv results/bench/communication.md.tmp results/bench/communication.md
	@cat results/bench/communication.md

# Make the last `make bench` the committed baseline (say in the commit on what machine).
bench-baseline:
	cp results/bench/bench.json bench/baseline.json

# The cost model's calibration (docs/reproducing.md): per CPU model and approach, the
# record's measured training and evaluation time over the model's floor, written to
# bench/calibration.json (forage list and forage run read it) with its check against
# every suite, the study's suites held out, in results/bench/estimates.md.
CALIBRATION_SUITES = $(filter-out %/plan.toml %/tuned.toml,$(wildcard suites/*.toml suites/*/*.toml))
CALIBRATION_HOLDOUT := tuning,confirmatory-timing,confirmatory-sharing,confirmatory-approaches
CALIBRATION_HOLDOUT := $(CALIBRATION_HOLDOUT),confirmatory-tuned,communication-channel
CALIBRATION_HOLDOUT := $(CALIBRATION_HOLDOUT),communication-limits,communication-sparse
.PHONY: calibrate
calibrate: build
	$(BUILD)/forage list --csv --no-probe $(CALIBRATION_SUITES) > $(BUILD)/calibration-floors.csv
	PYTHONPATH=plots $(PYTHON) -m forage_report calibrate --root results \
	  --estimates $(BUILD)/calibration-floors.csv --holdout $(CALIBRATION_HOLDOUT) \
	  --json bench/calibration.json --out results/bench/estimates > /dev/null
	@tail -n +1 results/bench/estimates.md | grep -E "held out|fitted" | head -n 40

params-doc: build
	$(BUILD)/forage params > docs/params.md

# docs/results-format.md and plots/schema.json are `forage schema`: rewrite them when the
# run directory's format changes (the schema_doc test compares).
schema-doc: build
	$(BUILD)/forage schema --markdown > docs/results-format.md
	$(BUILD)/forage schema --json > plots/schema.json

# $(call write_estimates,ROOT,SUITES): the per-run floor of `forage list --csv`, for
# $(call compute_report,ROOT) (ROOT/compute.md), which make plots draws when it exists.
write_estimates = @mkdir -p $(1) && $(BUILD)/forage list --csv --no-probe $(2) > $(1)/.estimates.csv.tmp && \
	mv $(1)/.estimates.csv.tmp $(1)/estimates.csv
compute_report = @if [ -f $(1)/estimates.csv ]; then PYTHONPATH=plots $(PYTHON) -m forage_report compute-floor --root $(1) \
	--estimates $(1)/estimates.csv --out $(1)/compute | tail -n 4; fi

# `make reproduce` trains every paper run afresh into OUT (not results/, the published
# record), draws the figures and the claims report there, and verifies OUT against the
# record (forage verify: exit 1 when a run or a claim differs). Resumable: complete runs
# in OUT are skipped, so after an interruption type it again. SEEDS=0 (or 0,1): only those
# seeds of every cell. NUMERICS=native: this CPU's fastest kernels (verified statistically).
OUT ?= out/reproduce
SEEDS ?=
NUMERICS ?= portable
RUN_FLAGS = --jobs $(JOBS) --numerics $(NUMERICS) $(if $(SEEDS),--seeds $(SEEDS))
reproduce: build
	@echo "== make reproduce into $(OUT) ($(NUMERICS) numerics$(if $(SEEDS), seeds $(SEEDS))): $$($(BUILD)/forage list $(PAPER_SUITES) --jobs $(JOBS) $(if $(SEEDS),--seeds $(SEEDS)) | tail -n 1)"
	$(call write_estimates,$(OUT),$(PAPER_SUITES))
	@start=$$(date +%s); \
	$(BUILD)/forage run $(PAPER_SUITES) --root $(OUT) $(RUN_FLAGS) && \
	$(call report,$(OUT),$(OUT)/plots,$(OUT)/claims,--suites $(PAPER_SUITE_NAMES),figures pareto:quiet claims:quiet) && \
	echo "== make reproduce: trained and drawn in $$(( ($$(date +%s) - start) / 60 )) min (runs already complete in $(OUT) were skipped)"
	$(call compute_report,$(OUT))
	$(BUILD)/forage verify results $(OUT)

# The same pipeline on the quick suite, verified against its committed record
# (tests/golden/quick, which make test checks too), in about two minutes (150 CPU s of training). The figures take
# every run in QUICK_OUT; claims, whose default suites are the pilot's, is told the suite.
QUICK_OUT = $(if $(filter command line,$(origin OUT)),$(OUT),out/reproduce-quick)
reproduce-quick: build
	@echo "== make reproduce-quick into $(QUICK_OUT): $$($(BUILD)/forage list suites/quick.toml --jobs $(JOBS) | tail -n 1)"
	@start=$$(date +%s); \
	$(BUILD)/forage run suites/quick.toml --out $(QUICK_OUT) $(RUN_FLAGS) && \
	$(call report,$(QUICK_OUT),$(QUICK_OUT)/plots,$(QUICK_OUT)/claims,$(QUICK_FLAGS),figures:quiet) && \
	$(call report,$(QUICK_OUT),$(QUICK_OUT)/plots,$(QUICK_OUT)/claims,$(QUICK_FLAGS) --suites quick,claims:quiet) && \
	echo "== make reproduce-quick: trained and drawn in $$(( $$(date +%s) - start )) s" && \
	$(BUILD)/forage verify tests/golden/quick $(QUICK_OUT)

# Figures and the claims report from existing results: about 40 s.
# Only the paper suites' own runs: an identical run of another suite in the same root (the
# sensitivity suite's default cell) has the same results but its own timing.
plots: deps
	$(call report,results,plots/out,results/claims,--suites $(PAPER_SUITE_NAMES),figures claims pareto,lines)
	$(call compute_report,results)
	$(COMMUNICATION_REPORT)


clean:
	rm -rf $(BUILD)

# Where roles emerge (docs/roles-and-sensitivity.md): the reward weights we x wa over
# {0, 0.5, 1, 2}^2 and the mutation sigma over 0.01-0.3 (two suite files: the sweeps of one
# file multiply), sharing 10 x 40, 3 seeds; over an hour of training (the estimate is
# printed first). Resumable.
# Then the role index of every run (results/roles_index.csv) and the figures.
SENS_SUITES := suites/sensitivity.toml suites/sensitivity-sigma.toml
.PHONY: sensitivity replay-demo
sensitivity: build
	@echo "== make sensitivity: $$($(BUILD)/forage list $(SENS_SUITES) --jobs 2 | tail -n 1)"
	@start=$$(date +%s); \
	$(BUILD)/forage run $(SENS_SUITES) --root results --jobs 2 && \
	PYTHONPATH=plots $(PYTHON) -m forage_report roles --root results --out results/roles_index.csv && \
	PYTHONPATH=plots $(PYTHON) -m forage_report sensitivity --root results --out plots/out/sensitivity --seeds 0,1,2 && \
	echo "== make sensitivity took $$(( ($$(date +%s) - start) / 60 )) min"

# The readings audit (docs/readings.md): every reading of an open point of the paper that
# could change a claim, run (resumable; the SPEC and Adam cells are copies of the paper
# suites' runs) and reported per claim in results/readings.md and plots/out/readings.png.
# forage run copies a run only from a complete one of the suites it is given, so the
# paper suites the copies come from are named first (their complete runs are skipped).
READINGS_SUITES := suites/readings/sharing.toml suites/readings/optimizer.toml
READINGS_SOURCES := suites/paper/sharing.toml suites/paper/paper-lr.toml
.PHONY: readings
readings: build
	@echo "== make readings: $$($(BUILD)/forage list $(READINGS_SUITES) --jobs $(JOBS) | tail -n 1)"
	$(BUILD)/forage run $(READINGS_SOURCES) $(READINGS_SUITES) --root results --jobs $(JOBS)
	PYTHONPATH=plots $(PYTHON) -m forage_report readings --root results --out results/readings --figure plots/out

# The pilot's added seeds (suites/seeds/): the seeds b3, x1 and d2 need by the spread of
# the paper suites' 0-4 (10 or fewer per cell), added to those (resumable). They are part
# of PAPER_SUITES, so make plots pools them and make reproduce reruns them; make seeds
# runs them alone into results/.
SEED_SUITES := suites/seeds/sharing.toml suites/seeds/approaches.toml suites/seeds/paper-lr.toml
.PHONY: seeds
seeds: build
	@echo "== make seeds: $$($(BUILD)/forage list $(SEED_SUITES) --jobs $(JOBS) | tail -n 1)"
	$(BUILD)/forage run $(SEED_SUITES) --root results --jobs $(JOBS)

# The training budget (docs/paper-results.md): the four approaches at 400, 800 and 1,600
# training episodes, 3 seeds (resumable; the 400-episode cells are copies of the approaches
# suite's runs, named first so that they can be copied), then wins against the budget.
BUDGET_SOURCES := suites/paper/approaches.toml
.PHONY: budget
budget: build
	@echo "== make budget: $$($(BUILD)/forage list suites/budget.toml --jobs $(JOBS) | tail -n 1)"
	$(BUILD)/forage run $(BUDGET_SOURCES) suites/budget.toml --root results --jobs $(JOBS)
	PYTHONPATH=plots $(PYTHON) -m forage_report budget --root results --out results/budget --figure plots/out

# One episode of scripted (greedy) teams on the quick world, traced and replayed: a GIF
# and a PNG of the trajectories under plots/out/replay-demo/. Seconds.
replay-demo: build
	$(BUILD)/forage simulate suites/quick.toml --episodes 1 --seed 0 --trace plots/out/replay-demo/trace
	PYTHONPATH=plots $(PYTHON) -m forage_report replay plots/out/replay-demo/trace --episode 0 --out plots/out/replay-demo/replay-ep0

# The trained team of the README's replay, with its networks (run.save_models, about 8 MB),
# so that forage eval and forage_env.load_team play it again without training: one run.
.PHONY: replay-team
replay-team: build
	$(BUILD)/forage run suites/replay.toml --root results --jobs 1
	PYTHONPATH=plots $(PYTHON) -m forage_report replay results/replay/default/seed-0 --episode 0 --out plots/out/replay-trained/replay-ep0

# Per-timestep timing (Fig. 6 in one run, one approach at a time) and the scaling study.
.PHONY: timing scaling
timing: build
	$(BUILD)/forage run suites/timing.toml --root results --jobs 1
	PYTHONPATH=plots $(PYTHON) -m forage_report timing --root results/timing --out plots/out/timing

scaling: build
	@echo "== make scaling: $$($(BUILD)/forage list suites/scaling.toml --jobs 1 | tail -n 1)"
	$(BUILD)/forage run suites/scaling.toml --root results --jobs 1
	PYTHONPATH=plots $(PYTHON) -m forage_report timing scaling --root results/scaling --out plots/out/scaling

# The torch-free and LibTorch tests, the CLI and resume shell tests under AddressSanitizer
# and UndefinedBehaviorSanitizer, in their own build directory (build-sanitize). Prints
# its build and run times and "N passed, M failed". SANITIZE_JOBS=1: each LibTorch
# translation unit takes about 1 GB to compile.
SANITIZE_JOBS ?= 1
FUZZ_SECONDS ?= 60
.PHONY: test-sanitize fuzz
test-sanitize: deps
	SANITIZE_JOBS=$(SANITIZE_JOBS) bash ci/sanitize.sh build-sanitize

# libFuzzer on the suite loader (clang-14; Debian's libclang-rt-14-dev) for FUZZ_SECONDS,
# on a corpus under build-fuzz/ seeded from suites/, tests/data/ and tests/fuzz/corpus/.
# Prints executions, exec/s, corpus size and what it found (build-fuzz/findings/).
fuzz: deps
	@bash ci/deps.sh clang-14 libclang-rt-14-dev
	bash ci/fuzz.sh $(FUZZ_SECONDS)

# The confirmatory study (docs/confirmatory-plan.md): tuning, then the plan's seeds of every
# primary cell, then the tuned cells, each stage from the plan's own commit (ci/study.sh
# builds it in a worktree under BUILD), then the claims report and the study's figures
# (plots/out/confirmatory/). Resumable; the estimate is printed first.
# `make confirmatory-timing` runs the timing rounds alone, on a quiet machine.
.PHONY: confirmatory confirmatory-timing
confirmatory: deps
	bash ci/study.sh $(BUILD) $(JOBS) estimate
	bash ci/study.sh $(BUILD) $(JOBS) tuning
	PYTHONPATH=plots $(PYTHON) -m forage_report tuning --root results --out results/tuning.md
	bash ci/study.sh $(BUILD) $(JOBS) primary
	bash ci/study.sh $(BUILD) $(JOBS) tuned
	PYTHONPATH=plots $(PYTHON) -m forage_report claims --root results --out results/claims
	PYTHONPATH=plots $(PYTHON) -m forage_report figures --root results --out plots/out/confirmatory --confirmatory suites/confirmatory/plan.toml

confirmatory-timing: deps
	bash ci/study.sh $(BUILD) 1 timing

# The communication study (docs/communication-plan.md, exploratory): after the confirmatory
# study. channel.toml first and alone, so that the perfect cell's runs exist before the
# other suites copy them; then the report and the figures. Resumable; the estimate is
# printed first.
.PHONY: communication communication-report
# yes: the study stopped short by whole suites (docs/communication-plan.md), a decision to
# commit here with the report it changes, so that make plots keeps reading it so.
COMMUNICATION_STOPPED ?=
COMMUNICATION_REPORT = PYTHONPATH=plots $(PYTHON) -m forage_report communication --root results \
	--out results/communication --figures plots/out/communication $(if $(COMMUNICATION_STOPPED),--stopped)
# The one commit every run of the study is built from (ci/communication.sh, in a worktree
# under BUILD): the full hash of a clean commit at or after the plan's, set here and
# committed when the study starts, so that it resumes at that commit whatever main holds later.
COMMUNICATION_COMMIT ?= dd03858d79999f1b049d2b674551e5e764cface6
communication: deps
	bash ci/communication.sh $(BUILD) $(JOBS) "$(COMMUNICATION_COMMIT)"
	$(MAKE) communication-report

communication-report: deps
	$(COMMUNICATION_REPORT)
