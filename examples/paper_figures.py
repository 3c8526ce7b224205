"""Regenerates the paper's Figs. 3a, 3b, 4a and 4b as PNG from the Python API.

    .venv/bin/python examples/paper_figures.py [--out docs/figures] [--duration 600]

Fig. 3a: peak midspan response vs mean wind speed, three cases.
Fig. 3b: open- and closed-loop poles of the first cable mode at 9 m/s.
Fig. 4a/4b: midspan displacement and control force vs time at 9 m/s.
The data are rwiv's calibrated surrogate tables, not the paper's measurements.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rwiv  # noqa: E402

LABELS = {"none": "no control", "passive": "optimal viscous damper", "active": "active modal control"}
COLORS = {"none": "tab:red", "passive": "tab:blue", "active": "tab:green"}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--duration", type=float, default=600.0)
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    p = rwiv.Params()
    p.simulation.duration_s = args.duration

    # Fig. 3a
    speeds = np.arange(6.0, 14.0 + 1e-9, 0.5)
    table = rwiv.sweep(p, speeds)
    fig, ax = plt.subplots(figsize=(7, 4.2))
    for case in rwiv.CASES:
        sel = table["case"] == case
        ax.plot(table["wind_speed_mps"][sel], table["peak_midspan_m"][sel], "o-", color=COLORS[case], label=LABELS[case])
    ax.set_xlabel("mean wind speed $U_0$ [m/s]")
    ax.set_ylabel("peak midspan displacement [m]")
    ax.set_title("Fig. 3a: peak cable response with and without control")
    ax.grid(alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "fig3a_peak_response.png", dpi=120)

    # Fig. 3b
    d = rwiv.design_modal_controller(p, 9.0)
    mode1 = d.controlled[0]
    open_pair = [d.open_loop[j] for j in d.controlled_indices]
    closed_pair = d.closed_loop_at_targets
    fig, ax = plt.subplots(figsize=(6, 4.5))
    ax.plot(np.real(open_pair), np.imag(open_pair), "x", ms=11, mew=2.5, color="tab:red", label="open loop")
    ax.plot(np.real(closed_pair), np.imag(closed_pair), "o", ms=10, mfc="none", mew=2, color="tab:green", label="closed loop (eig of A - b k)")
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_xlabel("real part [1/s]")
    ax.set_ylabel("imaginary part [rad/s]")
    ax.set_title(f"Fig. 3b: poles of cable mode 1 at 9 m/s (zeta {mode1.damping_ratio:+.3f} -> 0.005)")
    ax.grid(alpha=0.3)
    ax.legend(loc="center left")
    fig.tight_layout()
    fig.savefig(out / "fig3b_poles.png", dpi=120)

    # Fig. 4a, 4b
    sims = {case: rwiv.simulate(p, 9.0, control=case, full=False) for case in rwiv.CASES}
    fig, ax = plt.subplots(figsize=(8, 4.2))
    for case in rwiv.CASES:
        ax.plot(sims[case].t, sims[case].midspan, lw=0.5, color=COLORS[case], label=LABELS[case])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("midspan displacement - static [m]")
    ax.set_title("Fig. 4a: cable displacement at midspan, 9 m/s")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "fig4a_displacement.png", dpi=120)
    fig, ax = plt.subplots(figsize=(8, 4.2))
    for case in ("passive", "active"):
        ax.plot(sims[case].t, sims[case].force / 1e3, lw=0.5, color=COLORS[case], label=LABELS[case])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("force on the cable [kN]")
    ax.set_title("Fig. 4b: damper and control force, 9 m/s")
    ax.grid(alpha=0.3)
    ax.legend(loc="upper right")
    fig.tight_layout()
    fig.savefig(out / "fig4b_force.png", dpi=120)
    for case in rwiv.CASES:
        s = sims[case].summary()
        print(f"{case:>8}: steady {s['steady_midspan_m']:.4f} m, peak force {s['peak_force_n']:.0f} N")
    print(f"wrote {out}/fig3a_peak_response.png, fig3b_poles.png, fig4a_displacement.png, fig4b_force.png")


if __name__ == "__main__":
    main()
