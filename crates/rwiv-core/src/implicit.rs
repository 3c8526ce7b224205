//! `I - g J` of the cable-rivulet system in O(N), for the Rosenbrock-W method
//! ([`crate::integrate::ros34pw2`]).
//!
//! `J` is the linear part of the right-hand side: the cable's `M0`, `C0`,
//! `K0`, the quasi-steady aerodynamic damping and stiffness and the rivulet
//! coupling at the static state (Eq. 8), the rivulet oscillators with the
//! *current* damping derivative of each element (`d/dtheta'` of
//! `2 zeta_r omega_r |theta'|^alpha theta'`, refreshed at every step), and the
//! controller's linear part: a dashpot (in `C`) or a state-feedback force
//! (rank one, `-b k^T`, by Sherman-Morrison). Controller states (an observer,
//! an actuator lag) stay explicit (`J = 0` there); a W-method keeps its order
//! with such a `J`.
//!
//! With `w = [u, theta]`, `x = [x_w, x_v]`, `(I - g J) x = r` reduces to
//! `(M + g C + g^2 K) x_v = M r_v - g K r_w`, `x_w = r_w + g x_v`. The rivulet
//! block of `M + g C + g^2 K` is diagonal, so eliminating it leaves one
//! symmetric tridiagonal system on the cable's free nodes, solved by the
//! twisted factorisation of [`TridiagSolver`] (both ends at once).

use crate::aero::ElementLoad;
use crate::cable::{Cable, CablePoint, SymTridiag, TridiagSolver};
use crate::layout::StateLayout;
use crate::rivulet::Rivulet;

/// The linear part of a controller's force, for an implicit method's `J`.
#[derive(Debug, Clone, Copy)]
pub enum LinearPart<'a> {
    /// Nothing linear to treat implicitly (or nothing at all).
    None,
    /// A dashpot `f = -c w^T u'` at `point`.
    Dashpot {
        point: &'a CablePoint,
        coefficient: f64,
    },
    /// Full-state feedback `f = -k (z - z_s)` at `point`.
    Feedback {
        gain: &'a [f64],
        point: &'a CablePoint,
    },
}

/// The prepared `I - g J` of one model with one controller.
#[derive(Debug, Clone)]
pub struct WOperator {
    layout: StateLayout,
    m0: SymTridiag,
    /// `C0 + C_a (+ dashpot)` on the free nodes.
    cu: SymTridiag,
    k0: SymTridiag,
    /// `K_a = ka G^T`-like: `(K_a y)_k = ka (w_k y_k + w_{k+1} y_{k+1}) / 2`
    /// (`ka = -p_theta h_ref`, `w_e = h_e / h_ref`).
    ka: f64,
    /// The mesh's element weights `w_e` (all 1 on a uniform mesh).
    w: Vec<f64>,
    /// `(Mr a)_e = mr (a_{e-1} + a_e) / 2` (`mr = sin(theta0) / R`).
    mr: f64,
    rivulet: Rivulet,
    /// State feedback `f = -k (z - z_s)`: the gain and the unit force `e` at
    /// the actuator's point on the free nodes.
    feedback: Option<(Vec<f64>, Vec<f64>)>,
    // Prepared for `g`:
    g: f64,
    /// `1 / d_e`, `d_e = 1 + g c_e + g^2 omega_r^2` per element.
    inv_d: Vec<f64>,
    /// `w_e / d_e` (`1 / d_e` to the bit on a uniform mesh).
    w_inv_d: Vec<f64>,
    /// The factorised reduced tridiagonal.
    reduced: TridiagSolver,
    /// `q = W0^-1 b` and `g k.q`, with feedback.
    q: Vec<f64>,
    gkq: f64,
    bu: Vec<f64>,
    bt: Vec<f64>,
}

impl WOperator {
    /// The operator of a model (its cable, element load and rivulet) with a
    /// controller whose linear part is `part`.
    pub fn new(cable: &Cable, load: &ElementLoad, riv: &Rivulet, part: LinearPart<'_>) -> Self {
        let layout = StateLayout::new(cable.elements);
        let (nu, ne) = (layout.cable_dofs(), layout.rivulet_dofs());
        let h = cable.mesh.reference_length();
        let w = cable.mesh.weights();
        let (_, p_v, p_theta) = load.eval_with_derivatives(0.0, 0.0);
        let mut cu = cable.damping.clone();
        // C_a = -p_v S^T diag(h_e) S: (h_k + h_{k+1}) / 4 on the diagonal,
        // h_{k+1} / 4 off it (0.5 h and 0.25 h on a uniform mesh, to the bit).
        for (k, v) in cu.diag.iter_mut().enumerate() {
            *v += -p_v * 0.5 * (h * (0.5 * (w[k] + w[k + 1])));
        }
        for (k, v) in cu.off.iter_mut().enumerate() {
            *v += -p_v * 0.25 * (h * w[k + 1]);
        }
        let mut feedback = None;
        match part {
            LinearPart::None => {}
            LinearPart::Dashpot { point, coefficient } => add_dashpot(&mut cu, point, coefficient),
            LinearPart::Feedback { gain, point } => {
                // The unit force at the point on the free nodes, `e`; the
                // state input `b = [0; M^-1 e]` is never formed (see `prepare`).
                let mut unit = vec![0.0; nu];
                point.spread(1.0, &mut unit);
                feedback = Some((gain.to_vec(), unit));
            }
        }
        let riv = *riv;
        WOperator {
            layout,
            m0: cable.mass.clone(),
            cu,
            k0: cable.stiffness.clone(),
            ka: -p_theta * h,
            w: w.to_vec(),
            mr: riv.theta0.sin() / riv.radius,
            rivulet: riv,
            feedback,
            g: 0.0,
            inv_d: vec![1.0; ne],
            w_inv_d: vec![1.0; ne],
            reduced: TridiagSolver::with_dim(nu),
            q: vec![0.0; layout.dim()],
            gkq: 0.0,
            bu: vec![0.0; nu],
            bt: vec![0.0; ne],
        }
    }

    /// Prepares `I - g J` at state `z` (the rivulet damping derivative is taken
    /// at each element's current `theta'`).
    pub fn prepare(&mut self, z: &[f64], g: f64) {
        let layout = self.layout;
        self.g = g;
        let w2 = self.rivulet.omega * self.rivulet.omega;
        let theta_dot = &z[layout.theta_dot()];
        for (e, &td) in theta_dot.iter().enumerate() {
            let d = 1.0 / (1.0 + g * self.rivulet.damping_derivative(td) + g * g * w2);
            self.inv_d[e] = d;
            self.w_inv_d[e] = self.w[e] * d;
        }
        // T = M0 + g Cu + g^2 K0 + g^2 ka mr S^T W D^-1 S.
        let g2 = g * g;
        let km = g2 * self.ka * self.mr * 0.25;
        let (m0, cu, k0, wd) = (&self.m0, &self.cu, &self.k0, &self.w_inv_d);
        self.reduced.refactor(
            |k| m0.diag[k] + g * cu.diag[k] + g2 * k0.diag[k] + km * (wd[k] + wd[k + 1]),
            |k| m0.off[k] + g * cu.off[k] + g2 * k0.off[k] + km * wd[k + 1],
        );
        if let Some((gain, unit)) = self.feedback.take() {
            // q = W0^-1 b for b = [0; M^-1 e]: its reduced right-hand side is
            // simply b_u = M0 (M0^-1 e) = e, b_t = 0 (the coupling cancels).
            let mut q = std::mem::take(&mut self.q);
            q.fill(0.0);
            self.bu.copy_from_slice(&unit);
            self.bt.fill(0.0);
            self.finish_solve(&mut q);
            let kq: f64 = gain.iter().zip(&q).map(|(k, v)| k * v).sum();
            self.gkq = g * kq;
            self.q = q;
            self.feedback = Some((gain, unit));
        }
    }

    /// `x <- (I - g J)^-1 x` (the plant's part; controller states unchanged).
    pub fn solve(&mut self, x: &mut [f64]) {
        let nz = self.layout.dim();
        self.solve_plant(&mut x[..nz]);
        if let Some((gain, _)) = &self.feedback {
            let ky: f64 = gain.iter().zip(&x[..nz]).map(|(k, v)| k * v).sum();
            let s = self.g * ky / (1.0 + self.gkq);
            for (xi, qi) in x[..nz].iter_mut().zip(&self.q) {
                *xi -= s * qi;
            }
        }
    }

    fn solve_plant(&mut self, x: &mut [f64]) {
        let layout = self.layout;
        let (nu, ne) = (layout.cable_dofs(), layout.rivulet_dofs());
        let g = self.g;
        let w2 = self.rivulet.omega * self.rivulet.omega;
        let (rw, rv) = x.split_at_mut(layout.dofs());
        let (rwu, rwt) = rw.split_at_mut(nu);
        let (rvu, rvt) = rv.split_at_mut(nu);
        // b_u = M0 r_vu - g (K0 r_wu + K_a r_wt); b_t = -Mr r_vu + r_vt - g w2 r_wt.
        let (md, mo) = (&self.m0.diag[..nu], &self.m0.off[..nu - 1]);
        let (kd, ko) = (&self.k0.diag[..nu], &self.k0.off[..nu - 1]);
        let hka = 0.5 * self.ka;
        let w = &self.w[..ne];
        // Every loop writes each output once (no chain through memory).
        let bu = &mut self.bu[..nu];
        for k in 0..nu {
            let kat = hka * (w[k] * rwt[k] + w[k + 1] * rwt[k + 1]);
            bu[k] = md[k] * rvu[k] - g * (kd[k] * rwu[k] + kat);
        }
        for k in 1..nu {
            bu[k] += mo[k - 1] * rvu[k - 1] - g * ko[k - 1] * rwu[k - 1];
        }
        for k in 0..nu - 1 {
            bu[k] += mo[k] * rvu[k + 1] - g * ko[k] * rwu[k + 1];
        }
        let hmr = 0.5 * self.mr;
        let bt = &mut self.bt[..ne];
        let gw2 = g * w2;
        for e in 0..ne {
            bt[e] = rvt[e] - gw2 * rwt[e];
        }
        for e in 1..ne {
            bt[e] -= hmr * rvu[e - 1];
        }
        for e in 0..nu {
            bt[e] -= hmr * rvu[e];
        }
        self.finish_solve(x);
    }

    /// `S a = b` for the `b_u`, `b_t` in `bu`, `bt`; then `x_v = a` and
    /// `x_w += g x_v` (`x_w` holds `r_w`).
    fn finish_solve(&mut self, x: &mut [f64]) {
        let layout = self.layout;
        let (nu, ne) = (layout.cable_dofs(), layout.rivulet_dofs());
        let g = self.g;
        let (rw, rv) = x.split_at_mut(layout.dofs());
        let (rwu, rwt) = rw.split_at_mut(nu);
        let (rvu, rvt) = rv.split_at_mut(nu);
        let inv_d = &self.inv_d[..ne];
        let bt = &mut self.bt[..ne];
        let bu = &mut self.bu[..nu];
        // Reduced right-hand side: b_u - g^2 K_a D^-1 b_t.
        for e in 0..ne {
            bt[e] *= inv_d[e];
        }
        let g2ka = g * g * self.ka * 0.5;
        let w = &self.w[..ne];
        for k in 0..nu {
            bu[k] -= g2ka * (w[k] * bt[k] + w[k + 1] * bt[k + 1]);
        }
        self.reduced.solve_in_place(bu);
        // a_t = D^-1 b_t + D^-1 Mr a_u; x_v = a; x_w = r_w + g x_v.
        let hmr = 0.5 * self.mr;
        rvt.copy_from_slice(bt);
        for e in 1..ne {
            rvt[e] += hmr * inv_d[e] * bu[e - 1];
        }
        for e in 0..nu {
            rvt[e] += hmr * inv_d[e] * bu[e];
        }
        for e in 0..ne {
            rwt[e] += g * rvt[e];
        }
        rvu.copy_from_slice(bu);
        for (w, a) in rwu.iter_mut().zip(bu.iter()) {
            *w += g * a;
        }
    }
}

/// `c w w^T` of a dashpot at `point` added to the free-node matrix `c0`.
fn add_dashpot(c0: &mut SymTridiag, point: &CablePoint, coefficient: f64) {
    for (i, wi) in point.weights() {
        for (j, wj) in point.weights() {
            let (a, b) = (i.index(), j.index());
            if a == b {
                c0.diag[a] += coefficient * wi * wj;
            } else if a + 1 == b {
                c0.off[a] += coefficient * wi * wj;
            }
        }
    }
}
