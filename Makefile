# forage: every entry point. `make deps` installs what is missing and is a prerequisite
# of everything else, so a fresh Debian machine needs only `make` and `git`.
PYTHON ?= /usr/bin/python3
BUILD ?= build
JOBS ?= 2
CMAKE_FLAGS ?=

# Debian bookworm packages. libopenblas0-openmp: LibTorch computes through libblas.so.3,
# and the reference BLAS is about six times slower; with the OpenMP variant, torch's
# thread setting governs BLAS too.
DEPS := g++ cmake make git python3 libtorch-dev libcli11-dev libtomlplusplus-dev catch2 \
        libbenchmark-dev libbenchmark-tools libopenblas0-openmp python3-matplotlib \
        python3-numpy python3-pil

.PHONY: deps build test bench clean params-doc reproduce

deps:
	@bash ci/deps.sh $(DEPS)

$(BUILD)/CMakeCache.txt: CMakeLists.txt | deps
	cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS)

build: deps $(BUILD)/CMakeCache.txt
	cmake --build $(BUILD) -j $(JOBS)

test: build
	cd $(BUILD) && ctest --output-on-failure

bench: build
	@mkdir -p results/bench
	$(BUILD)/forage_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true \
	  --benchmark_out=results/bench/bench.json --benchmark_out_format=json

params-doc: build
	$(BUILD)/forage params > docs/params.md

reproduce:
	@echo "make reproduce comes with the reproduce issue; until then: make test, build/forage run suites/quick.toml --out results/quick"
	@exit 1

clean:
	rm -rf $(BUILD)
