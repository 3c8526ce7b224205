//! `I - g J` of the cable-rivulet system in O(N), for the Rosenbrock-W method
//! ([`crate::integrate::ros34pw2`]).
//!
//! `J` is the linear part of the right-hand side: the cable's `M0`, `C0`,
//! `K0`, the quasi-steady aerodynamic damping and stiffness and the rivulet
//! coupling at the static state (Eq. 8), the rivulet oscillators with the
//! *current* damping derivative of each element (`d/dtheta'` of
//! `2 zeta_r omega_r |theta'|^alpha theta'`, refreshed at every step), and the
//! devices' linear part: any number of dashpots (in `C`) and of state-feedback
//! rows (rank m, `-B K`, by the Woodbury identity; Sherman-Morrison for one).
//! A device may also give the local Jacobian of a force at one port and of
//! a few of its own states ([`LocalJacobian`]: an MR damper's hysteresis
//! `y`, `z` and its command filter `u`), refreshed at every step: the
//! operator is then bordered by those states, and their Schur complement is
//! a spring and a dashpot at the port plus a term of the right-hand side.
//! Other device states (an observer, an actuator lag) stay explicit (`J = 0`
//! there); a W-method keeps its order with such a `J`.
//!
//! With `w = [u, theta]`, `x = [x_w, x_v]`, `(I - g J) x = r` reduces to
//! `(M + g C + g^2 K) x_v = M r_v - g K r_w`, `x_w = r_w + g x_v`. The rivulet
//! block of `M + g C + g^2 K` is diagonal, so eliminating it leaves one
//! symmetric tridiagonal system on the cable's free nodes, solved by the
//! twisted factorisation of [`TridiagSolver`] (both ends at once).
//!
//! A bordered device with force `f(x_p, v_p, s)` at a port `b` (`x_p = b^T u`,
//! `v_p = b^T u'`) and states `s' = J_ss s + j_x x_p + j_v v_p + ...` adds
//! `s = S^-1 (r_s + g j_x x_p + g j_v v_p)`, `S = I - g J_ss`, to the solve:
//! the cable then feels `k_e x_p + c_e v_p + f_s^T S^-1 r_s` with
//! `k_e = f_x + g f_s^T S^-1 j_x`, `c_e = f_v + g f_s^T S^-1 j_v`, so `C` gains
//! `-c_e b b^T`, `K` gains `-k_e b b^T` (on one or two adjacent nodes) and
//! `b_u` gains `g b (k_e x_p(r_w) + f_s^T S^-1 r_s)`.

use crate::aero::ElementLoad;
use crate::cable::{Cable, CablePoint, Dashpot, SymTridiag, TridiagSolver};
use crate::layout::StateLayout;
use crate::rivulet::Rivulet;

/// The linear part of a device's forces, for an implicit method's `J`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LinearPart {
    /// Dashpots `f = -c w^T u'`, added to `C`.
    pub dashpots: Vec<Dashpot>,
    /// Full-state feedback rows `f = -k (z - z_s)`, one per port (a rank-m
    /// update of `I - g J`, by Woodbury).
    pub feedback: Vec<FeedbackRow>,
    /// Whether some force is not in the parts above (an observer's, a lag's,
    /// a nonlinear law's) nor in the device's [`LocalJacobian`]s (as an MR
    /// damper's is): it is then explicit.
    pub explicit: bool,
    /// Whether the device gives [`LocalJacobian`]s: stiff states of its own
    /// (an MR damper's hysteresis and command filter) that the implicit
    /// solve borders.
    pub bordered: bool,
}

impl LinearPart {
    /// A force with no linear part: wholly explicit.
    pub fn explicit() -> Self {
        LinearPart {
            explicit: true,
            ..LinearPart::default()
        }
    }

    /// One dashpot.
    pub fn dashpot(d: Dashpot) -> Self {
        LinearPart {
            dashpots: vec![d],
            ..LinearPart::default()
        }
    }

    /// One feedback row.
    pub fn feedback(gain: &[f64], point: CablePoint) -> Self {
        LinearPart {
            feedback: vec![FeedbackRow {
                gain: gain.to_vec(),
                point,
            }],
            ..LinearPart::default()
        }
    }

    /// Whether nothing here is stiff for an explicit method: no dashpot and
    /// no bordered states (feedback rows, or no force at all).
    pub fn is_mild(&self) -> bool {
        self.dashpots.is_empty() && !self.bordered
    }

    /// Whether the only force is linear feedback with some non-zero gain (an
    /// active controller that applies force), or some force is explicit.
    pub fn drives_actively(&self) -> bool {
        self.explicit
            || self
                .feedback
                .iter()
                .any(|r| r.gain.iter().any(|&k| k != 0.0))
    }
}

/// Full-state feedback `f = -k (z - z_s)` at `point`.
#[derive(Debug, Clone, PartialEq)]
pub struct FeedbackRow {
    /// `k`, one entry per plant state.
    pub gain: Vec<f64>,
    /// Where the force acts.
    pub point: CablePoint,
}

/// The most own states a [`LocalJacobian`] holds.
pub const LOCAL_STATES: usize = 3;

/// A device's local linearisation at one state, for the W-method's `J`: its
/// force on the cable at `point`, `f`, and the rates of `n` of its own
/// states `s` (indices `states[..n]` into the device's own states), each as
/// a function of the port's displacement `x_p`, its velocity `v_p` and `s`
/// (everything else the rates depend on is explicit).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalJacobian {
    /// The port.
    pub point: CablePoint,
    /// How many own states are bordered (at most [`LOCAL_STATES`]).
    pub n: usize,
    /// Their indices among the device's own states.
    pub states: [usize; LOCAL_STATES],
    /// `df/dx_p` \[N/m\].
    pub f_x: f64,
    /// `df/dv_p` \[N s/m\].
    pub f_v: f64,
    /// `df/ds_j`.
    pub f_s: [f64; LOCAL_STATES],
    /// `ds_i'/ds_j` (row i).
    pub j_ss: [[f64; LOCAL_STATES]; LOCAL_STATES],
    /// `ds_i'/dx_p`.
    pub j_x: [f64; LOCAL_STATES],
    /// `ds_i'/dv_p`.
    pub j_v: [f64; LOCAL_STATES],
}

impl LocalJacobian {
    /// A force at `point` with no own states and no derivatives yet.
    pub fn at(point: CablePoint) -> Self {
        LocalJacobian {
            point,
            n: 0,
            states: [0; LOCAL_STATES],
            f_x: 0.0,
            f_v: 0.0,
            f_s: [0.0; LOCAL_STATES],
            j_ss: [[0.0; LOCAL_STATES]; LOCAL_STATES],
            j_x: [0.0; LOCAL_STATES],
            j_v: [0.0; LOCAL_STATES],
        }
    }

    /// The same with its state indices moved by `offset` (a member of a
    /// device set, whose own states start there).
    pub fn shifted(mut self, offset: usize) -> Self {
        for i in &mut self.states[..self.n] {
            *i += offset;
        }
        self
    }
}

/// A [`LocalJacobian`] prepared for one `g`.
#[derive(Debug, Clone, Copy)]
struct Border {
    jac: LocalJacobian,
    /// `S^-1 j_x`, `S^-1 j_v`.
    sjx: [f64; LOCAL_STATES],
    sjv: [f64; LOCAL_STATES],
    /// `S^-1` (`n x n`).
    s_inv: [[f64; LOCAL_STATES]; LOCAL_STATES],
    /// `f_s^T S^-1`.
    fs: [f64; LOCAL_STATES],
    /// `k_e`, `c_e`.
    k_e: f64,
    c_e: f64,
}

impl Border {
    /// `None` when `S = I - g J_ss` is (nearly) singular: the device is then
    /// explicit for this step (a W-method keeps its order with any `J`).
    fn new(jac: &LocalJacobian, g: f64) -> Option<Self> {
        let n = jac.n;
        let mut a = [0.0; LOCAL_STATES * LOCAL_STATES];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = f64::from(u8::from(i == j)) - g * jac.j_ss[i][j];
            }
        }
        let mut piv = [0; LOCAL_STATES];
        lu_in_place(&mut a[..n * n], n, &mut piv[..n]);
        if (0..n).any(|i| a[i * n + i].abs().is_nan() || a[i * n + i].abs() <= 1e-8) {
            return None;
        }
        let mut s_inv = [[0.0; LOCAL_STATES]; LOCAL_STATES];
        for j in 0..n {
            let mut e = [0.0; LOCAL_STATES];
            e[j] = 1.0;
            lu_solve(&a[..n * n], n, &piv[..n], &mut e[..n]);
            for i in 0..n {
                s_inv[i][j] = e[i];
            }
        }
        let apply = |v: &[f64; LOCAL_STATES]| {
            let mut out = [0.0; LOCAL_STATES];
            for i in 0..n {
                out[i] = (0..n).map(|j| s_inv[i][j] * v[j]).sum();
            }
            out
        };
        let (sjx, sjv) = (apply(&jac.j_x), apply(&jac.j_v));
        let mut fs = [0.0; LOCAL_STATES];
        for j in 0..n {
            fs[j] = (0..n).map(|i| jac.f_s[i] * s_inv[i][j]).sum();
        }
        let dot = |v: &[f64; LOCAL_STATES]| -> f64 { (0..n).map(|i| jac.f_s[i] * v[i]).sum() };
        Some(Border {
            jac: *jac,
            sjx,
            sjv,
            s_inv,
            fs,
            k_e: jac.f_x + g * dot(&sjx),
            c_e: jac.f_v + g * dot(&sjv),
        })
    }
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
    /// State feedback rows `f_j = -k_j (z - z_s)`: each gain and the unit
    /// force `e_j` at its port on the free nodes.
    feedback: Vec<(Vec<f64>, Vec<f64>)>,
    // Prepared for `g`:
    g: f64,
    /// `1 / d_e`, `d_e = 1 + g c_e + g^2 omega_r^2` per element.
    inv_d: Vec<f64>,
    /// `w_e / d_e` (`1 / d_e` to the bit on a uniform mesh).
    w_inv_d: Vec<f64>,
    /// The factorised reduced tridiagonal.
    reduced: TridiagSolver,
    /// `q_j = W0^-1 b_j`, one per feedback row.
    q: Vec<Vec<f64>>,
    /// The capacitance matrix `S = I + g K Q` (m x m, row-major), as its LU
    /// factors after `prepare`, with the row of each pivot.
    capacitance: Vec<f64>,
    pivots: Vec<usize>,
    /// The Woodbury solve's `S^-1 g K y` (one per row).
    woodbury: Vec<f64>,
    /// The bordered devices' Jacobians, prepared for `g`.
    borders: Vec<Border>,
    /// The borders' additions to the reduced tridiagonal (zero elsewhere).
    extra_diag: Vec<f64>,
    extra_off: Vec<f64>,
    bu: Vec<f64>,
    bt: Vec<f64>,
}

impl WOperator {
    /// The operator of a model (its cable, element load and rivulet) with
    /// devices whose linear part is `part`.
    pub fn new(cable: &Cable, load: &ElementLoad, riv: &Rivulet, part: &LinearPart) -> Self {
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
        for d in &part.dashpots {
            add_dashpot(&mut cu, &d.point, d.coefficient);
        }
        // Each row's unit force at its point on the free nodes, `e_j`; the
        // state input `b_j = [0; M^-1 e_j]` is never formed (see `prepare`).
        let feedback: Vec<(Vec<f64>, Vec<f64>)> = part
            .feedback
            .iter()
            .map(|r| {
                let mut unit = vec![0.0; nu];
                r.point.spread(1.0, &mut unit);
                (r.gain.clone(), unit)
            })
            .collect();
        let m = feedback.len();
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
            q: vec![vec![0.0; layout.dim()]; m],
            capacitance: vec![0.0; m * m],
            pivots: vec![0; m],
            woodbury: vec![0.0; m],
            borders: Vec::new(),
            extra_diag: vec![0.0; nu],
            extra_off: vec![0.0; nu.saturating_sub(1)],
            bu: vec![0.0; nu],
            bt: vec![0.0; ne],
        }
    }

    /// Prepares `I - g J` at state `z` (the rivulet damping derivative is taken
    /// at each element's current `theta'`), bordered by the devices' local
    /// Jacobians `local` at that state (none: their forces are explicit).
    /// `z` is the whole state, the devices' own states after the plant's.
    pub fn prepare(&mut self, z: &[f64], g: f64, local: &[LocalJacobian]) {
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
        // Each border: `-(g c_e + g^2 k_e) b b^T` on its port's nodes (the
        // extra entries are zero without borders).
        let (ed, eo) = (&mut self.extra_diag, &mut self.extra_off);
        for b in &self.borders {
            clear_point(ed, eo, &b.jac.point);
        }
        self.borders.clear();
        for b in local.iter().filter_map(|jac| Border::new(jac, g)) {
            add_dashpot_to(ed, eo, &b.jac.point, -(g * b.c_e + g2 * b.k_e));
            self.borders.push(b);
        }
        let (m0, cu, k0, wd) = (&self.m0, &self.cu, &self.k0, &self.w_inv_d);
        let (ed, eo) = (&self.extra_diag, &self.extra_off);
        self.reduced.refactor(
            |k| m0.diag[k] + g * cu.diag[k] + g2 * k0.diag[k] + km * (wd[k] + wd[k + 1]) + ed[k],
            |k| m0.off[k] + g * cu.off[k] + g2 * k0.off[k] + km * wd[k + 1] + eo[k],
        );
        // q_j = W0^-1 b_j for b_j = [0; M^-1 e_j]: its reduced right-hand
        // side is simply b_u = M0 (M0^-1 e_j) = e_j, b_t = 0 (the coupling
        // cancels).
        let mut q = std::mem::take(&mut self.q);
        // With borders, `q_j` has the bordered states' part too.
        let q_len = if self.borders.is_empty() {
            self.layout.dim()
        } else {
            z.len()
        };
        for (j, qj) in q.iter_mut().enumerate() {
            qj.resize(q_len, 0.0);
            qj.fill(0.0);
            self.bu.copy_from_slice(&self.feedback[j].1);
            self.bt.fill(0.0);
            self.finish_solve(qj);
        }
        let m = self.feedback.len();
        for (i, (gain, _)) in self.feedback.iter().enumerate() {
            for (j, qj) in q.iter().enumerate() {
                let kq: f64 = gain.iter().zip(qj).map(|(k, v)| k * v).sum();
                self.capacitance[i * m + j] = f64::from(u8::from(i == j)) + g * kq;
            }
        }
        lu_in_place(&mut self.capacitance, m, &mut self.pivots);
        self.q = q;
    }

    /// `x <- (I - g J)^-1 x`: the plant's part and the bordered device
    /// states; the other device states (an observer's, a lag's) unchanged.
    pub fn solve(&mut self, x: &mut [f64]) {
        let nz = self.layout.dim();
        self.solve_plant(x);
        // Woodbury: (W0 + g B K)^-1 x = y - Q S^-1 (g K y), y = W0^-1 x.
        let m = self.feedback.len();
        if m == 0 {
            return;
        }
        let mut s = std::mem::take(&mut self.woodbury);
        for (sj, (gain, _)) in s.iter_mut().zip(&self.feedback) {
            *sj = self.g * gain.iter().zip(&x[..nz]).map(|(k, v)| k * v).sum::<f64>();
        }
        lu_solve(&self.capacitance, m, &self.pivots, &mut s);
        for (sj, qj) in s.iter().zip(&self.q) {
            for (xi, qi) in x.iter_mut().zip(qj) {
                *xi -= sj * qi;
            }
        }
        self.woodbury = s;
    }

    fn solve_plant(&mut self, x: &mut [f64]) {
        let layout = self.layout;
        let (nu, ne) = (layout.cable_dofs(), layout.rivulet_dofs());
        let g = self.g;
        let w2 = self.rivulet.omega * self.rivulet.omega;
        let (plant, own) = x.split_at_mut(layout.dim());
        let (rw, rv) = plant.split_at_mut(layout.dofs());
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
        // Each border: `+ g b (k_e b^T r_wu + f_s^T S^-1 r_s)`.
        for b in &self.borders {
            let j = &b.jac;
            let rs: f64 = (0..j.n).map(|i| b.fs[i] * own[j.states[i]]).sum();
            let f = g * (b.k_e * j.point.interpolate(rwu) + rs);
            j.point.spread(f, bu);
        }
        self.finish_solve(x);
    }

    /// `S a = b` for the `b_u`, `b_t` in `bu`, `bt`; then `x_v = a` and
    /// `x_w += g x_v` (`x_w` holds `r_w`).
    fn finish_solve(&mut self, x: &mut [f64]) {
        let layout = self.layout;
        let (nu, ne) = (layout.cable_dofs(), layout.rivulet_dofs());
        let g = self.g;
        let (plant, own) = x.split_at_mut(layout.dim());
        let (rw, rv) = plant.split_at_mut(layout.dofs());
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
        // Each border's states: `s = S^-1 r_s + g (S^-1 j_x x_p + S^-1 j_v v_p)`.
        for b in &self.borders {
            let j = &b.jac;
            let (xp, vp) = (j.point.interpolate(rwu), j.point.interpolate(rvu));
            let mut rs = [0.0; LOCAL_STATES];
            for i in 0..j.n {
                rs[i] = own[j.states[i]];
            }
            for i in 0..j.n {
                let sr: f64 = (0..j.n).map(|k| b.s_inv[i][k] * rs[k]).sum();
                own[j.states[i]] = sr + g * (b.sjx[i] * xp + b.sjv[i] * vp);
            }
        }
    }
}

/// Zeroes a point's entries of a tridiagonal's diagonal and off-diagonals.
fn clear_point(diag: &mut [f64], off: &mut [f64], point: &CablePoint) {
    for (i, _) in point.weights() {
        let k = i.index();
        diag[k] = 0.0;
        if let Some(o) = off.get_mut(k) {
            *o = 0.0;
        }
        if k > 0 {
            off[k - 1] = 0.0;
        }
    }
}

/// `c w w^T` of a point added to a tridiagonal's diagonal and off-diagonal.
fn add_dashpot_to(diag: &mut [f64], off: &mut [f64], point: &CablePoint, coefficient: f64) {
    for (i, wi) in point.weights() {
        for (j, wj) in point.weights() {
            let (a, b) = (i.index(), j.index());
            if a == b {
                diag[a] += coefficient * wi * wj;
            } else if a + 1 == b {
                off[a] += coefficient * wi * wj;
            }
        }
    }
}

/// `c w w^T` of a dashpot at `point` added to the free-node matrix `c0`.
fn add_dashpot(c0: &mut SymTridiag, point: &CablePoint, coefficient: f64) {
    add_dashpot_to(&mut c0.diag, &mut c0.off, point, coefficient);
}

/// The LU factors of a small dense `A` (m x m, row-major) in place, by
/// Gaussian elimination with partial pivoting: `pivots[c]` is the row swapped
/// into row `c`, the multipliers below the diagonal (nothing to do for
/// m = 1). Once per `prepare`, so that a solve does not allocate.
pub fn lu_in_place(a: &mut [f64], m: usize, pivots: &mut [usize]) {
    for c in 0..m {
        let p = (c..m)
            .max_by(|&i, &j| a[i * m + c].abs().total_cmp(&a[j * m + c].abs()))
            .unwrap_or(c);
        pivots[c] = p;
        if p != c {
            for k in 0..m {
                a.swap(c * m + k, p * m + k);
            }
        }
        for r in c + 1..m {
            let f = a[r * m + c] / a[c * m + c];
            a[r * m + c] = f;
            for k in c + 1..m {
                a[r * m + k] -= f * a[c * m + k];
            }
        }
    }
}

/// `b <- A^-1 b` with the factors of [`lu_in_place`] (`b[0] / a[0]` when
/// m = 1, as Sherman-Morrison has it).
pub fn lu_solve(lu: &[f64], m: usize, pivots: &[usize], b: &mut [f64]) {
    if m == 1 {
        b[0] /= lu[0];
        return;
    }
    // P b first (the factors' rows were swapped whole), then L y = P b.
    for (c, &p) in pivots.iter().enumerate() {
        b.swap(c, p);
    }
    for c in 0..m {
        for r in c + 1..m {
            b[r] -= lu[r * m + c] * b[c];
        }
    }
    for c in (0..m).rev() {
        let tail: f64 = (c + 1..m).map(|k| lu[c * m + k] * b[k]).sum();
        b[c] = (b[c] - tail) / lu[c * m + c];
    }
}
