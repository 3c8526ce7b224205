#!/usr/bin/env bash
# The whole test suite: the Rust tests, then the Python package built into a
# local virtualenv (.venv) and its pytest suite. Everything it needs is
# installed here, from crates.io and PyPI.
set -euo pipefail
cd "$(dirname "$0")"

cargo test --workspace

if [ ! -x .venv/bin/python ]; then
    python3 -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -r requirements-test.txt
# The extension module, built in the same (dev) profile as the Rust tests so the
# compiled rwiv-core is shared; rwiv-core and its dependencies are optimised there.
VIRTUAL_ENV="$PWD/.venv" PATH="$PWD/.venv/bin:$PATH" maturin develop --quiet
.venv/bin/python -m pytest -q tests/python
