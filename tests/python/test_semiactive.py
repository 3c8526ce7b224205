"""The MR damper against an independent integration of Spencer et al.'s
modified Bouc-Wen equations by scipy (issue 19), and the semi-active case
from Python."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import rwiv


def _bouc_wen_force(p, amplitude, frequency, command, t_eval):
    """Spencer et al. (1997), Eqs. 11-14, integrated by scipy's DOP853 at
    rtol 1e-11: the force less the preload k1 x0, at ``t_eval``."""
    w = 2 * np.pi * frequency
    alpha = p["alpha_a"] + p["alpha_b"] * command
    c0 = p["c0_a"] + p["c0_b"] * command
    c1 = p["c1_a"] + p["c1_b"] * command
    n = p["n"]

    def rates(t, q):
        y, z = q
        x, xd = amplitude * np.sin(w * t), amplitude * w * np.cos(w * t)
        yd = (alpha * z + c0 * xd + p["k0"] * (x - y)) / (c0 + c1)
        v = xd - yd
        zd = -p["gamma"] * abs(v) * z * abs(z) ** (n - 1) - p["beta"] * v * abs(z) ** n + p["a"] * v
        return [yd, zd]

    sol = solve_ivp(rates, (0.0, t_eval[-1]), [0.0, 0.0], method="DOP853", t_eval=t_eval,
                    rtol=1e-11, atol=1e-14, max_step=0.02 / frequency)
    assert sol.success
    y, z = sol.y
    x = amplitude * np.sin(w * t_eval)
    xd = amplitude * w * np.cos(w * t_eval)
    yd = (alpha * z + c0 * xd + p["k0"] * (x - y)) / (c0 + c1)
    return c1 * yd + p["k1"] * x


@pytest.mark.parametrize("fraction", [0.0, 0.5, 1.0])
def test_the_force_history_matches_scipy(fraction):
    test = rwiv.device_test(amplitude_m=0.01, frequency_hz=1.0, cycles=2,
                            commands_v=[fraction * 2.25], samples_per_cycle=200)
    run = test["runs"][0]
    ref = _bouc_wen_force(test["parameters"], 0.01, 1.0, run["command_v"], run["t_s"])
    scale = np.max(np.abs(ref))
    # 1e-6 of the peak force, at every sample (the yield transitions included).
    assert np.max(np.abs(run["force_n"] - ref)) < 1e-6 * scale


def test_every_parameter_is_reported_by_name():
    test = rwiv.device_test()
    assert set(test["parameters"]) == {
        "alpha_a", "alpha_b", "c0_a", "c0_b", "c1_a", "c1_b", "k0", "k1", "x0",
        "gamma", "beta", "a", "n", "eta", "v_max"}
    # The scaled damper gives the stated capacity at V_max, the reference
    # velocity and the cable's first frequency (0.4999 Hz on the default cable).
    f1 = test["frequency_hz"]
    ref = rwiv.device_test(amplitude_m=0.07 / (2 * np.pi * f1), commands_v=[2.25], samples_per_cycle=500)
    assert abs(ref["runs"][0]["peak_force_n"] - 8500.0) < 1e-3 * 8500.0


def test_bad_device_input_is_a_value_error():
    with pytest.raises(ValueError, match="device.command_v"):
        rwiv.device_test(commands_v=[3.0])
    with pytest.raises(ValueError, match="device.amplitude_m"):
        rwiv.device_test(amplitude_m=-1.0)
    p = rwiv.Params()
    with pytest.raises(ValueError, match="semiactive.law"):
        p.semiactive.law = "clipped"
    p.semiactive.bouc_wen = {**p.semiactive.bouc_wen, "eta": -1.0}
    with pytest.raises(ValueError, match="semiactive.bouc_wen.eta"):
        rwiv.device_test(p)


def test_the_semiactive_case_runs_from_python():
    p = rwiv.Params(cable={"elements": 12}, simulation={"duration_s": 20.0})
    p.semiactive.law = "clipped-viscous"
    sim = rwiv.simulate(p, 9.0, control="semiactive")
    assert np.all(np.isfinite(sim.force))
    e = sim.channels["dissipated_energy_j"]
    assert e.shape == sim.t.shape and np.all(e >= -1e-9 * np.max(np.abs(e))) and e[-1] > 0
    assert np.all(np.abs(sim.force) <= sim.channels["capacity_n"] * (1 + 1e-9))
    assert sim.response["dissipated_energy_j"] == pytest.approx(e[-1], rel=1e-12)


def test_an_mr_device_keeps_its_position_and_law():
    p = rwiv.Params()
    p.devices = [{"kind": "mr", "position_m": 147.0, "law": "passive-on"}]
    assert p.devices == [{"kind": "mr", "position_m": 147.0, "law": "passive-on"}]
    p.devices = p.devices
    assert p.devices[0]["law"] == "passive-on"
    with pytest.raises(ValueError, match="semi-active law"):
        p.devices = [{"kind": "mr", "law": "on"}]
