#!/usr/bin/env bash
# The whole test suite: the Rust tests, then the Python package built into a
# local virtualenv (.venv) and its pytest suite. Everything it needs is
# installed here, from crates.io and PyPI. Each phase's wall time is printed
# at the end (the suite's time breakdown).
set -euo pipefail
cd "$(dirname "$0")"
# A run of this script is a build from scratch on CI: incremental compilation
# only writes caches there (for cargo test and maturin alike).
export CARGO_INCREMENTAL=0
start=$SECONDS
phases=()
phase() { phases+=("$(printf '%-34s %4d s' "$1" $((SECONDS - $2)))"); }
logs=$(mktemp -d)

# The Python packages download (network, not CPU) while Rust compiles.
# --no-compile: byte-compiling every installed package (scipy, pandas, dask,
# matplotlib) costs more than the few modules the tests import.
(
    t=$SECONDS
    [ -x .venv/bin/python ] || python3 -m venv .venv
    .venv/bin/python -m pip install --quiet --disable-pip-version-check --no-compile -r requirements-test.txt
    echo "$((SECONDS - t))" > "$logs/pip_s"
) > "$logs/pip" 2>&1 &
pip=$!
long=""
# A failure or Ctrl-C stops the background jobs too (a job started with & in
# a script ignores SIGINT).
trap 'kill $pip $long 2>/dev/null || true' EXIT

t=$SECONDS
cargo test --workspace --no-run
phase "cargo test --no-run (build)" "$t"

# Build every test once, then run them in two processes: the three longest
# tests are single-threaded (a convergence study, the accuracy sweep, the
# 1598-state design) and leave a core idle, so they run beside the rest. The
# same workspace-wide selection in both, so nothing is compiled twice.
t=$SECONDS
LONG=(damper_curve::mode_1_damping_converges_with_n_to_the_exact_string
      sweep_accuracy::the_default_sweep_matches_the_tight_tolerance_reference
      modal_control::the_design_survives_the_dense_rivulet_cluster_at_400_elements)
long_log="$logs/long"
cargo test --workspace --test suite -- --exact "${LONG[@]}" > "$long_log" 2>&1 &
long=$!
skips=()
for t_ in "${LONG[@]}"; do skips+=(--skip "$t_"); done
cargo test --workspace -- "${skips[@]}" || { wait "$long" || true; cat "$long_log"; exit 1; }
wait "$long" || { cat "$long_log"; exit 1; }
grep -E "^test result|^running" "$long_log"
grep -q "3 passed" <(grep -h "^test result" "$long_log" | awk '{s+=$4} END {print s " passed"}') \
    || { echo "the long tests did not all run:"; cat "$long_log"; exit 1; }
phase "cargo test (run)" "$t"

wait "$pip" || { cat "$logs/pip"; exit 1; }
phases+=("$(printf '%-34s %4d s' "venv + pip (beside the build)" "$(cat "$logs/pip_s")")")

# The extension module, built in the same (dev) profile as the Rust tests so the
# compiled rwiv-core is shared; rwiv-core and its dependencies are optimised there.
# It must reuse the rwiv-core the tests compiled: crates/rwiv-py/Cargo.toml pins
# the shared dependencies' features for that. A rebuild means the pins are stale.
t=$SECONDS
built=$(VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" maturin develop 2>&1) || { echo "$built"; exit 1; }
if grep -q "Compiling rwiv-core" <<<"$built"; then
    echo "maturin develop compiled rwiv-core a second time: the feature pins in crates/rwiv-py/Cargo.toml are stale (compare cargo tree -e features for the workspace and for -p rwiv-py)" >&2
    exit 1
fi
phase "maturin develop" "$t"

t=$SECONDS
# Bytecode is written (into .venv and __pycache__, both ignored by git): the
# tests start Python processes (Dask workers, Ctrl-C checks), and without it
# each one compiled scipy, pandas and dask again (7 s, against 2 s).
env -u PYTHONDONTWRITEBYTECODE .venv/bin/python -m pytest -q tests/python
phase "pytest" "$t"
rm -rf "$logs"

echo "time breakdown:"
printf '  %s\n' "${phases[@]}"
printf '  %-34s %4d s\n' "total" $((SECONDS - start))
