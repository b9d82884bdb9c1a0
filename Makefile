# Gunbu — the two commands of the quick start are `make demo` and `make test`.
# Each sets everything up on first use: system packages (apt-get), the .venv, the viewer build.
SHELL := /bin/bash
VENV := .venv
PY := $(VENV)/bin/python
PIP_STAMP := $(VENV)/.stamp-install
VIEWER_SRC := $(shell find viewer/src viewer/index.html viewer/vite.config.ts viewer/package.json -type f 2>/dev/null)
VIEWER_OUT := src/gunbu/viewer_dist/viewer.html

GLTF_VALIDATOR := tools/gltf-validate/node_modules/.package-lock.json

.PHONY: demo test bench bench-long setup sysdeps-demo sysdeps-test sysdeps-bench python viewer validator lint clean

demo: sysdeps-demo python viewer
	@$(VENV)/bin/gunbu demo --out out/demo --force

test: sysdeps-test python viewer validator lint
	$(VENV)/bin/pytest -q
	cd viewer && npm test --silent

bench: sysdeps-bench python viewer validator
	$(PY) bench/run_all.py

# The runs too long for make bench's 15 minutes (10,000 fuzzed inputs, a 20-minute song with 64
# dancers); their sections in docs/BENCHMARKS.md are kept by make bench.
bench-long: sysdeps-bench python viewer validator
	$(PY) bench/run_all.py --long

setup: sysdeps-test python viewer validator

sysdeps-demo:
	@bash scripts/sysdeps.sh demo

sysdeps-test:
	@bash scripts/sysdeps.sh test

sysdeps-bench:
	@bash scripts/sysdeps.sh bench

python: $(PIP_STAMP)

$(PIP_STAMP): pyproject.toml
	@test -x $(PY) || python3 -m venv $(VENV)
	@$(PY) -m pip install -q --upgrade pip
	@$(PY) -m pip install -q -e '.[dev,audio,batch,video]'
	@touch $@

viewer: $(VIEWER_OUT)

# The Khronos glTF validator (npm) that the export tests run on scene.glb.
validator: $(GLTF_VALIDATOR)

$(GLTF_VALIDATOR): tools/gltf-validate/package.json tools/gltf-validate/package-lock.json
	cd tools/gltf-validate && npm ci --no-audit --no-fund --loglevel=error
	@touch $@

viewer/node_modules/.package-lock.json: viewer/package.json viewer/package-lock.json
	cd viewer && npm ci --no-audit --no-fund --loglevel=error
	@touch $@

$(VIEWER_OUT): viewer/node_modules/.package-lock.json $(VIEWER_SRC)
	cd viewer && npm run build --silent

lint: python viewer/node_modules/.package-lock.json
	$(VENV)/bin/ruff check src tests bench
	$(VENV)/bin/ruff format --check src tests bench
	$(VENV)/bin/mypy
	cd viewer && npx tsc --noEmit

clean:
	rm -rf out src/gunbu/viewer_dist viewer/dist
