# The two entry points of the README's Quick start. Each installs what is missing first.
BUILD ?= build
JOBS  ?= $(shell nproc)
OUT   ?= out

.PHONY: demo test bench deps build clean

demo: build
	./$(BUILD)/hemoloop run --out $(OUT)
	@echo "results: $(OUT)/ (summary.json, probes.csv)"

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

bench: deps
	cmake -S . -B $(BUILD) -DHEMOLOOP_BUILD_BENCH=ON
	cmake --build $(BUILD) -j $(JOBS)
	./$(BUILD)/hemoloop_bench
	HEMOLOOP=$(BUILD)/hemoloop bench/whole_body.sh

deps:
	./scripts/install-deps.sh

build: deps
	cmake -S . -B $(BUILD)
	cmake --build $(BUILD) -j $(JOBS)

clean:
	rm -rf $(BUILD)
