"""Does turbulence suppress the galloping, and do the controllers still beat
the damper? (issue 20's study).

At 9, 10 and 11 m/s, the RMS midspan amplitude (last quarter of 600 s, N = 50,
the shipped data) against the along-wind turbulence intensity I_u = 0, 2.5,
5, 10 and 15 % (I_w = I_u / 2), over 8 seeds, for the bare cable, the optimal
viscous damper, the active controller designed at each wind speed and the
active controller fixed at its 9 m/s design. Writes

- docs/data/turbulence_study.csv: the statistics over the seeds, one row per
  (I_u, wind speed, case);
- docs/figures/turbulence_rms.svg: RMS against I_u, one line per case, the
  seeds' spread as a band, one panel per wind speed;
- docs/figures/turbulence_history.svg: the bare cable's midspan response at
  9 m/s in the steady wind and at I_u = 10 % (seed 1).

Run: python examples/turbulence_study.py  (about 2.5 minutes on 2 cores, a release build)
"""

import pathlib
import sys

import numpy as np

import rwiv

ROOT = pathlib.Path(__file__).resolve().parents[1]
SPEEDS = [9.0, 10.0, 11.0]
INTENSITIES = [0.0, 0.025, 0.05, 0.10, 0.15]
SEEDS = 8
CASES = ["none", "passive", "active"]


def study(intensity: float, fixed: bool) -> "object":
    p = rwiv.Params(turbulence={"intensity_u": intensity})
    cases = ["active"] if fixed else CASES
    if fixed:
        p.control.design_wind_speed_mps = 9.0
    if intensity == 0.0:
        r = rwiv.sweep(p, SPEEDS, cases, progress=False)
        df = r.to_pandas()
        out = df[["wind_speed_mps", "case", "rms_midspan_m", "steady_midspan_m", "peak_midspan_m", "status"]].copy()
        out = out.rename(columns={"rms_midspan_m": "rms_mean_m", "steady_midspan_m": "steady_mean_m", "peak_midspan_m": "peak_mean_m"})
        out["rms_spread_m"] = 0.0
        out["steady_spread_m"] = 0.0
        out["seeds"] = 1
        out["ok"] = (df["status"] == "ok").astype(int)
    else:
        r = rwiv.sweep(p, SPEEDS, cases, progress=False, seeds=SEEDS)
        out = r.statistics_frame()
    out["case"] = out["case"].astype(str)
    if fixed:
        out["case"] = "active fixed at 9 m/s"
    out.insert(0, "intensity_u", intensity)
    return out


def main() -> int:
    import pandas as pd

    frames = []
    for i in INTENSITIES:
        for fixed in (False, True):
            frames.append(study(i, fixed))
            print(f"I_u = {i:.3f}{' (fixed design)' if fixed else ''} done", file=sys.stderr)
    table = pd.concat(frames, ignore_index=True)
    (ROOT / "docs/data").mkdir(parents=True, exist_ok=True)
    cols = ["intensity_u", "wind_speed_mps", "case", "seeds", "ok", "rms_mean_m", "rms_spread_m",
            "steady_mean_m", "steady_spread_m", "peak_mean_m", "status"]
    table[cols].to_csv(ROOT / "docs/data/turbulence_study.csv", index=False, float_format="%.5g")

    import matplotlib

    matplotlib.use("svg")
    import matplotlib.pyplot as plt

    plt.rcParams["svg.hashsalt"] = "rwiv"  # reproducible SVG ids
    fig, axes = plt.subplots(1, len(SPEEDS), figsize=(12, 4), sharey=True)
    for ax, u in zip(axes, SPEEDS):
        for case, colour in zip(
            ["none", "passive", "active", "active fixed at 9 m/s"], ["C3", "C0", "C2", "C1"]
        ):
            t = table[(table.wind_speed_mps == u) & (table.case == case)].sort_values("intensity_u")
            x = 100 * t.intensity_u.to_numpy()
            m, s = t.rms_mean_m.to_numpy(), t.rms_spread_m.to_numpy()
            ax.plot(x, m, "o-", color=colour, label=case)
            ax.fill_between(x, m - s, m + s, color=colour, alpha=0.2, lw=0)
        ax.set_title(f"U0 = {u:g} m/s")
        ax.set_xlabel("turbulence intensity I_u [%]")
        ax.set_yscale("log")
        ax.grid(True, which="both", alpha=0.3)
    axes[0].set_ylabel("RMS midspan amplitude [m] (mean over 8 seeds +- spread)")
    axes[-1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(ROOT / "docs/figures/turbulence_rms.svg", metadata={"Date": None})

    steady = rwiv.simulate(rwiv.Params(), 9.0, "none", full=False)
    windy = rwiv.simulate(rwiv.Params(turbulence={"intensity_u": 0.10, "seed": 1}), 9.0, "none", full=False)
    fig, ax = plt.subplots(figsize=(10, 3.5))
    ax.plot(steady.t, steady.midspan, color="0.5", lw=0.6, label="steady wind")
    ax.plot(windy.t, windy.midspan, color="C3", lw=0.6, label="I_u = 10 % (seed 1)")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("midspan u - u_s [m]")
    ax.set_title("bare cable, U0 = 9 m/s")
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    fig.savefig(ROOT / "docs/figures/turbulence_history.svg", metadata={"Date": None})
    print(table[cols].to_string(index=False))
    return 0


if __name__ == "__main__":
    sys.exit(main())
