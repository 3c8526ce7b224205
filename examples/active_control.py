"""Active control a real cable could run, against the optimal damper: the
steady midspan amplitude over 6-14 m/s for the bare cable, Krenk's damper, the
paper's modal full-state controller, an observer-based LQR on three sensors
(redesigned at every wind speed), the same with its gain fixed at 9 m/s, and
the observer-based LQR on the full model at sigma = 0.1 rad/s. Prints the table and writes the figure.

    .venv/bin/python examples/active_control.py [--out docs/figures] [--duration 600]

The observer-based controllers: LQR and a Kalman filter designed on the cable
model without the rivulet (control.model = "cable"), so that neither trusts the
amplitude-dependent rivulet damping (bounded in every case tried); and on the
full model linearised at the rivulet sigma of the controlled response (0.1
rad/s: the best, and fragile). Sensors: the actuator's own velocity at 3 m and
displacements at L/4 and L/2 (the quarter point sees mode 2, which has a node
at midspan). The tables are rwiv's calibrated surrogates.
"""

import argparse
import pathlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import rwiv  # noqa: E402

SENSORS = [
    {"quantity": "velocity", "position_m": 3.0},
    {"quantity": "displacement", "position_m": 37.5},
    {"quantity": "displacement", "position_m": 75.0},
]


def observer_lqr(
    p: rwiv.Params, fixed_at: float | None = None, model: str = "cable", sigma: float = 0.01
) -> rwiv.Params:
    q = p.copy()
    q.control.design = "lqr"
    q.control.model = model
    q.control.rivulet_velocity_std = sigma
    q.control.feedback = "observer"
    q.control.sensors = SENSORS
    q.control.design_wind_speed_mps = fixed_at
    return q


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="docs/figures")
    ap.add_argument("--duration", type=float, default=600.0)
    args = ap.parse_args()
    out = pathlib.Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    p = rwiv.Params()
    p.simulation.duration_s = args.duration
    speeds = np.arange(6.0, 14.0 + 1e-9, 0.5)

    base = rwiv.sweep(p, speeds, ["none", "passive", "active"])
    curves = {}
    for case, label in [
        ("none", "no control"),
        ("passive", "optimal viscous damper (Krenk)"),
        ("active", "modal, full state (paper)"),
    ]:
        rows = base.case == case
        curves[label] = (
            base.wind_speed_mps[rows],
            base.steady_midspan_m[rows],
            base.status[rows],
            base.settled[rows],
        )
    for label, q in [
        ("LQR + Kalman observer, cable model, 3 sensors", observer_lqr(p)),
        ("the same, gain fixed at 9 m/s", observer_lqr(p, 9.0)),
        ("LQR + observer, full model at sigma 0.1", observer_lqr(p, model="full", sigma=0.1)),
    ]:
        r = rwiv.sweep(q, speeds, ["active"])
        curves[label] = (r.wind_speed_mps, r.steady_midspan_m, r.status, r.settled)

    print("steady midspan amplitude [m] (last 25 % of the record; * not settled)")
    print("U0 m/s " + " | ".join(curves))
    for k, u in enumerate(speeds):
        print(f"{u:6.1f} " + " | ".join((f"{c[1][k]:.4f}" + ("" if c[3][k] else "*")) if c[2][k] == "ok" else c[2][k][:20] for c in curves.values()))

    fig, ax = plt.subplots(figsize=(8, 5.8))
    styles = ["-o", "-s", "-^", "-D", "--D", "-v"]
    floor = 1e-4
    for (label, (u, a, status, settled)), style in zip(curves.items(), styles):
        ok = status == "ok"
        (line,) = ax.semilogy(u[ok], np.maximum(a[ok], floor), style, ms=4, label=label)
        # Hollow markers: the response had not settled within the record.
        open_ = ok & ~settled
        ax.semilogy(u[open_], np.maximum(a[open_], floor), style[-1], ms=9, mfc="white", color=line.get_color())
    ax.set_ylim(floor * 0.7, 2.0)
    ax.text(6.05, floor * 1.15, "amplitudes below 0.1 mm drawn at 0.1 mm; large hollow marker: not settled", fontsize=7)
    ax.set_xlabel("mean wind speed U0 [m/s]")
    ax.set_ylabel("steady midspan amplitude [m]")
    ax.set_title(f"Active control against the optimal damper (N = {p.cable.elements}, {args.duration:g} s)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    fig.tight_layout()
    path = out / "active_control.png"
    fig.savefig(path, dpi=130)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
