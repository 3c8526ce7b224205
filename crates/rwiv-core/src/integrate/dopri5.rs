//! Dormand-Prince 5(4) with FSAL, Hairer's PI step-size controller and the
//! 4th-order continuous extension.
//!
//! Reference: E. Hairer, S. P. Norsett, G. Wanner, *Solving Ordinary Differential
//! Equations I*, 2nd ed., Springer 1993, Section II.4 (Table 5.2, the method) and
//! II.6 (dense output), and the authors' Fortran code DOPRI5 (step-size control
//! with the PI stabilisation of Section IV.2, starting step of Section II.4). The
//! counts of steps and evaluations match that code's (checked against the
//! `ode_solvers` crate, a port of it, in the tests).

use super::{
    INTERRUPT_POLL_STEPS, Observation, OdeSystem, PROJECTION_AFTER_STEPS, SolverOptions, Stats,
    StepControl, observe_start,
};
use crate::error::IntegrateError;

/// A Butcher tableau with an embedded error estimate and a dense-output row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tableau {
    /// Nodes `c_i`.
    pub c: [f64; 7],
    /// Stage coefficients `a_ij` (row i for stage i, lower triangular).
    pub a: [[f64; 6]; 7],
    /// Error weights `e_i = b_i - b*_i` (5th minus 4th order).
    pub e: [f64; 7],
    /// Dense-output weights `d_i` of Hairer's continuous extension.
    pub d: [f64; 7],
}

/// The Dormand-Prince 5(4) coefficients (Hairer, Norsett, Wanner I, Table II.5.2).
/// Row 7 of `a` equals the 5th-order weights `b` (FSAL).
pub const TABLEAU: Tableau = Tableau {
    c: [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0],
    a: [
        [0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
        [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
        [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
        [
            19372.0 / 6561.0,
            -25360.0 / 2187.0,
            64448.0 / 6561.0,
            -212.0 / 729.0,
            0.0,
            0.0,
        ],
        [
            9017.0 / 3168.0,
            -355.0 / 33.0,
            46732.0 / 5247.0,
            49.0 / 176.0,
            -5103.0 / 18656.0,
            0.0,
        ],
        [
            35.0 / 384.0,
            0.0,
            500.0 / 1113.0,
            125.0 / 192.0,
            -2187.0 / 6784.0,
            11.0 / 84.0,
        ],
    ],
    e: [
        71.0 / 57600.0,
        0.0,
        -71.0 / 16695.0,
        71.0 / 1920.0,
        -17253.0 / 339200.0,
        22.0 / 525.0,
        -1.0 / 40.0,
    ],
    d: [
        -12715105075.0 / 11282082432.0,
        0.0,
        87487479700.0 / 32700410799.0,
        -10690763975.0 / 1880347072.0,
        701980252875.0 / 199316789632.0,
        -1453857185.0 / 822651844.0,
        69997945.0 / 29380423.0,
    ],
};

/// Safety factor on the optimal step (DOPRI5 `SAFE`).
pub(crate) const SAFETY: f64 = 0.9;
/// Smallest step-size factor (DOPRI5 `FAC1`).
pub(crate) const FAC_MIN: f64 = 0.2;
/// Largest step-size factor (DOPRI5 `FAC2`).
pub(crate) const FAC_MAX: f64 = 10.0;
/// PI stabilisation (DOPRI5 `BETA`).
pub(crate) const BETA: f64 = 0.04;
/// Order used in the error exponent (`1/5`) and the starting step.
const ORDER: f64 = 5.0;
/// Consecutive non-finite trial steps tolerated (each shrinks `h` by `FAC_MIN`)
/// before the state is declared non-finite.
const MAX_NON_FINITE_TRIALS: u32 = 40;

/// The seven stage slices of the flat stage buffer.
#[inline]
#[allow(clippy::type_complexity)]
fn stages(k: &[f64], n: usize) -> (&[f64], &[f64], &[f64], &[f64], &[f64], &[f64], &[f64]) {
    let (k1, r) = k.split_at(n);
    let (k2, r) = r.split_at(n);
    let (k3, r) = r.split_at(n);
    let (k4, r) = r.split_at(n);
    let (k5, r) = r.split_at(n);
    let (k6, k7) = r.split_at(n);
    (k1, k2, k3, k4, k5, k6, &k7[..n])
}

fn all_finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// The buffers of one integration, allocated once.
struct Work {
    n: usize,
    /// The seven stages contiguously: stage j is `k[j*n..(j+1)*n]`.
    k: Vec<f64>,
    /// The 5th-order solution at the end of the step.
    y1: Vec<f64>,
    /// A stage state, then the dense output.
    ytmp: Vec<f64>,
}

impl Work {
    fn new(n: usize) -> Self {
        Work {
            n,
            k: vec![0.0; 7 * n],
            y1: vec![0.0; n],
            ytmp: vec![0.0; n],
        }
    }

    /// Stages 2..7 of a step of size `h` from `(x, y)`; stage 7 is evaluated at
    /// the 5th-order solution `y1` (FSAL). Each stage is `y + sum_j (h k_j) a_sj`,
    /// one vectorisable pass per term.
    fn stages<S: OdeSystem + ?Sized>(&mut self, sys: &mut S, x: f64, h: f64, y: &[f64]) {
        let n = self.n;
        for s in 1..7 {
            let (done, rest) = self.k.split_at_mut(s * n);
            let dst = if s == 6 { &mut self.y1 } else { &mut self.ytmp };
            dst.copy_from_slice(y);
            for (kj, &a) in done.chunks_exact(n).zip(&TABLEAU.a[s]) {
                if a != 0.0 {
                    for (d, &kv) in dst.iter_mut().zip(kj) {
                        *d += kv * h * a;
                    }
                }
            }
            sys.rhs(x + TABLEAU.c[s] * h, dst, &mut rest[..n]);
        }
    }

    /// Scaled RMS norm of the embedded error estimate `h sum_j e_j k_j`.
    fn error_norm(&self, h: f64, y: &[f64], opts: &SolverOptions) -> f64 {
        let e = &TABLEAU.e;
        let (k1, _, k3, k4, k5, k6, k7) = stages(&self.k, self.n);
        let mut acc = 0.0;
        for i in 0..self.n {
            let ei = k1[i] * e[0]
                + k3[i] * e[2]
                + k4[i] * e[3]
                + k5[i] * e[4]
                + k6[i] * e[5]
                + k7[i] * e[6];
            let sk = opts.atol + opts.rtol * y[i].abs().max(self.y1[i].abs());
            let r = ei * h / sk;
            acc += r * r;
        }
        (acc / self.n as f64).sqrt()
    }

    /// Hairer's 4th-order continuous extension at `x + theta h` into `ytmp`.
    fn dense_output(&mut self, h: f64, theta: f64, y: &[f64]) {
        let theta1 = 1.0 - theta;
        let (k1, _, k3, k4, k5, k6, k7) = stages(&self.k, self.n);
        let d = &TABLEAU.d;
        for i in 0..self.n {
            let ydiff = self.y1[i] - y[i];
            let bspl = h * k1[i] - ydiff;
            let r4 = ydiff - h * k7[i] - bspl;
            let r5 = h
                * (d[0] * k1[i]
                    + d[2] * k3[i]
                    + d[3] * k4[i]
                    + d[4] * k5[i]
                    + d[5] * k6[i]
                    + d[6] * k7[i]);
            self.ytmp[i] = y[i] + theta * (ydiff + theta1 * (bspl + theta * (r4 + theta1 * r5)));
        }
    }

    /// Accepts the step: FSAL (stage 7 becomes stage 1) and `y = y1`.
    fn advance(&mut self, y: &mut [f64]) {
        let n = self.n;
        self.k.copy_within(6 * n..7 * n, 0);
        y.copy_from_slice(&self.y1);
    }
}

/// Hairer's PI step-size controller (DOPRI5 with the `BETA` stabilisation).
struct Controller {
    expo1: f64,
    /// `1 / fac_min`.
    facc1: f64,
    /// `1 / fac_max`.
    facc2: f64,
    fac_old: f64,
    safety: f64,
    beta: f64,
}

impl Controller {
    fn new(opts: &SolverOptions) -> Self {
        Controller {
            expo1: 1.0 / ORDER - opts.beta * 0.75,
            facc1: 1.0 / opts.fac_min,
            facc2: 1.0 / opts.fac_max,
            fac_old: 1e-4,
            safety: opts.safety,
            beta: opts.beta,
        }
    }

    /// `(err^expo1, the step proposed after an accepted step)`.
    fn propose(&self, err: f64, h: f64) -> (f64, f64) {
        let fac11 = err.powf(self.expo1);
        // fac11 * fac_old^-beta (Hairer's Fortran divides by fac_old^beta; the
        // product is what the ode_solvers port computes, which lets the tests pin
        // step counts against it exactly).
        let fac =
            (fac11 * self.fac_old.powf(-self.beta) / self.safety).clamp(self.facc2, self.facc1);
        (fac11, h / fac)
    }

    /// The step after a rejection.
    fn after_reject(&self, fac11: f64, h: f64) -> f64 {
        h / self.facc1.min(fac11 / self.safety)
    }

    fn accepted(&mut self, err: f64) {
        self.fac_old = err.max(1e-4);
    }
}

/// Refuses a step that cannot be taken: too many steps (spent, or projected from
/// the average step so far), or a step below what floating point resolves at
/// `x` (a blow-up if it shrank on non-finite trials).
pub(super) fn check_step(
    (t0, t_end): (f64, f64),
    x: f64,
    h: f64,
    n_step: u64,
    non_finite_trials: u32,
    opts: &SolverOptions,
) -> Result<(), IntegrateError> {
    if n_step >= opts.max_steps {
        return Err(IntegrateError::MaxStepsExceeded {
            time: x,
            max_steps: opts.max_steps,
        });
    }
    if n_step >= PROJECTION_AFTER_STEPS && n_step % 1024 == 0 {
        // Steps at the pace so far, plus the rest at the current step (the
        // larger of the two kinds of evidence that the budget suffices).
        let pace = n_step as f64 * (t_end - t0) / (x - t0).max(f64::MIN_POSITIVE);
        let at_current = n_step as f64 + (t_end - x) / h.abs().max(f64::MIN_POSITIVE);
        let projected = pace.min(at_current);
        if projected > opts.max_steps as f64 {
            return Err(IntegrateError::StepCollapse {
                time: x,
                step: h,
                projected,
                max_steps: opts.max_steps,
            });
        }
    }
    if 0.1 * h.abs() <= x.abs() * f64::EPSILON || h <= 0.0 {
        // Shrinking because the trial states overflowed is a blow-up, not stiffness.
        if non_finite_trials > 0 {
            return Err(IntegrateError::NonFiniteState { time: x });
        }
        return Err(IntegrateError::StepSizeTooSmall { time: x, step: h });
    }
    Ok(())
}

/// The first stage at `t0` (checked finite) and the first step: fixed, given,
/// or Hairer's estimate (one extra evaluation).
fn start<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t0: f64,
    y: &[f64],
    work: &mut Work,
    opts: &SolverOptions,
    h_max: f64,
    stats: &mut Stats,
) -> Result<f64, IntegrateError> {
    let n = work.n;
    sys.rhs(t0, y, &mut work.k[..n]);
    stats.n_rhs += 1;
    if !all_finite(&work.k[..n]) || !all_finite(y) {
        return Err(IntegrateError::NonFiniteState { time: t0 });
    }
    Ok(match (opts.step_control, opts.initial_step) {
        (StepControl::Fixed(hf), _) => hf,
        (StepControl::Adaptive, Some(h0)) => h0.min(h_max),
        (StepControl::Adaptive, None) => {
            let (f0, rest) = work.k.split_at_mut(n);
            let h0 = initial_step(sys, t0, y, f0, &mut rest[..n], &mut work.ytmp, opts, h_max);
            stats.n_rhs += 1;
            h0
        }
    })
}

/// Integrates `sys` from `t0` to `t_end`, starting from `y` and leaving the final
/// state in `y`.
///
/// `observe(t, y(t))` is called once for each time in `t_out` (sorted, within
/// `[t0, t_end]`), with `y(t)` from the 4th-order dense output (exact at `t0`).
///
/// Buffers are allocated once here; the step loop allocates nothing.
///
/// # Errors
/// [`IntegrateError::StepSizeTooSmall`], [`IntegrateError::MaxStepsExceeded`] and
/// [`IntegrateError::NonFiniteState`], each with the time reached, or
/// [`IntegrateError::InvalidRequest`] for inconsistent arguments.
///
/// # Example
/// ```
/// use rwiv_core::integrate::{dopri5, OdeSystem, SolverOptions};
/// struct Decay;
/// impl OdeSystem for Decay {
///     fn dim(&self) -> usize { 1 }
///     fn rhs(&mut self, _t: f64, y: &[f64], dy: &mut [f64]) { dy[0] = -y[0]; }
/// }
/// let mut y = [1.0];
/// let stats = dopri5(&mut Decay, 0.0, &mut y, 1.0, &[], &SolverOptions::default(), |_, _| {})
///     .unwrap();
/// assert!((y[0] - (-1.0f64).exp()).abs() < 1e-7);
/// assert!(stats.n_accepted > 0);
/// ```
pub fn dopri5<S: OdeSystem + ?Sized, R>(
    sys: &mut S,
    t0: f64,
    y: &mut [f64],
    t_end: f64,
    t_out: &[f64],
    opts: &SolverOptions,
    mut observe: impl FnMut(f64, &[f64]) -> R,
) -> Result<Stats, IntegrateError>
where
    R: Observation,
{
    let n = sys.dim();
    check_request(n, t0, y, t_end, t_out, opts)?;
    let h_max = opts.max_step.unwrap_or(t_end - t0).min(t_end - t0);
    let fixed = matches!(opts.step_control, StepControl::Fixed(_));
    let mut work = Work::new(n);
    let mut stats = Stats::default();
    let mut ctrl = Controller::new(opts);

    let mut out_idx = observe_start(t0, y, t_out, &mut observe)?;
    let mut h = start(sys, t0, y, &mut work, opts, h_max, &mut stats)?;

    let mut x = t0;
    let (mut reject, mut last) = (false, false);
    let mut n_step: u64 = 0;
    let mut non_finite_trials = 0;
    loop {
        check_step((t0, t_end), x, h, n_step, non_finite_trials, opts)?;
        if n_step % INTERRUPT_POLL_STEPS == 0 && sys.interrupted() {
            return Err(IntegrateError::Interrupted { time: x });
        }
        if x + 1.01 * h - t_end > 0.0 {
            h = t_end - x;
            last = true;
        }
        n_step += 1;
        work.stages(sys, x, h, y);
        stats.n_rhs += 6;
        let err = work.error_norm(h, y, opts);

        if fixed {
            if !err.is_finite() || !all_finite(&work.y1) {
                return Err(IntegrateError::NonFiniteState { time: x + h });
            }
        } else if !err.is_finite() {
            // A trial step that overflowed: shrink hard and retry; a state that stays
            // non-finite for ever smaller steps has really blown up.
            non_finite_trials += 1;
            if non_finite_trials > MAX_NON_FINITE_TRIALS {
                return Err(IntegrateError::NonFiniteState { time: x });
            }
            if stats.n_accepted >= 1 {
                stats.n_rejected += 1;
            }
            h *= opts.fac_min;
            reject = true;
            last = false;
            continue;
        }
        non_finite_trials = 0;

        let (fac11, mut h_new) = ctrl.propose(err, h);
        if fixed || err <= 1.0 {
            ctrl.accepted(err);
            stats.n_accepted += 1;
            let x_new = x + h;
            // Dense output for every requested time in (x, x + h].
            while out_idx < t_out.len() && (t_out[out_idx] <= x_new || last) {
                work.dense_output(h, (t_out[out_idx] - x) / h, y);
                observe(t_out[out_idx], &work.ytmp).verdict()?;
                out_idx += 1;
            }
            work.advance(y);
            x = if last { t_end } else { x_new };
            if last {
                return Ok(stats);
            }
            h_new = match opts.step_control {
                StepControl::Fixed(hf) => hf,
                StepControl::Adaptive if reject => h_new.min(h_max).min(h),
                StepControl::Adaptive => h_new.min(h_max),
            };
            reject = false;
        } else {
            h_new = ctrl.after_reject(fac11, h);
            reject = true;
            last = false;
            if stats.n_accepted >= 1 {
                stats.n_rejected += 1;
            }
        }
        h = h_new;
    }
}

pub(super) fn check_request(
    n: usize,
    t0: f64,
    y: &[f64],
    t_end: f64,
    t_out: &[f64],
    opts: &SolverOptions,
) -> Result<(), IntegrateError> {
    let bad = |m: String| Err(IntegrateError::InvalidRequest(m));
    if y.len() != n {
        return bad(format!("state has length {}, the system {n}", y.len()));
    }
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return bad(format!(
            "end time {t_end} must be finite and after the start {t0}"
        ));
    }
    if !(opts.rtol.is_finite() && opts.rtol > 0.0) {
        return bad(format!("rtol = {} must be finite and > 0", opts.rtol));
    }
    if !(opts.atol.is_finite() && opts.atol > 0.0) {
        return bad(format!("atol = {} must be finite and > 0", opts.atol));
    }
    if let StepControl::Fixed(h) = opts.step_control {
        if !(h.is_finite() && h > 0.0) {
            return bad(format!("fixed step {h} must be finite and > 0"));
        }
    }
    if let Some(h) = opts.max_step {
        if !(h.is_finite() && h > 0.0) {
            return bad(format!("max_step = {h} must be finite and > 0"));
        }
    }
    if t_out.windows(2).any(|w| w[1] < w[0]) || t_out.iter().any(|&t| !(t >= t0 && t <= t_end)) {
        return bad(format!(
            "output times must be sorted within [{t0}, {t_end}]"
        ));
    }
    Ok(())
}

/// Hairer's starting step (DOPRI5 `HINIT`): one extra evaluation of `f`.
#[allow(clippy::too_many_arguments)]
fn initial_step<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t0: f64,
    y: &[f64],
    f0: &[f64],
    f1: &mut [f64],
    ytmp: &mut [f64],
    opts: &SolverOptions,
    h_max: f64,
) -> f64 {
    let mut dnf = 0.0;
    let mut dny = 0.0;
    for i in 0..y.len() {
        let sk = opts.atol + opts.rtol * y[i].abs();
        dnf += (f0[i] / sk).powi(2);
        dny += (y[i] / sk).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max);
    for i in 0..y.len() {
        ytmp[i] = y[i] + h * f0[i];
    }
    sys.rhs(t0 + h, ytmp, f1);
    let mut der2 = 0.0;
    for i in 0..y.len() {
        let sk = opts.atol + opts.rtol * y[i].abs();
        der2 += ((f1[i] - f0[i]) / sk).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 {
        (h.abs() * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(1.0 / ORDER)
    };
    let h = (100.0 * h.abs()).min(h1).min(h_max);
    if h.is_finite() && h > 0.0 {
        h
    } else {
        1e-6f64.min(h_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tableau_is_consistent() {
        let tb = TABLEAU;
        for i in 0..7 {
            let row: f64 = tb.a[i].iter().sum();
            assert!((row - tb.c[i]).abs() < 1e-15, "row {i}");
        }
        let b: f64 = tb.a[6].iter().sum();
        assert!((b - 1.0).abs() < 1e-15);
        let e: f64 = tb.e.iter().sum();
        assert!(e.abs() < 1e-16);
    }
}
