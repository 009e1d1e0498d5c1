# The entry points a user needs. Each target sets up what it needs first (idempotent).
BUILD_DIR ?= _build
JOBS ?= $(shell nproc)
PY := .venv/bin/python

.PHONY: setup build lint test table4 bench clean

setup:
	@bash build/setup.sh

build: setup
	@cmake -S . -B $(BUILD_DIR) -DCMAKE_BUILD_TYPE=Release >/dev/null
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# C/C++ formatting (.clang-format) and the Python rule set of pyproject.toml [tool.ruff].
lint: setup
	@git ls-files '*.c' '*.cpp' '*.h' '*.hpp' | grep -v /third_party/ | \
	  xargs .venv/bin/clang-format --dry-run -Werror
	@.venv/bin/ruff check -q

test: lint build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)
	@FREEFLOAT_BUILD_DIR=$(abspath $(BUILD_DIR)) $(PY) -m pytest -q -n auto tests/py

table4: build
	@$(PY) -m freefloat table4 --out out/table4

bench: build
	@for b in bench/*.py; do echo "== $$b"; $(PY) $$b || exit 1; done

clean:
	rm -rf $(BUILD_DIR) dist
