"""rwiv against a pure numpy/scipy implementation of the same equations.

Times ``rwiv.simulate`` and ``scipy.integrate.solve_ivp`` on the vectorised
numpy RHS of tests/python/numpy_model.py (written from the paper), at N = 20
and 50, 9 m/s, bare cable, two ways: the same method and tolerances (rwiv's
DOPRI5 against scipy's RK45, rtol 1e-6, atol 1e-9), and each at its default
for this case (rwiv: ``solver.method = "auto"``, which takes ROS34PW2 for the
bare cable, at its default rtol 5e-5; scipy: RK45 at the same rtol). Prints
the ratios of wall times and of RHS evaluations. Also times ``rwiv.simulate``
against the ``rwiv simulate`` command for the same case.

    .venv/bin/python benches/python_vs_scipy.py [--duration 100] [--cli target/release/rwiv]

Run it on a release build of the extension (``maturin develop --release``) for
figures comparable with the CLI's.
"""

from __future__ import annotations

import argparse
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.integrate

import rwiv

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests/python"))
from numpy_model import NumpyCableRivulet  # noqa: E402


def best_of(n, f):
    times, out = [], None
    for _ in range(n):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--duration", type=float, default=100.0, help="simulated time [s]")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--cli", default=str(ROOT / "target/release/rwiv"), help="the rwiv binary to compare with")
    args = ap.parse_args()

    for method, rtol in (("dopri5", 1e-6), ("auto", rwiv.Params().solver.rtol)):
        print(
            f"9 m/s, bare cable, {args.duration} s, atol 1e-9; rwiv solver.method = {method!r}, "
            f"scipy RK45; rtol {rtol:g} in both\n"
        )
        print(f"{'N':>4} {'rwiv [s]':>10} {'scipy [s]':>10} {'time ratio':>11} {'rwiv RHS':>10} {'scipy RHS':>10} {'RHS ratio':>10} {'us/RHS rwiv':>12} {'us/RHS scipy':>13}  method")
        for n in (20, 50):
            p = rwiv.Params(
                cable={"elements": n},
                simulation={"duration_s": args.duration},
                solver={"method": method, "rtol": rtol, "atol": 1e-9},
            )
            t_rwiv, sim = best_of(args.repeat, lambda: rwiv.simulate(p, 9.0, full=False))
            ref = NumpyCableRivulet(p, 9.0)
            z0 = ref.initial_state()

            def run_scipy():
                ref.n_rhs = 0
                return scipy.integrate.solve_ivp(ref.rhs, (0.0, args.duration), z0, method="RK45", rtol=rtol, atol=1e-9)

            t_scipy, sol = best_of(1, run_scipy)
            assert sol.success, sol.message
            # Same physics: the final midspan displacements agree to the tolerance level.
            end_rwiv = sim.midspan[-1]
            end_scipy = ref.midspan(sol.y[:, -1])
            amp = np.max(np.abs(sim.midspan))
            print(
                f"{n:>4} {t_rwiv:>10.3f} {t_scipy:>10.2f} {t_scipy / t_rwiv:>10.1f}x {sim.n_rhs:>10} {sol.nfev:>10} "
                f"{sol.nfev / sim.n_rhs:>10.2f} {1e6 * t_rwiv / sim.n_rhs:>12.2f} {1e6 * t_scipy / sol.nfev:>13.1f}  {sim.method}"
                f"   (final midspan {end_rwiv:+.5f} vs {end_scipy:+.5f} m, amplitude {amp:.3f} m)"
            )
        print()

    cli = pathlib.Path(args.cli)
    if cli.exists():
        p = rwiv.Params()
        t_py, _ = best_of(args.repeat, lambda: rwiv.simulate(p, 9.0, full=False))
        with tempfile.TemporaryDirectory() as d:
            cmd = [str(cli), "simulate", "--wind", "9", "--out", str(pathlib.Path(d) / "ts.csv")]
            t_cli, _ = best_of(args.repeat, lambda: subprocess.run(cmd, check=True, capture_output=True))
        print(f"\n600 s, N = 50: rwiv.simulate {t_py:.3f} s, `rwiv simulate` {t_cli:.3f} s (process, CSV included): ratio {t_py / t_cli:.2f}")
    else:
        print(f"\n(no CLI at {cli}: build it with `cargo build --release -p rwiv-cli` for the CLI comparison)")


if __name__ == "__main__":
    main()
