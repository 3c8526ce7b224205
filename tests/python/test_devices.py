"""The devices case from Python: ``params.devices`` (the config's ``[[device]]``)
set, read back, round-tripped and refused by name; two viscous dampers (one
near each support) run as one case, with a force at each port."""

import pickle

import numpy as np
import pytest
import scipy.linalg

import rwiv

TWO = [
    {"kind": "viscous", "position_m": 3.0, "coefficient": "optimal"},
    {"kind": "viscous", "position_m": 147.0},
]


def two_dampers(elements: int = 20) -> rwiv.Params:
    p = rwiv.Params()
    p.cable.elements = elements
    p.devices = TWO
    return p


def test_devices_read_back_and_round_trip():
    p = two_dampers()
    assert p.devices == [
        {"kind": "viscous", "position_m": 3.0, "coefficient": "optimal", "target_mode": 1},
        {"kind": "viscous", "position_m": 147.0, "coefficient": "optimal", "target_mode": 1},
    ]
    assert "[[device]]" in p.to_toml()
    assert rwiv.Params.from_toml_text(p.to_toml()) == p
    assert pickle.loads(pickle.dumps(p)) == p
    assert p.to_dict()["devices"] == p.devices
    assert p.copy().devices == p.devices
    assert "devices" not in rwiv.Params().to_dict()
    q = rwiv.Params(devices=[{"kind": "active"}])
    assert q.devices == [{"kind": "active"}]


def test_bad_devices_are_refused_by_name():
    p = rwiv.Params()
    with pytest.raises(TypeError, match="device"):
        p.devices = {"kind": "viscous"}
    with pytest.raises(ValueError, match=r"device\[1\].*position"):
        p.devices = [{"kind": "viscous", "position": 3.0}]
    with pytest.raises(ValueError, match="magnetic"):
        p.devices = [{"kind": "magnetic"}]
    p.devices = [{"kind": "viscous", "position_m": 151.0}]
    with pytest.raises(ValueError, match=r"device\[1\]\.position_m.*151"):
        p.validate()
    with pytest.raises(ValueError, match=r"\[\[device\]\]"):
        rwiv.simulate(rwiv.Params(), 9.0, control="devices")


def test_two_dampers_run_as_one_case_with_a_force_at_each_port():
    p = two_dampers()
    p.simulation.duration_s = 4.0
    sim = rwiv.simulate(p, 9.0, control="devices")
    assert sim.more_forces is not None and sim.more_forces.shape == (sim.t.size, 1)
    # Mode 1 is symmetric and so is the mesh: the two forces agree to 1 %.
    peak = np.max(np.abs(sim.force))
    assert peak > 10.0
    assert np.max(np.abs(sim.force - sim.more_forces[:, 0])) <= 0.01 * peak
    m = rwiv.Model(p, 9.0, control="devices")
    z = m.initial_state()
    names = m.linearize().state_names
    z[names.index("u1'")] = 0.1  # the free node at 3 m moves at 0.1 m/s
    f = m.forces(0.0, z)
    assert len(f) == 2
    # Krenk's optimum sqrt(T mu) L / (pi a) at a = 3 m, to 1e-9.
    t, mu, length = p.cable.tension, p.cable.mass_per_length, p.cable.length
    c_opt = np.sqrt(t * mu) * length / (np.pi * 3.0)
    assert -f[0] / 0.1 == pytest.approx(c_opt, rel=1e-9)
    assert f[1] == 0.0


def test_two_dampers_mode_1_damping_against_scipy():
    # At U0 = 0: A of the bare plant from Python, each dashpot added by hand
    # as the feedback f_j = -c u'_j through its port's input column b_j, and
    # scipy's eigenvalues, against rwiv's stability diagram of the devices case.
    p = two_dampers(elements=20)
    n = p.cable.elements
    t, mu, length = p.cable.tension, p.cable.mass_per_length, p.cable.length
    c_opt = np.sqrt(t * mu) * length / (np.pi * 3.0)
    a_cl = None
    for x, node in ((3.0, 1), (147.0, n - 1)):
        q = p.copy()
        q.control.actuator_position_m = x
        lin = rwiv.Model(q, 0.0).linearize()
        assert lin.actuator_distance_m == pytest.approx(x)
        if a_cl is None:
            a_cl = lin.A.copy()
        e = np.zeros(a_cl.shape[0])
        e[lin.state_names.index(f"u{node}'")] = 1.0
        a_cl -= c_opt * np.outer(lin.b, e)
    ev = scipy.linalg.eigvals(a_cl)
    d = rwiv.stability(p, [0.0, 0.5], control="devices", modes=1)
    mode = d["modes"][0]
    zeta = mode["damping_ratio"][0]
    lam = mode["real_part_per_s"][0] + 2j * np.pi * mode["frequency_hz"][0]
    # scipy has rwiv's tracked mode-1 eigenvalue, to 1e-8 of its modulus.
    assert np.min(np.abs(ev - lam)) <= 1e-8 * abs(lam)
    # Structural 0.5 % plus the two dampers' 2 x 1.02 % (exact string: 0.020852).
    assert zeta == pytest.approx(0.005 + 0.020852, abs=5e-4)
    one = rwiv.stability(p, [0.0, 0.5], control="passive", modes=1)["modes"][0]["damping_ratio"][0]
    assert (zeta - 0.005) / (one - 0.005) == pytest.approx(2.042, abs=0.02)


def test_numpy_integers_and_the_repr():
    p = rwiv.Params()
    p.devices = [{"kind": "viscous", "position_m": np.float64(3.0), "target_mode": np.int64(2)}]
    assert p.devices[0]["target_mode"] == 2
    assert "devices=" in repr(p) and "viscous" in repr(p)
    with pytest.raises(ValueError, match="active device takes no position_m"):
        p.devices = [{"kind": "active", "position_m": 5.0}]
    with pytest.raises(ValueError, match=r"\[\[device\]\]"):
        rwiv.sweep(rwiv.Params(), [9.0], cases=["devices"])
