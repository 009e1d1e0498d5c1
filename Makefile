# The entry points a user needs. Each target sets up what it needs first (idempotent).
BUILD_DIR ?= _build
JOBS ?= $(shell nproc)
PY := .venv/bin/python

SAN_BUILD_DIR ?= _build-san
N ?= 2000
# Any sanitizer report ends the process with an error (the build has no recovery); leaks are
# reported at exit. fmi_fuzz prints the failing sequence's calls on a report.
SAN_ENV := ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1

.PHONY: setup configure dist build lint test sanitize fuzz fuzz-run san-build table4 bench clean

setup:
	@bash build/setup.sh

configure: setup
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release >/dev/null

# dist/ only: the FMUs (linux64 and win64 binaries) and the SSP archives; no test or benchmark.
dist: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS) --target freefloat_dist

# Everything: dist/, the C++ tests, the fuzzer, the test harnesses and the benchmarks.
build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# C/C++ formatting (.clang-format) and the Python rule set of pyproject.toml [tool.ruff].
lint: setup
	@git ls-files '*.c' '*.cpp' '*.h' '*.hpp' | grep -v /third_party/ | \
	  xargs .venv/bin/clang-format --dry-run -Werror
	@.venv/bin/ruff check -q

test: lint build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)
	@FREEFLOAT_BUILD_DIR=$(abspath $(BUILD_DIR)) $(PY) -m pytest -q -n auto tests/py

# The sanitizer build (ASan + UBSan, no recovery) in $(SAN_BUILD_DIR): every FMU, the C++
# tests and tests/fuzz/fmi_fuzz. Its FMUs stay in $(SAN_BUILD_DIR)/dist.
san-build: setup
	@cmake -S . -B $(SAN_BUILD_DIR) -DCMAKE_BUILD_TYPE=Debug -DFREEFLOAT_SANITIZE=ON \
	  -DFREEFLOAT_WIN64=OFF >/dev/null
	@cmake --build $(SAN_BUILD_DIR) -j $(JOBS)

# The C++ tests under the sanitizers, then N random FMI call sequences per FMU (fuzz).
sanitize: san-build
	@cd $(SAN_BUILD_DIR) && $(SAN_ENV) ctest --output-on-failure -j $(JOBS) -LE fuzz
	@$(MAKE) --no-print-directory fuzz-run N=$(N)

# `make fuzz N=100000`: a longer fuzz pass (sequences per FMU), under the sanitizers.
fuzz: san-build
	@$(MAKE) --no-print-directory fuzz-run N=$(N)

fuzz-run:
	@cd $(SAN_BUILD_DIR) && $(SAN_ENV) FREEFLOAT_FUZZ_SEQUENCES=$(N) \
	  ctest --output-on-failure -j $(JOBS) -L fuzz -V

table4: dist
	@$(PY) -m freefloat table4 --view --out out/table4

bench: build
	@for b in bench/*.py; do echo "== $$b"; FREEFLOAT_BUILD_DIR=$(abspath $(BUILD_DIR)) $(PY) $$b || exit 1; done

clean:
	rm -rf $(BUILD_DIR) $(SAN_BUILD_DIR) dist
