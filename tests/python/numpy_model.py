"""An independent, vectorised numpy implementation of the paper's nonlinear
cable-rivulet equations (Eqs. 1-7), written from the paper, not from rwiv-core.

Used by the tests (its RHS must equal ``rwiv.Model.rhs``) and by
``benches/python_vs_scipy.py`` (the scipy ``solve_ivp`` baseline).
"""

from __future__ import annotations

import math

import numpy as np

import rwiv


def _read_csv(path):
    """`#` note lines, one header line, numeric rows."""
    with open(path, encoding="utf-8") as f:
        rows = [line for line in f if line.strip() and not line.lstrip().startswith("#")]
    return np.array([[float(x) for x in line.split(",")] for line in rows[1:]])


def _table(params_table, default_name, ncols):
    import pathlib

    if params_table is None:
        return _read_csv(pathlib.Path(__file__).resolve().parents[2] / "crates/rwiv-core/data" / default_name)
    if isinstance(params_table, str):
        return _read_csv(params_table)
    return np.asarray(params_table, dtype=float).reshape(-1, ncols)


class NumpyCableRivulet:
    """The nonlinear system z' = F(z) for z = [u (N-1), theta (N), u', theta'],
    uncontrolled or with a viscous damper ``c`` at free node ``damper_node``."""

    def __init__(self, p: rwiv.Params, u0: float, damper_c: float = 0.0, damper_node: int = 0):
        cab, wind, riv = p.cable, p.wind, p.rivulet
        n = cab.elements
        self.n, self.nu = n, n - 1
        L, T, mu = cab.length, cab.tension, cab.mass_per_length
        h = L / n
        self.h, self.R = h, cab.diameter / 2
        nu = n - 1
        # Consistent mass and geometric stiffness of linear elements (Eq. 1).
        M = np.diag(np.full(nu, 4 * mu * h / 6)) + np.diag(np.full(nu - 1, mu * h / 6), 1) + np.diag(np.full(nu - 1, mu * h / 6), -1)
        K = np.diag(np.full(nu, 2 * T / h)) + np.diag(np.full(nu - 1, -T / h), 1) + np.diag(np.full(nu - 1, -T / h), -1)
        # Rayleigh damping fitted to zeta_s on the first two FE modes.
        w = np.sort(np.sqrt(np.linalg.eigvals(np.linalg.solve(M, K)).real))
        w1, w2 = w[0], (w[1] if nu > 1 else w[0])
        z = cab.damping_ratio
        if nu > 1:
            a0, a1 = 2 * z * w1 * w2 / (w1 + w2), 2 * z / (w1 + w2)
        else:
            a0, a1 = 0.0, 2 * z / w1
        C = a0 * M + a1 * K
        if damper_c:
            C[damper_node, damper_node] += damper_c
        self.Minv, self.C, self.K = np.linalg.inv(M), C, K
        # Wind (Eq. 7) and the tables.
        a, b = math.radians(wind.inclination_deg), math.radians(wind.yaw_deg)
        s = math.sqrt(math.cos(b) ** 2 + (math.sin(a) * math.sin(b)) ** 2)
        U = u0 * s
        gamma = wind.influence_factor * math.asin(math.sin(b) * math.sin(a) / s)
        self.ucos, self.usin = U * math.cos(gamma), U * math.sin(gamma)
        self.rhoR = wind.air_density * self.R
        aero = _table(p.aero, "aero_coefficients.csv", 3)
        self.phi_tab, self.cl_tab, self.cd_tab = aero[:, 0], aero[:, 1], aero[:, 2]
        eq = _table(p.rivulet_equilibrium, "rivulet_equilibrium.csv", 2)
        self.theta0 = math.radians(float(np.interp(u0, eq[:, 0], eq[:, 1])))
        self.omega_r = riv.frequency_rad_s if riv.frequency_rad_s else w1
        self.two_zeta_omega = 2 * riv.damping_ratio * self.omega_r
        self.alpha_r = riv.damping_exponent
        p0 = self.load(np.zeros(n), np.zeros(n))
        self.P_static = 0.5 * h * (p0[:-1] + p0[1:])
        self.u_static = np.linalg.solve(K, self.P_static)
        self.n_rhs = 0

    def load(self, v, theta):
        """Eqs. 5-6 per element: p [N/m]."""
        vy = self.usin + v
        urel2 = self.ucos**2 + vy**2
        phi_star = np.arctan2(vy, self.ucos)
        phi = np.degrees(phi_star - theta - self.theta0)
        cl = np.interp(phi, self.phi_tab, self.cl_tab)
        cd = np.interp(phi, self.phi_tab, self.cd_tab)
        return self.rhoR * urel2 * (cl * np.cos(phi_star) - cd * np.sin(phi_star))

    def initial_state(self, amplitude=0.005):
        nu, n = self.nu, self.n
        x = np.arange(1, nu + 1) / n
        z = np.zeros(2 * (nu + n))
        z[:nu] = self.u_static + amplitude * np.sin(np.pi * x)
        return z

    def rhs(self, t, z):
        self.n_rhs += 1
        nu, n = self.nu, self.n
        nw = nu + n
        u, th, ud, thd = z[:nu], z[nu:nw], z[nw : nw + nu], z[nw + nu :]
        ud_pad = np.concatenate(([0.0], ud, [0.0]))
        p = self.load(0.5 * (ud_pad[:-1] + ud_pad[1:]), th)
        P = 0.5 * self.h * (p[:-1] + p[1:])
        acc = self.Minv @ (P - self.C @ ud - self.K @ u)
        a_pad = np.concatenate(([0.0], acc, [0.0]))
        a_mid = 0.5 * (a_pad[:-1] + a_pad[1:])
        damping = self.two_zeta_omega * np.abs(thd) ** self.alpha_r * thd
        thdd = -damping - self.omega_r**2 * th + np.sin(self.theta0 + th) * a_mid / self.R
        return np.concatenate((ud, thd, acc, thdd))

    def midspan(self, z):
        nu, n = self.nu, self.n
        u = z[:nu] - self.u_static
        if n % 2 == 0:
            return u[n // 2 - 1]
        return 0.5 * (u[(n - 1) // 2 - 1] + u[(n + 1) // 2 - 1])
