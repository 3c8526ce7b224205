"""rwiv against the libraries engineers already trust: scipy's RK45 on the same
right-hand side, scipy.linalg.eig, python-control's acker and scipy's
place_poles for the modal gains."""

import control
import numpy as np
import pytest
import scipy.integrate
import scipy.linalg
import scipy.signal

import rwiv


def test_solve_ivp_on_model_rhs_agrees_with_rwiv_simulate(small):
    small.solver.rtol, small.solver.atol = 1e-10, 1e-12
    for control_case in ("none", "passive"):
        ours = rwiv.simulate(small, 9.0, control=control_case, full=False)
        model = rwiv.Model(small, 9.0, control=control_case)
        sol = scipy.integrate.solve_ivp(
            model.rhs, (0.0, 5.0), model.initial_state(), method="RK45", t_eval=ours.t, rtol=1e-10, atol=1e-12
        )
        assert sol.success
        theirs = np.array([model.midspan(z) for z in sol.y.T])
        amplitude = np.max(np.abs(theirs))
        # Two independent integrations at 1e-10: they agree far below the response.
        np.testing.assert_allclose(ours.midspan, theirs, rtol=0, atol=1e-7 * amplitude)
        forces = np.array([model.force(t, z) for t, z in zip(sol.t, sol.y.T)])
        np.testing.assert_allclose(ours.force, forces, rtol=0, atol=1e-6 * max(1.0, np.max(np.abs(forces))))


def _match(a, b):
    """Largest relative distance of a greedy nearest matching (order-free)."""
    b = list(b)
    worst = 0.0
    for z in a:
        k = int(np.argmin([abs(w - z) for w in b]))
        worst = max(worst, abs(b[k] - z) / max(abs(z), 1e-12))
        b.pop(k)
    return worst


def test_scipy_eig_reproduces_the_eigenvalues():
    p = rwiv.Params()
    p.cable.elements = 20
    lin = rwiv.linearize(p, 9.0, include_passive_damper=True)
    A = lin.A
    ours = rwiv.modal(lin)
    theirs = scipy.linalg.eigvals(A)
    assert _match(ours.eigenvalues, theirs) < 1e-9
    # The decomposition's own residuals and bi-orthonormality.
    lam, R, L = ours.eigenvalues, ours.right, ours.left
    assert np.max(np.abs(A @ R - R * lam)) < 1e-9 * np.max(np.abs(A))
    assert np.max(np.abs(L.T @ R - np.eye(len(lam)))) < 1e-8
    assert ours.modes[0].kind in ("cable", "rivulet")
    # A bare matrix of the same size is not classified: its states have no names.
    assert rwiv.modal(A).modes is None


def _reduced(A, b, n_el):
    """Remove the uncontrollable alternating rivulet pattern theta_e = (-1)^e
    (it loads no node and is driven equally by every cable motion): returns the
    controllable part (A_w, b_w) and the basis change T (z = T z')."""
    nu, ne = n_el - 1, n_el
    nw = nu + ne
    t_theta = np.eye(ne)
    t_theta[:, -1] = [(-1.0) ** e for e in range(ne)]
    T = scipy.linalg.block_diag(np.eye(nu), t_theta, np.eye(nu), t_theta)
    Ti = np.linalg.inv(T)
    At, bt = Ti @ A @ T, Ti @ b
    drop = [nw - 1, 2 * nw - 1]
    keep = [i for i in range(2 * nw) if i not in drop]
    # The pattern is A-invariant: A' is block triangular, so a gain that is zero
    # on it gives eig(A_w - b_w k_w) and the pattern's own pair, whatever b_v is.
    assert np.max(np.abs(At[np.ix_(keep, drop)])) < 1e-9 * np.max(np.abs(At))
    return At[np.ix_(keep, keep)], bt[keep], T, keep


@pytest.mark.parametrize("n_el, method", [(2, "acker"), (3, "place_poles"), (3, "acker")])
def test_modal_gains_equal_full_spectrum_single_input_placement(n_el, method):
    p = rwiv.Params()
    p.cable.elements = n_el
    # The actuator on a node of the uniform mesh (75 m for N = 2, 50 m for
    # N = 3): the mesh stays uniform and symmetric, so the alternating rivulet
    # pattern stays uncontrollable (a port at 3 m would grade the mesh).
    p.damper.position_m = p.cable.length / n_el
    p.control.target_damping_ratio = 0.05
    d = rwiv.design_modal_controller(p, 9.0)
    A, b = d.A, d.b
    Aw, bw, T, keep = _reduced(A, b, n_el)
    controlled = [d.open_loop[j] for j in d.controlled_indices]
    others = [z for z in np.linalg.eigvals(Aw) if min(abs(z - c) for c in controlled) > 1e-6 * abs(z)]
    spectrum = np.concatenate([d.targets, others])
    assert len(spectrum) == len(keep)
    if method == "acker":
        kw = np.asarray(control.acker(Aw, bw.reshape(-1, 1), spectrum)).ravel()
    else:
        kw = scipy.signal.place_poles(Aw, bw.reshape(-1, 1), spectrum).gain_matrix.ravel()
    k_prime = np.zeros(A.shape[0])
    k_prime[keep] = kw
    theirs = k_prime @ np.linalg.inv(T)
    tol = 1e-6 if n_el == 3 and method == "acker" else 1e-8
    np.testing.assert_allclose(d.gain, theirs, rtol=0, atol=tol * np.max(np.abs(theirs)))
    assert d.max_relative_shift_of_uncontrolled < 1e-8
    np.testing.assert_allclose(d.closed_loop_at_targets, d.targets, rtol=1e-8)
    # And both give the requested closed loop.
    assert _match(d.targets, np.linalg.eigvals(A - np.outer(b, d.gain))) < 1e-8


@pytest.mark.parametrize("n_el, u0, control_case", [(7, 9.0, "none"), (20, 10.0, "none"), (12, 9.0, "passive")])
def test_rhs_equals_an_independent_numpy_implementation(n_el, u0, control_case):
    # numpy_model.py is written from the paper, not from rwiv-core.
    from numpy_model import NumpyCableRivulet

    # The independent model puts its damper on a node: snap rwiv's there too.
    p = rwiv.Params(cable={"elements": n_el}, damper={"snap_to_node": True})
    ours = rwiv.Model(p, u0, control=control_case)
    c = 0.0
    if control_case == "passive":
        L, T, mu = p.cable.length, p.cable.tension, p.cable.mass_per_length
        a = L / n_el  # the damper's node at 3 m rounds to node 1 here
        c = np.sqrt(T * mu) * L / (np.pi * a)
    ref = NumpyCableRivulet(p, u0, damper_c=c)
    np.testing.assert_allclose(ours.static_state()[: n_el - 1], ref.u_static, rtol=1e-10)
    rng = np.random.default_rng(7)
    for _ in range(20):
        z = ours.static_state() + rng.normal(scale=0.3, size=ours.state_dim)
        f_ours, f_ref = ours.rhs(0.0, z), ref.rhs(0.0, z)
        np.testing.assert_allclose(f_ours, f_ref, rtol=1e-9, atol=1e-9 * np.max(np.abs(f_ref)))
