#!/usr/bin/env bash
# The whole test suite: the Rust tests, then the Python package built into a
# local virtualenv (.venv) and its pytest suite. Everything it needs is
# installed here, from crates.io and PyPI.
set -euo pipefail
cd "$(dirname "$0")"
# A run of this script is a build from scratch on CI: incremental compilation
# only writes caches there (for cargo test and maturin alike).
export CARGO_INCREMENTAL=0

# Build every test once, then run them in two processes: the three longest
# tests are single-threaded (a convergence study, the accuracy sweep, the
# 1598-state design) and leave a core idle, so they run beside the rest. The
# same workspace-wide selection in both, so nothing is compiled twice.
cargo test --workspace --no-run
LONG=(mode_1_damping_converges_with_n_to_the_exact_string
      the_default_sweep_matches_the_tight_tolerance_reference
      the_design_survives_the_dense_rivulet_cluster_at_400_elements)
long_log=$(mktemp)
cargo test --workspace --test damper_curve --test sweep_accuracy --test modal_control \
    -- --exact "${LONG[@]}" > "$long_log" 2>&1 &
long=$!
skips=()
for t in "${LONG[@]}"; do skips+=(--skip "$t"); done
cargo test --workspace -- "${skips[@]}" || { wait "$long" || true; cat "$long_log"; exit 1; }
wait "$long" || { cat "$long_log"; exit 1; }
grep -E "^test result|^running" "$long_log"
grep -q "3 passed" <(grep -h "^test result" "$long_log" | awk '{s+=$4} END {print s " passed"}') \
    || { echo "the long tests did not all run:"; cat "$long_log"; exit 1; }
rm -f "$long_log"

if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
# --no-compile: byte-compiling every installed package (scipy, pandas, dask,
# matplotlib) costs more than the few modules the tests import.
.venv/bin/python -m pip install --quiet --disable-pip-version-check --no-compile -r requirements-test.txt
# The extension module, built in the same (dev) profile as the Rust tests so the
# compiled rwiv-core is shared; rwiv-core and its dependencies are optimised there.
# It must reuse the rwiv-core the tests compiled: crates/rwiv-py/Cargo.toml pins
# the shared dependencies' features for that. A rebuild means the pins are stale.
built=$(VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" maturin develop 2>&1) || { echo "$built"; exit 1; }
if grep -q "Compiling rwiv-core" <<<"$built"; then
    echo "maturin develop compiled rwiv-core a second time: the feature pins in crates/rwiv-py/Cargo.toml are stale (compare cargo tree -e features for the workspace and for -p rwiv-py)" >&2
    exit 1
fi
.venv/bin/python -m pytest -q tests/python
