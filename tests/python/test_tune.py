"""``rwiv.tune`` and the tuned controller, checked against python-control:
the closed loop of the controller on the full linear plant (``control.feedback``
of ``control.ss`` objects) has the largest real part ``tune`` reports for every
plant of its grid; the controller runs in ``simulate``, ``sweep`` and
``stability``, pickles, and converts to ``control.StateSpace``."""

import pickle

import numpy as np
import pytest

import rwiv

control = pytest.importorskip("control")

WINDS = [10.0, 12.0]
SIGMAS = [0.3, 0.5]


@pytest.fixture(scope="module")
def small():
    p = rwiv.Params()
    p.cable.elements = 12
    p.simulation.duration_s = 20.0
    t = rwiv.tune(
        p,
        sensors=["velocity@3", "displacement@37.5"],
        wind_speeds=WINDS,
        sigmas=SIGMAS,
        order=1,
        design_modes=10,
        starts=0,
        max_iterations=30,
        progress=False,
    )
    return p, t


def movable_max_re(closed_eigs, open_eigs, tol=1e-8):
    """The largest real part, leaving out the eigenvalues at Re = 0 that the
    open loop has too (the rivulet patterns no force moves)."""
    keep = [
        z for z in closed_eigs
        if not (abs(z.real) <= tol and np.min(np.abs(open_eigs - z)) <= 1e-6 * max(1.0, abs(z)))
    ]
    return max(z.real for z in keep)


def test_the_controller_has_its_shapes_and_converts_to_control(small):
    _, t = small
    assert t.order == 1
    assert t.A.shape == (1, 1) and t.B.shape == (1, 2)
    assert t.C.shape == (1, 1) and t.D.shape == (1, 2)
    k = t.to_control()
    assert k.ninputs == 2 and k.noutputs == 1 and k.nstates == 1
    np.testing.assert_array_equal(k.A, t.A)
    np.testing.assert_array_equal(k.D, t.D)
    assert pickle.loads(pickle.dumps(t)).to_json() == t.to_json()
    assert t.achieved["finer_grid"]["wind_speeds_mps"] == [10.0, 11.0, 12.0]


@pytest.mark.parametrize("wind", WINDS)
@pytest.mark.parametrize("sigma", SIGMAS)
def test_the_closed_loop_matches_python_controls_feedback(small, wind, sigma):
    p, t = small
    q = p.copy()
    q.control.rivulet_velocity_std = sigma
    lin = rwiv.linearize(q, wind, sensors=t.sensors)
    A, B, C, D = lin.abcd()
    plant = control.ss(A, B[:, :1], C, D[:, :1])
    # f = C_k x_k + D_k y acts on the plant's input: positive feedback.
    closed = control.feedback(plant, t.to_control(), sign=1)
    re = movable_max_re(np.linalg.eigvals(closed.A), np.linalg.eigvals(A))
    i, j = WINDS.index(wind), SIGMAS.index(sigma)
    reported = t.achieved["full_plants"]["max_real_part_per_s"][i][j]
    assert abs(re - reported) <= 1e-6 * max(abs(re), 1e-3), (re, reported)


def test_the_tuned_controller_runs_in_simulate_sweep_and_stability(small):
    p, t = small
    sim = rwiv.simulate(p, 11.0, controller=t, full=False)
    assert sim.controller is not None and "tuned" in sim.controller
    assert np.all(np.isfinite(sim.midspan)) and np.max(np.abs(sim.force)) > 0.0
    # The force never exceeds the controller's limit.
    assert np.max(np.abs(sim.force)) <= t.force_limit_n * (1 + 1e-12)
    res = rwiv.sweep(p, [11.0], cases=["tuned"], controller=t, progress=False)
    row = res.to_pandas().iloc[0]
    assert row["case"] == "tuned"
    # The same run as simulate's.
    assert row["peak_midspan_m"] == pytest.approx(np.max(np.abs(sim.midspan)), rel=1e-9)
    # The stability diagram tracks the plant's modes: a controller with
    # states of its own is sent to `poles`.
    with pytest.raises(ValueError, match="poles"):
        rwiv.stability(p, WINDS, control="tuned", controller=t)


def test_a_static_controllers_stability_diagram_is_the_grid_check():
    p = rwiv.Params()
    p.cable.elements = 12
    t = rwiv.tune(p, wind_speeds=WINDS, sigmas=SIGMAS, order=0, design_modes=10, starts=0,
                  max_iterations=20, progress=False)
    # At sigma = 0.3, the diagram's largest real part is the grid check's column.
    q = p.copy()
    q.control.rivulet_velocity_std = 0.3
    d = rwiv.stability(q, WINDS, control="tuned", controller=t)
    grid = [row[0] for row in t.achieved["full_plants"]["max_real_part_per_s"]]
    np.testing.assert_allclose(d.max_real_part_per_s, grid, rtol=1e-9, atol=1e-12)


def test_a_controller_for_another_actuator_is_refused(small):
    p, t = small
    q = p.copy()
    q.control.actuator_position_m = 5.0
    with pytest.raises(ValueError, match="tuned.actuator_position_m"):
        rwiv.simulate(q, 11.0, controller=t)


def test_bad_tuning_options_are_value_errors():
    p = rwiv.Params()
    p.cable.elements = 12
    with pytest.raises(ValueError, match="tune.order"):
        rwiv.tune(p, order=99, design_modes=4, progress=False)
    with pytest.raises(ValueError, match="tune.margin"):
        rwiv.tune(p, margin=-1.0, design_modes=4, progress=False)
    with pytest.raises(ValueError, match="sensor `velocity`: no `@`"):
        rwiv.tune(p, sensors=["velocity"], design_modes=4, progress=False)
    # One case rule with the CLI's --sensor (core parses both).
    with pytest.raises(ValueError, match="unknown sensor quantity `VELOCITY`"):
        rwiv.tune(p, sensors=["VELOCITY@3"], design_modes=4, progress=False)
