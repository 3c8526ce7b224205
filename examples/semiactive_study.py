"""Steady midspan amplitude against wind speed with every case of the
semi-active table (issue 19's figure).

The README's table gives 9 to 11 m/s; this runs the default sweep's speeds,
6 to 14 m/s in steps of 0.5, 600 s, N = 50, the shipped data, for: the bare
cable, the optimal viscous damper (Krenk), the MR damper passive-off,
passive-on, clipped-optimal on the three-sensor LQG design (S3, sigma = 0.1)
and on the paper's modal full-state design, clipped-viscous (negative
stiffness, rivulet-free), the Bingham model passive-on, and the active
controller (modal full state, and LQG on S3). The MR dampers have the
viscous damper's 9 m/s peak force as their capacity (the default). Writes

- docs/data/semiactive_sweep.csv: steady and peak midspan amplitude, peak
  and RMS force and status, one row per (wind speed, case);
- docs/figures/semiactive_steady.svg: the steady amplitude against wind
  speed, one line per case (log scale).

The modal clipped-optimal line at 9 m/s is N = 50's: finer meshes leave
that cycle (docs/semiactive.md, "What it shows").

Run: python examples/semiactive_study.py  (about 2 minutes on 2 cores, a release build;
--plot-only redraws the figure from the CSV)
"""

import pathlib
import sys

import rwiv

ROOT = pathlib.Path(__file__).resolve().parents[1]
SPEEDS = [6.0 + 0.5 * k for k in range(17)]
S3 = [
    {"quantity": "velocity", "position_m": 3.0},
    {"quantity": "displacement", "position_m": 37.5},
    {"quantity": "displacement", "position_m": 75.0},
]


def lqg_s3(p: rwiv.Params) -> rwiv.Params:
    """The three-sensor LQG design of the active-control section."""
    p.control.design = "lqr"
    p.control.feedback = "observer"
    p.control.sensors = S3
    p.control.rivulet_velocity_std = 0.1
    return p


def mr(law: str, model: str = "bouc-wen", lqg: bool = False) -> rwiv.Params:
    p = rwiv.Params()
    p.semiactive.law = law
    p.semiactive.model = model
    return lqg_s3(p) if lqg else p


# (label, params, case); the label is the CSV's `case` and the legend's.
RUNS = [
    ("none", rwiv.Params(), "none"),
    ("optimal viscous damper (Krenk)", rwiv.Params(), "passive"),
    ("MR passive-off", mr("passive-off"), "semiactive"),
    ("MR passive-on", mr("passive-on"), "semiactive"),
    ("MR clipped-optimal, LQG S3", mr("clipped-optimal", lqg=True), "semiactive"),
    ("MR clipped-optimal, modal", mr("clipped-optimal"), "semiactive"),
    ("MR clipped-viscous", mr("clipped-viscous"), "semiactive"),
    ("MR Bingham, passive-on", mr("passive-on", model="bingham"), "semiactive"),
    ("active, modal", rwiv.Params(), "active"),
    ("active, LQG S3", lqg_s3(rwiv.Params()), "active"),
]

STYLE = {
    "none": ("k", "-", "o"),
    "optimal viscous damper (Krenk)": ("C0", "-", "s"),
    "MR passive-off": ("C1", ":", "v"),
    "MR passive-on": ("C1", "-", "^"),
    "MR clipped-optimal, LQG S3": ("C4", "-", "D"),
    "MR clipped-optimal, modal": ("C4", "--", "d"),
    "MR clipped-viscous": ("C3", "-", "P"),
    "MR Bingham, passive-on": ("C5", "-.", "x"),
    "active, modal": ("C2", "--", "*"),
    "active, LQG S3": ("C2", "-", "h"),
}


def main() -> int:
    import pandas as pd

    if "--plot-only" in sys.argv:  # redraw from the CSV written before
        table = pd.read_csv(ROOT / "docs/data/semiactive_sweep.csv")
        return plot(table)
    frames = []
    for label, p, case in RUNS:
        df = rwiv.sweep(p, SPEEDS, [case], progress=False).to_pandas()
        df["case"] = label
        frames.append(df)
        bad = df[df.status != "ok"]
        print(f"{label}: done, {len(bad)} of {len(df)} not ok", file=sys.stderr)
    table = pd.concat(frames, ignore_index=True)
    cols = ["wind_speed_mps", "case", "steady_midspan_m", "peak_midspan_m", "peak_force_n",
            "rms_force_n", "status"]
    (ROOT / "docs/data").mkdir(parents=True, exist_ok=True)
    table[cols].to_csv(ROOT / "docs/data/semiactive_sweep.csv", index=False, float_format="%.5g")
    print(table[cols].to_string(index=False))
    return plot(table)


def plot(table: "object") -> int:
    import matplotlib

    matplotlib.use("svg")
    import matplotlib.pyplot as plt

    plt.rcParams["svg.hashsalt"] = "rwiv"  # reproducible SVG ids
    fig, ax = plt.subplots(figsize=(11, 5.5))
    for label, _, _ in RUNS:
        t = table[table.case == label].sort_values("wind_speed_mps")
        ok = t.status == "ok"
        colour, line, marker = STYLE[label]
        ax.plot(t.wind_speed_mps[ok], t.steady_midspan_m[ok], color=colour, ls=line,
                marker=marker, ms=4, lw=1.2, label=label)
    ax.set_xlabel("mean wind speed U0 [m/s]")
    ax.set_ylabel("steady midspan amplitude [m] (last 25 % of 600 s; below 0.1 mm: decayed)")
    ax.set_yscale("log")
    # Outside the band every case decays from the 5 mm start to 1e-8 m or
    # so: the axes show the band, the CSV every speed.
    ax.set_ylim(1e-4, 2.0)
    ax.set_xlim(8.4, 11.6)
    ax.set_title("Every case, N = 50 (the MR dampers at the viscous damper's 9 m/s peak force, 8.5 kN);\n"
                 "6-8.5 and 11.5-14 m/s: every case decays (docs/data/semiactive_sweep.csv)", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    fig.savefig(ROOT / "docs/figures/semiactive_steady.svg", metadata={"Date": None})
    return 0


if __name__ == "__main__":
    sys.exit(main())
