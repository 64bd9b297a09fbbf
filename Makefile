# The two entry points of the README's Quick start. Each installs what is missing first.
BUILD ?= build
JOBS  ?= $(shell nproc)
OUT   ?= out

.PHONY: demo test bench sanitize fuzz deps build clean format

demo: build
	./$(BUILD)/hemoloop run --out $(OUT) --overwrite
	@echo "results in $(OUT)/: report.html (open in a browser), summary.json, results.h5, probes.csv, heart.csv, beds.csv"

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: deps
	cmake -S . -B $(BUILD) -DHEMOLOOP_BUILD_BENCH=ON
	cmake --build $(BUILD) -j $(JOBS)
	./$(BUILD)/hemoloop_bench
	HEMOLOOP=$(BUILD)/hemoloop bench/whole_body.sh
	HEMOLOOP=$(BUILD)/hemoloop bench/transport_replay.sh
	HEMOLOOP=$(BUILD)/hemoloop bench/metabolism_ogtt.sh
	/usr/bin/python3 bench/random_variants.py --binary $(BUILD)/hemoloop
	HEMOLOOP_REPORT_OPEN_LIMIT_MS=2000 node tests/report/report_browser_test.js --hemoloop $(BUILD)/hemoloop \
	  --chromium "$$(command -v chromium)" --out $(BUILD)/bench-report

# The test suite built with AddressSanitizer and UndefinedBehaviorSanitizer: the tests labelled
# unit and validation (CMakeLists.txt; those labelled slow, the whole-body, ADAN56, browser and
# iteration suites, add minutes, not coverage).
SAN_FLAGS = -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer
sanitize: deps
	cmake -S . -B build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS="$(SAN_FLAGS)" \
	  -DCMAKE_EXE_LINKER_FLAGS="$(SAN_FLAGS)"
	cmake --build build-sanitize -j $(JOBS) --target hemoloop_tests hemoloop
	cd build-sanitize && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest -L 'unit|validation' -j $(JOBS) --output-on-failure

# libFuzzer on the model loader for FUZZ_SECONDS (default 300), corpus seeded from models/.
FUZZ_SECONDS ?= 300
fuzz: deps
	CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHEMOLOOP_FUZZ=ON -DHEMOLOOP_BUILD_TESTS=OFF
	cmake --build build-fuzz -j $(JOBS) --target model_loader_fuzzer
	mkdir -p build-fuzz/corpus && cp models/*.json models/benchmarks/*.json build-fuzz/corpus/
	./build-fuzz/model_loader_fuzzer build-fuzz/corpus -seed=1 -max_total_time=$(FUZZ_SECONDS) -max_len=65536 -timeout=10 \
	  -print_final_stats=1

# Formats the C++ tree as .clang-format says (CI refuses an unformatted tree: scripts/check-format.sh).
format:
	scripts/check-format.sh --fix

deps:
	./scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD)
	cmake --build $(BUILD) -j $(JOBS)

clean:
	rm -rf $(BUILD)
