# Vantage: the two commands that do everything on a fresh Debian 12 machine.
#   make demo   install what is missing, build, reconstruct the default object
#   make test   install what is missing, build, run the whole test suite
BUILD_DIR ?= build
JOBS ?= 2
GENERATOR := $(shell command -v ninja >/dev/null 2>&1 && echo "-G Ninja")

.PHONY: all setup configure build viewer demo test bench install clean format

all: build

setup:
	@bash scripts/setup.sh

configure: setup
	@test -f $(BUILD_DIR)/CMakeCache.txt || cmake -S . -B $(BUILD_DIR) $(GENERATOR) -DCMAKE_BUILD_TYPE=Release

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)
	@$(MAKE) --no-print-directory viewer

# The browser viewer (three.js, bundled by vite) that `vantage view` serves.
VIEWER_SOURCES := $(wildcard viewer/src/*) viewer/index.html viewer/package-lock.json viewer/vite.config.js
viewer: viewer/dist/index.html
viewer/dist/index.html: $(VIEWER_SOURCES)
	@cd viewer && { [ -d node_modules ] || npm ci --no-audit --no-fund --loglevel=error; } && npm run --silent build > /dev/null

demo: build
	@bash scripts/demo.sh $(BUILD_DIR)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) --timeout 600

# The planning benchmark (docs/performance.md), then every module's micro-benchmarks.
bench: build
	@$(BUILD_DIR)/apps/vantage/vantage bench --out $(BUILD_DIR)/bench.json
	@for b in $(BUILD_DIR)/bench/*/vantage_bench_*; do \
	  case "$$b" in *vantage_bench_experiment) continue;; esac; \
	  "$$b" --benchmark_min_time=0.2 || exit 1; done

# Installs the libraries, headers, CMake package, data, viewer and Python module (docs/library.md).
PREFIX ?= /usr/local
install: build
	@cmake --install $(BUILD_DIR) --prefix $(PREFIX)

format:
	@clang-format -i $$(git ls-files '*.h' '*.cpp')

clean:
	rm -rf $(BUILD_DIR)
