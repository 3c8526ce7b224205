//! Semi-active control: a magnetorheological (MR) damper between the cable
//! and the ground, and the laws that choose its command.
//!
//! The damper's force follows the modified Bouc-Wen model of Spencer, Dyke,
//! Sain and Carlson (1997) or a Bingham model (friction plus viscous); both
//! have coefficients linear in the filtered command `u`, `u' = -eta (u - v)`,
//! and `0 <= v <= V_max` is what a law chooses. A semi-active damper can only
//! resist the motion of its own piston: whatever the law, it never puts net
//! energy into the cable (the tests check it at every galloping speed).
//!
//! The device's own states, appended after the plant's: the states of the
//! controller whose force the clipped-optimal law clips (an observer's
//! estimate; none for full-state feedback), then `y` and `z` (Bouc-Wen only),
//! `u`, and `E`, the energy the damper has taken out of the cable
//! (`E' = -f x'`, `f` its force on the cable and `x'` the cable's velocity at
//! the damper), counted from the static state at rest: `E(0)` is what the
//! start's perturbation stored in the springs ([`MrModel::spring_energy`]).

use serde::Serialize;

use std::sync::OnceLock;

use crate::cable::{CablePoint, Dashpot};
use crate::device::{Device, LinearPart, Linearization, LocalJacobian, LtiBlock};
use crate::error::{Num, ParamError, RwivError};
use crate::layout::StateLayout;
use crate::params::{BoucWenParams, MrModelKind, SemiactiveLaw, SemiactiveParams};
use crate::system::CableRivuletModel;
use crate::taut_string::taut_string_frequency_hz;

use super::design::design_controller;
use super::law::ActiveController;
use super::passive::krenk_optimal_coefficient;

/// The modified Bouc-Wen damper (Spencer et al. 1997, Eqs. 11-14), with its
/// force parameters in SI units (already scaled).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoucWen {
    /// The parameters.
    pub p: BoucWenParams,
}

/// A Bingham damper: `F = f_c(u) tanh(x' / v_s) + c0(u) x'`, each
/// coefficient linear in `u` (Stanway et al. 1987; Spencer et al. 1997,
/// Eq. 1, with the sign function smoothed over `v_s` so that an adaptive
/// integrator can step through the velocity's reversals).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bingham {
    /// `f_c` at `u = 0` \[N\].
    pub fc_a: f64,
    /// `df_c/du` \[N/V\].
    pub fc_b: f64,
    /// `c0` at `u = 0` \[N s/m\].
    pub c0_a: f64,
    /// `dc0/du` \[N s/(m V)\].
    pub c0_b: f64,
    /// `v_s` \[m/s\].
    pub smoothing: f64,
}

/// The damper's force model, with the command filter shared by both.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MrModel {
    BoucWen(BoucWen),
    Bingham(Bingham),
}

/// What the model needs at one instant: the stroke `x` (from the installed
/// position), its velocity, the hysteresis states and the filtered command.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MrState {
    pub x: f64,
    pub x_dot: f64,
    pub y: f64,
    pub z: f64,
    pub u: f64,
}

/// The partial derivatives of the model's rates and force at an [`MrState`],
/// each with respect to `[x, x', y, z, u]` in that order.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MrPartials {
    /// Of `y'`.
    pub y_dot: [f64; 5],
    /// Of `z'`.
    pub z_dot: [f64; 5],
    /// Of the force `F` (the cable feels `-F`).
    pub force: [f64; 5],
}

/// The model's rates and force at an [`MrState`].
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct MrRates {
    pub y_dot: f64,
    pub z_dot: f64,
    /// The force the damper resists with, `F` of the model without the
    /// accumulator's preload (`c1 y' + k1 x`): the cable feels `-F`.
    pub force: f64,
}

/// The cycles and samples a cycle of [`equivalent_linearization`]'s run.
const EQUIVALENT_CYCLES: usize = 4;
const EQUIVALENT_PER_CYCLE: usize = 2000;

impl BoucWen {
    /// The two parts of the hysteresis's largest rate \[1/s\] under
    /// `motion`: `2 (gamma + beta) z_max X omega` and `A omega`.
    fn rate_parts(&self, motion: &Stroke) -> (f64, f64) {
        let w = 2.0 * std::f64::consts::PI * motion.frequency_hz;
        (
            2.0 * (self.p.gamma + self.p.beta) * self.z_max() * motion.amplitude_m * w,
            self.p.a * w,
        )
    }

    /// `(alpha, c0, c1)` at command `u`.
    #[inline]
    fn coefficients(&self, u: f64) -> (f64, f64, f64) {
        let p = &self.p;
        (
            p.alpha_a + p.alpha_b * u,
            p.c0_a + p.c0_b * u,
            p.c1_a + p.c1_b * u,
        )
    }

    /// `z`'s bound from any start inside it: `(A / (gamma + beta))^(1/n)`.
    pub fn z_max(&self) -> f64 {
        let p = &self.p;
        (p.a / (p.gamma + p.beta)).powf(1.0 / p.n)
    }

    /// Spencer et al.'s Eqs. 11-13 at `s`.
    #[inline]
    fn rates(&self, s: &MrState) -> MrRates {
        let p = &self.p;
        let (alpha, c0, c1) = self.coefficients(s.u);
        let y_dot = (alpha * s.z + c0 * s.x_dot + p.k0 * (s.x - s.y)) / (c0 + c1);
        let v = s.x_dot - y_dot;
        let az = s.z.abs();
        // |z|^(n-1): the published n = 2 without a power.
        let zn1 = if p.n == 2.0 { az } else { az.powf(p.n - 1.0) };
        let z_dot = -p.gamma * v.abs() * s.z * zn1 - p.beta * v * zn1 * az + p.a * v;
        MrRates {
            y_dot,
            z_dot,
            force: c1 * y_dot + p.k1 * s.x,
        }
    }

    /// The partial derivatives of [`BoucWen::rates`] at `s` (for the implicit
    /// method's Jacobian; `|x' - y'|` is differentiated as `sign * (x' - y')`).
    pub fn partials(&self, s: &MrState) -> MrPartials {
        let p = &self.p;
        let (alpha, c0, c1) = self.coefficients(s.u);
        let den = c0 + c1;
        let y_dot = (alpha * s.z + c0 * s.x_dot + p.k0 * (s.x - s.y)) / den;
        // d y' / d [x, x', y, z, u].
        let dy = [
            p.k0 / den,
            c0 / den,
            -p.k0 / den,
            alpha / den,
            (p.alpha_b * s.z + p.c0_b * s.x_dot - y_dot * (p.c0_b + p.c1_b)) / den,
        ];
        let v = s.x_dot - y_dot;
        let az = s.z.abs();
        let (zn1, zn) = if p.n == 2.0 {
            (az, az * az)
        } else {
            (az.powf(p.n - 1.0), az.powf(p.n))
        };
        // z' = -gamma |v| z |z|^(n-1) - beta v |z|^n + A v.
        let dz_dv = -p.gamma * v.signum() * s.z * zn1 - p.beta * zn + p.a;
        let dz_dz = -p.n * zn1 * (p.gamma * v.abs() + p.beta * v * s.z.signum());
        let mut dz = [0.0; 5];
        for q in 0..5 {
            let dv = f64::from(u8::from(q == 1)) - dy[q];
            dz[q] = dz_dv * dv;
        }
        dz[3] += dz_dz;
        let mut df = [0.0; 5];
        for q in 0..5 {
            df[q] = c1 * dy[q];
        }
        df[0] += p.k1;
        df[4] += p.c1_b * y_dot;
        MrPartials {
            y_dot: dy,
            z_dot: dz,
            force: df,
        }
    }

    /// The same model with every force parameter (`alpha`, `c0`, `c1`,
    /// `k0`, `k1`) times `s`: `y` and `z` move exactly as before (their
    /// equations are homogeneous in these), so the force is `s` times the
    /// force.
    pub fn scaled(&self, s: f64) -> BoucWen {
        let p = self.p;
        BoucWen {
            p: BoucWenParams {
                alpha_a: s * p.alpha_a,
                alpha_b: s * p.alpha_b,
                c0_a: s * p.c0_a,
                c0_b: s * p.c0_b,
                c1_a: s * p.c1_a,
                c1_b: s * p.c1_b,
                k0: s * p.k0,
                k1: s * p.k1,
                ..p
            },
        }
    }

    /// A bound on `|F|` at command `V_max`, stroke `x`, internal stroke `y`
    /// and velocity `x'`, for `|z| <= z_max`:
    /// `alpha z_max + c0 |x'| + k0 |x - y| + k1 |x|` (from `F = c1 y' + k1 x`
    /// with `c1 / (c0 + c1) <= 1`). The damper's capacity at that motion.
    pub fn capacity(&self, x: f64, y: f64, x_dot: f64) -> f64 {
        let p = &self.p;
        let (alpha, c0, _) = self.coefficients(p.v_max);
        alpha * self.z_max() + c0 * x_dot.abs() + p.k0 * (x - y).abs() + p.k1 * x.abs()
    }
}

impl Bingham {
    /// The Bingham damper that follows `bw`'s post-yield branch at `u = 0`
    /// and at `u = V_max` (each coefficient linear between them): at large
    /// velocity `z = +-z_max` and `y'` tends to `(alpha z + c0 x')/(c0 + c1)`,
    /// so `F -> c1/(c0 + c1) (alpha z_max sign(x') + c0 x')`.
    pub fn post_yield_of(bw: &BoucWen, smoothing: f64) -> Bingham {
        let zm = bw.z_max();
        let branch = |u: f64| {
            let (alpha, c0, c1) = bw.coefficients(u);
            let r = c1 / (c0 + c1);
            (r * alpha * zm, r * c0)
        };
        let (f0, c0) = branch(0.0);
        let (f1, c1) = branch(bw.p.v_max);
        let vm = bw.p.v_max;
        Bingham {
            fc_a: f0,
            fc_b: (f1 - f0) / vm,
            c0_a: c0,
            c0_b: (c1 - c0) / vm,
            smoothing,
        }
    }

    #[inline]
    fn force(&self, s: &MrState) -> f64 {
        let fc = self.fc_a + self.fc_b * s.u;
        let c0 = self.c0_a + self.c0_b * s.u;
        fc * (s.x_dot / self.smoothing).tanh() + c0 * s.x_dot
    }

    /// `dF/dx'` and `dF/du` at `s`.
    fn partials(&self, s: &MrState) -> (f64, f64) {
        let fc = self.fc_a + self.fc_b * s.u;
        let c0 = self.c0_a + self.c0_b * s.u;
        let th = (s.x_dot / self.smoothing).tanh();
        (
            fc * (1.0 - th * th) / self.smoothing + c0,
            self.fc_b * th + self.c0_b * s.x_dot,
        )
    }
}

/// The command filter's rate and the largest command, shared by the models.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandFilter {
    /// `eta` \[1/s\].
    pub eta: f64,
    /// `V_max` \[V\].
    pub v_max: f64,
}

impl MrModel {
    /// The model of `p` with its force scaled to the capacity (see
    /// [`force_scale`]).
    ///
    /// # Errors
    /// As [`force_scale`].
    pub fn of(p: &SemiactiveParams, natural_frequency_hz: f64) -> Result<MrModel, ParamError> {
        let lab = BoucWen { p: p.bouc_wen };
        let bw = lab.scaled(force_scale(&lab, p, natural_frequency_hz)?);
        Ok(match p.model {
            MrModelKind::BoucWen => MrModel::BoucWen(bw),
            MrModelKind::Bingham => {
                MrModel::Bingham(Bingham::post_yield_of(&bw, p.bingham_smoothing_mps))
            }
        })
    }

    /// The energy \[J\] its springs hold at stroke `x` and internal
    /// displacement `y`: `k0 (x - y)^2 / 2 + k1 x^2 / 2` for Bouc-Wen (the
    /// accumulator's preload taken at installation), none for Bingham.
    pub fn spring_energy(&self, x: f64, y: f64) -> f64 {
        match self {
            MrModel::BoucWen(b) => 0.5 * b.p.k0 * (x - y).powi(2) + 0.5 * b.p.k1 * x * x,
            MrModel::Bingham(_) => 0.0,
        }
    }

    /// Own hysteresis states (`y`, `z` for Bouc-Wen; none for Bingham).
    pub fn hysteresis_states(&self) -> usize {
        match self {
            MrModel::BoucWen(_) => 2,
            MrModel::Bingham(_) => 0,
        }
    }

    /// The rates and force at `s`.
    #[inline]
    pub fn rates(&self, s: &MrState) -> MrRates {
        match self {
            MrModel::BoucWen(b) => b.rates(s),
            MrModel::Bingham(b) => MrRates {
                force: b.force(s),
                ..MrRates::default()
            },
        }
    }

    /// The largest force it can give at this motion (at `V_max`).
    pub fn capacity(&self, s: &MrState, v_max: f64) -> f64 {
        match self {
            MrModel::BoucWen(b) => b.capacity(s.x, s.y, s.x_dot),
            MrModel::Bingham(b) => {
                (b.fc_a + b.fc_b * v_max) + (b.c0_a + b.c0_b * v_max) * s.x_dot.abs()
            }
        }
    }

    /// Its parameters by name in SI units (the Bouc-Wen set, or the Bingham
    /// one), for reports.
    pub fn named(&self) -> Vec<(&'static str, f64)> {
        match self {
            MrModel::BoucWen(b) => b.p.named().to_vec(),
            MrModel::Bingham(b) => vec![
                ("fc_a", b.fc_a),
                ("fc_b", b.fc_b),
                ("c0_a", b.c0_a),
                ("c0_b", b.c0_b),
                ("smoothing_velocity", b.smoothing),
            ],
        }
    }
}

/// The factor `s` on the laboratory damper's force parameters that makes
/// its largest force at `V_max`, under a sinusoidal stroke of velocity
/// amplitude `reference_velocity_mps` at the cable's first natural
/// frequency, equal to `max_force_n`. Exact in one evaluation: the force is
/// linear in `s` ([`BoucWen::scaled`]).
///
/// # Errors
/// A [`ParamError`] on `semiactive.max_force_n` when the laboratory damper
/// gives no finite force there (a set of parameters without force).
pub fn force_scale(
    lab: &BoucWen,
    p: &SemiactiveParams,
    frequency_hz: f64,
) -> Result<f64, ParamError> {
    let omega = 2.0 * std::f64::consts::PI * frequency_hz;
    let motion = Stroke {
        amplitude_m: p.reference_velocity_mps / omega,
        frequency_hz,
        command_v: lab.p.v_max,
    };
    let filter = CommandFilter {
        eta: lab.p.eta,
        v_max: lab.p.v_max,
    };
    // The scaling run resolves the hysteresis's rate: parameters that make it
    // too fast are refused by name before minutes are spent on them.
    let model = MrModel::BoucWen(*lab);
    let steps = (EQUIVALENT_CYCLES * EQUIVALENT_PER_CYCLE) as f64
        * substep_count(
            &model,
            filter.eta,
            &motion,
            EQUIVALENT_PER_CYCLE,
            DERIVED_STEP,
        );
    if steps > MAX_STROKE_STEPS {
        let (hysteresis, elastic) = lab.rate_parts(&motion);
        let (field, value) = if elastic >= hysteresis {
            ("semiactive.bouc_wen.a", lab.p.a)
        } else {
            ("semiactive.bouc_wen.gamma", lab.p.gamma)
        };
        return Err(ParamError::number(
            field,
            value,
            &format!(
                "makes the hysteresis too fast to scale the force: at the reference stroke its rate is {:.1e} 1/s (gamma = {}, beta = {}, a = {}, n = {}), and the scaling run would take {steps:.1e} integration steps, more than {MAX_STROKE_STEPS:.0e}",
                hysteresis + elastic,
                Num(lab.p.gamma),
                Num(lab.p.beta),
                Num(lab.p.a),
                Num(lab.p.n)
            ),
        ));
    }
    // The steady cycle's peak (the last of the equivalent damper's four).
    let peak = equivalent_linearization(&model, filter, &motion).peak_force_n;
    let s = p.max_force_n / peak;
    if s.is_finite() && s > 0.0 {
        Ok(s)
    } else {
        Err(ParamError::number(
            "semiactive.max_force_n",
            p.max_force_n,
            &format!(
                "cannot be reached: semiactive.bouc_wen gives a peak force of {} N at V_max and the reference stroke",
                Num(peak)
            ),
        ))
    }
}

/// A prescribed sinusoidal stroke `x = X sin(2 pi f t)` at a constant
/// command, the standard test of an MR damper.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    /// `X` \[m\].
    pub amplitude_m: f64,
    /// `f` \[Hz\].
    pub frequency_hz: f64,
    /// `v` \[V\] (the filter starts at it).
    pub command_v: f64,
}

impl Stroke {
    /// `(x, x')` at `t`.
    pub fn at(&self, t: f64) -> (f64, f64) {
        let w = 2.0 * std::f64::consts::PI * self.frequency_hz;
        let (s, c) = (w * t).sin_cos();
        (self.amplitude_m * s, self.amplitude_m * w * c)
    }
}

/// The law as it runs: the command it chooses at each instant.
#[derive(Debug, Clone)]
pub enum RunningLaw {
    /// A constant command \[V\] (passive-off, passive-on).
    Constant(f64),
    /// Clip the force `controller` demands.
    ClippedOptimal(Box<ActiveController>),
    /// Clip `f_c = -c x' - k x` at the damper.
    ClippedViscous {
        /// `c` \[N s/m\].
        coefficient: f64,
        /// `k` \[N/m\] (negative).
        stiffness: f64,
    },
}

/// An MR damper with its law, on a cable.
#[derive(Debug, Clone)]
pub struct MrDamper {
    /// The force model.
    pub model: MrModel,
    /// The command filter.
    pub filter: CommandFilter,
    /// The law.
    pub law: RunningLaw,
    /// `P_max` \[W\] at `V_max`.
    pub power_at_max_w: f64,
    point: CablePoint,
    /// The cable's static displacement at the damper (the stroke's origin).
    static_x: f64,
    layout: StateLayout,
    /// Own states before the damper's: the clipped controller's.
    controller_states: usize,
    /// `F_max` \[N\]: the switch's force floor is 1 % of it.
    capacity_n: f64,
    /// `delta`, the clipping's switching band on [`switch_argument`]'s `w`.
    switching_band: f64,
    /// The stroke the equivalent linear damper is taken at (constant
    /// commands only; a clipped law has no linear model).
    equivalent_at: Option<Stroke>,
    /// That linear model, made when first asked for (a stroke test).
    linear: OnceLock<Option<Linearization>>,
    description: String,
}

/// The smoothed switch's offset: `H(w)` becomes `smooth_step(w / delta - 3)`,
/// below 0.25 % of `V_max` for `w <= 0` (the damper at rest draws no
/// current) and above 99.75 % for `w >= 6 delta`.
pub const SWITCH_OFFSET: f64 = 3.0;

/// `H(w)` smoothed: `(1 + tanh w) / 2`, within 1e-3 of the step for
/// `|w| > 3.5`. Dyke et al.'s exact switch turns into a sliding mode
/// wherever the desired force lies inside the damper's range (the command
/// chatters between 0 and `V_max` at the rate of the integrator's steps, and
/// an adaptive step collapses); a real controller switches at its sampling
/// rate, and the smoothed switch holds the same force, `f = f_c`, there.
#[inline]
pub fn smooth_step(w: f64) -> f64 {
    0.5 * (1.0 + w.tanh())
}

/// The argument `w` of the clipping `H(w)`: Dyke's `(f_c - f) f` over
/// `max(|f|, floor) max(|f_c|, |f|, floor)`, with `f` the applied force.
/// Its sign is Dyke's; it is `f_c / f - 1` near the sliding surface
/// `f = f_c` (a band relative to the forces, as sharp at 100 N as at 8 kN),
/// near `+-1` wherever `f_c` asks for much more than `f` (on the same way,
/// off the other), and `sign(f_c) f / floor` as `f` passes through zero.
#[inline]
pub fn switch_argument(fc: f64, applied: f64, floor: f64) -> f64 {
    switch_parts(fc, applied, floor).0
}

/// `w` of [`switch_argument`] with its two scales `a = max(|f|, floor)` and
/// `b = max(|f_c|, |f|, floor)` (which its derivative needs).
#[inline]
fn switch_parts(fc: f64, applied: f64, floor: f64) -> (f64, f64, f64) {
    let a = applied.abs().max(floor);
    let b = fc.abs().max(applied.abs()).max(floor);
    ((fc - applied) * applied / (a * b), a, b)
}

/// The names of an MR damper's extra records.
/// (`capacity_n` is the largest force it could give at that instant's
/// motion, at `V_max`: the applied force never exceeds it.)
pub const MR_CHANNELS: [&str; 4] = [
    "command_v",
    "dissipated_energy_j",
    "electrical_power_w",
    "capacity_n",
];

impl MrDamper {
    /// A damper `model` with `law` at `point` of a plant of `layout` whose
    /// static state is `static_state`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        model: MrModel,
        filter: CommandFilter,
        law: RunningLaw,
        power_at_max_w: f64,
        point: CablePoint,
        layout: StateLayout,
        static_state: &[f64],
        description: String,
    ) -> Self {
        let controller_states = match &law {
            RunningLaw::ClippedOptimal(c) => c.states(),
            _ => 0,
        };
        MrDamper {
            model,
            filter,
            law,
            power_at_max_w,
            point,
            static_x: point.interpolate(&static_state[layout.u()]),
            layout,
            controller_states,
            capacity_n: 1.0,
            switching_band: 1.0,
            equivalent_at: None,
            linear: OnceLock::new(),
            description,
        }
    }

    /// Gives a constant-command damper the linear model of its equivalent
    /// damper at `stroke` amplitude and `frequency_hz` (for the linear tools).
    pub fn with_equivalent_at(mut self, stroke_m: f64, frequency_hz: f64) -> Self {
        if let RunningLaw::Constant(v) = self.law {
            self.equivalent_at = Some(Stroke {
                amplitude_m: stroke_m,
                frequency_hz,
                command_v: v,
            });
        }
        self
    }

    /// The equivalent linear damper at the linearisation stroke (`None` for
    /// a clipped law).
    pub fn equivalent(&self) -> Option<EquivalentDamper> {
        self.equivalent_at
            .map(|m| equivalent_linearization(&self.model, self.filter, &m))
    }

    /// The clipping's band `delta` (on [`switch_argument`]'s `w`) and the
    /// capacity whose 1 % is the switch's force floor.
    pub fn with_switching(mut self, capacity_n: f64, band: f64) -> Self {
        self.capacity_n = capacity_n;
        self.switching_band = band;
        self
    }

    /// Index of `u` among the own states (`y`, `z` before it).
    fn u_index(&self) -> usize {
        self.controller_states + self.model.hysteresis_states()
    }

    /// The model's state at this instant.
    #[inline]
    fn state(&self, plant: &[f64], own: &[f64]) -> MrState {
        let l = self.layout;
        let x = self.point.interpolate(&plant[l.u()]) - self.static_x;
        let x_dot = self.point.interpolate(&plant[l.u_dot()]);
        let k = self.controller_states;
        let (y, z) = match self.model {
            MrModel::BoucWen(_) => (own[k], own[k + 1]),
            MrModel::Bingham(_) => (0.0, 0.0),
        };
        MrState {
            x,
            x_dot,
            y,
            z,
            // The driver's current stays in its range: the filter state may
            // step past V_max by the integrator's error where v switches.
            u: own[self.u_index()].clamp(0.0, self.filter.v_max),
        }
    }

    /// The switch's force floor `f0`: 1 % of the capacity.
    #[inline]
    fn switch_floor(&self) -> f64 {
        0.01 * self.capacity_n
    }

    /// The force on the cable the law asks for (`f_c`), or the applied one
    /// for a constant command.
    #[inline]
    fn desired(&self, plant: &[f64], own: &[f64], s: &MrState, applied: f64) -> f64 {
        match &self.law {
            RunningLaw::Constant(_) => applied,
            RunningLaw::ClippedOptimal(c) => {
                let mut f = [0.0];
                // (The gain row is time-invariant: t does not enter.)
                c.demands(0.0, plant, &own[..self.controller_states], &mut f);
                f[0]
            }
            RunningLaw::ClippedViscous {
                coefficient,
                stiffness,
            } => -coefficient * s.x_dot - stiffness * s.x,
        }
    }

    /// The command `v`: constant, or Dyke et al.'s clipping
    /// `V_max H((f_c - f) f)` with `f` the force on the cable, its step
    /// smoothed over `switching_band` (see [`smooth_step`]).
    #[inline]
    fn command(&self, plant: &[f64], own: &[f64], s: &MrState, applied: f64) -> f64 {
        match &self.law {
            RunningLaw::Constant(v) => *v,
            _ => {
                let fc = self.desired(plant, own, s, applied);
                let w = switch_argument(fc, applied, self.switch_floor());
                self.filter.v_max * smooth_step(w / self.switching_band - SWITCH_OFFSET)
            }
        }
    }

    /// `dv/dq` of the command in `q = [x, x', y, z, u]` given `dF/dq`
    /// (`F` the model's force, the cable feels `-F`): zero for a constant
    /// command; through the smoothed switch of [`MrDamper::command`] for a
    /// clipped law, with the desired force's own dependence for the clipped
    /// viscous law (that of clipped-optimal's observer is not local).
    fn command_partials(&self, plant: &[f64], own: &[f64], s: &MrState, df: &[f64; 5]) -> [f64; 5] {
        let dfc: [f64; 5] = match &self.law {
            RunningLaw::Constant(_) => return [0.0; 5],
            RunningLaw::ClippedOptimal(_) => [0.0; 5],
            RunningLaw::ClippedViscous {
                coefficient,
                stiffness,
            } => [-stiffness, -coefficient, 0.0, 0.0, 0.0],
        };
        let applied = -self.model.rates(s).force;
        let fc = self.desired(plant, own, s, applied);
        let floor = self.switch_floor();
        let (w, a, b) = switch_parts(fc, applied, floor);
        let th = (w / self.switching_band - SWITCH_OFFSET).tanh();
        let slope = self.filter.v_max * 0.5 * (1.0 - th * th) / self.switching_band;
        std::array::from_fn(|q| {
            let da = -df[q];
            // The scales' derivatives (zero where the floor holds them).
            let d_a = if a == floor {
                0.0
            } else {
                applied.signum() * da
            };
            let d_b = if b == floor {
                0.0
            } else if fc.abs() >= applied.abs() {
                fc.signum() * dfc[q]
            } else {
                applied.signum() * da
            };
            let dw =
                ((dfc[q] - da) * applied + (fc - applied) * da) / (a * b) - w * (d_a / a + d_b / b);
            slope * dw
        })
    }

    /// The largest force this damper can give at the present motion.
    pub fn capacity(&self, plant: &[f64], own: &[f64]) -> f64 {
        self.model
            .capacity(&self.state(plant, own), self.filter.v_max)
    }
}

impl Device for MrDamper {
    fn ports(&self) -> &[CablePoint] {
        std::slice::from_ref(&self.point)
    }

    #[inline]
    fn forces(&self, _t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        out[0] = -self.model.rates(&self.state(plant, own)).force;
    }

    fn demands(&self, _t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        let s = self.state(plant, own);
        let applied = -self.model.rates(&s).force;
        out[0] = self.desired(plant, own, &s, applied);
    }

    fn states(&self) -> usize {
        self.u_index() + 2
    }

    /// No linear part, and not wholly explicit: the force and the states
    /// `y`, `z`, `u` enter the implicit solve through
    /// [`Device::local_jacobians`] (a clipped-optimal law's observer states
    /// and desired force stay explicit), so `auto` runs the W-method
    /// (ROS34PW2), whose step is then no longer bound by the hysteresis
    /// (benches/README.md, issue 19).
    fn linear_part(&self) -> LinearPart {
        LinearPart {
            bordered: true,
            ..LinearPart::default()
        }
    }

    /// The force's and the states' derivatives in the stroke, its velocity,
    /// `y`, `z` (Bouc-Wen) and `u`; the cable feels `-F`. The command `v`
    /// of a clipped law enters through its switch: for the clipped viscous
    /// law wholly (its desired force is local), for clipped-optimal through
    /// the applied force only (the desired force, an observer's, stays
    /// explicit).
    fn local_jacobians(&self, _t: f64, plant: &[f64], own: &[f64], out: &mut Vec<LocalJacobian>) {
        let s = self.state(plant, own);
        let k = self.controller_states;
        let i = self.u_index();
        // Partials in q = [x, x', y, z, u]: of F, y', z'.
        let (d, states, qs): (MrPartials, [usize; 3], &[usize]) = match &self.model {
            MrModel::BoucWen(b) => (b.partials(&s), [k, k + 1, i], &[2, 3, 4]),
            MrModel::Bingham(b) => {
                let (f_v, f_u) = b.partials(&s);
                let force = [0.0, f_v, 0.0, 0.0, f_u];
                (
                    MrPartials {
                        force,
                        ..MrPartials::default()
                    },
                    [i, 0, 0],
                    &[4],
                )
            }
        };
        let df = d.force;
        // u' = -eta (u - v(q)). Where the switch turns on, v's slope in u
        // can exceed 1 (J_uu > 0: the switch and the filter feed each other
        // there), and leaving it out slows the clipped viscous law fifteen
        // times (67 s against 4.4 s at 9 m/s); a singular I - g J_ss is
        // left out of the solve for that step instead (`Border::new`).
        let dv = self.command_partials(plant, own, &s, &df);
        let eta = self.filter.eta;
        let du: [f64; 5] = std::array::from_fn(|q| eta * dv[q] - if q == 4 { eta } else { 0.0 });
        let rows: [&[f64; 5]; 3] = match self.model {
            MrModel::BoucWen(_) => [&d.y_dot, &d.z_dot, &du],
            MrModel::Bingham(_) => [&du, &du, &du],
        };
        let mut j = LocalJacobian::at(self.point);
        j.n = qs.len();
        j.states = states;
        j.f_x = -df[0];
        j.f_v = -df[1];
        for (a, &qa) in qs.iter().enumerate() {
            j.f_s[a] = -df[qa];
            j.j_x[a] = rows[a][0];
            j.j_v[a] = rows[a][1];
            for (b, &qb) in qs.iter().enumerate() {
                j.j_ss[a][b] = rows[a][qb];
            }
        }
        out.push(j);
    }

    fn initial_states(&self, plant: &[f64], x: &mut [f64]) {
        x.fill(0.0);
        if let RunningLaw::ClippedOptimal(c) = &self.law {
            c.initial_states(plant, &mut x[..self.controller_states]);
        }
        // A constant command is on from the start; a clipped one starts off.
        if let RunningLaw::Constant(v) = self.law {
            x[self.u_index()] = v;
        }
        // `E` counts from the static state at rest: the start's perturbation
        // has already stretched the springs (y = z = 0 at t = 0), and
        // `E = int -f x' dt` plus that energy is what the damper has
        // dissipated plus what its springs hold now, never negative for a
        // damper that puts no net energy into the cable.
        let stroke = self.point.interpolate(&plant[self.layout.u()]) - self.static_x;
        x[self.u_index() + 1] = self.model.spring_energy(stroke, 0.0);
    }

    fn state_derivative(
        &self,
        t: f64,
        plant: &[f64],
        own: &[f64],
        accel: &[f64],
        forces: &[f64],
        d_own: &mut [f64],
        scratch: &mut [f64],
    ) {
        let s = self.state(plant, own);
        let r = self.model.rates(&s);
        let applied = forces[0];
        let k = self.controller_states;
        if let RunningLaw::ClippedOptimal(c) = &self.law {
            c.state_derivative(t, plant, &own[..k], accel, forces, &mut d_own[..k], scratch);
        }
        if let MrModel::BoucWen(_) = self.model {
            d_own[k] = r.y_dot;
            d_own[k + 1] = r.z_dot;
        }
        let i = self.u_index();
        let v = self.command(plant, own, &s, applied);
        d_own[i] = -self.filter.eta * (s.u - v);
        d_own[i + 1] = -applied * s.x_dot;
    }

    /// At a constant command: the equivalent linear damper at the
    /// linearisation stroke, a dashpot `c_eq` and a spring `k_eq` at the
    /// damper (a static gain on its displacement). A clipped law: none (its
    /// force depends on the state through the switch).
    fn linearization(&self) -> Option<Linearization> {
        self.linear
            .get_or_init(|| {
                let eq = self.equivalent()?;
                Some(Linearization {
                    dashpots: vec![Dashpot {
                        point: self.point,
                        coefficient: eq.coefficient,
                    }],
                    blocks: vec![LtiBlock::spring(eq.stiffness, self.point, self.layout)],
                })
            })
            .clone()
    }

    fn channels(&self) -> Vec<String> {
        MR_CHANNELS.iter().map(|n| (*n).to_owned()).collect()
    }

    fn channel_values(&self, _t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        let i = self.u_index();
        let u = own[i].clamp(0.0, self.filter.v_max);
        out[0] = u;
        out[1] = own[i + 1];
        out[2] = self.power_at_max_w * (u / self.filter.v_max).powi(2);
        out[3] = self.capacity(plant, own);
    }

    fn describe(&self) -> String {
        self.description.clone()
    }
}

/// The equivalent linear damper of an MR damper at a stroke: from the
/// force over one steady cycle of `motion`, the coefficient that
/// dissipates the same energy, `c_eq = E_D / (pi omega X^2)`, and the
/// stiffness of the in-phase force, `k_eq = (omega / (pi X)) int F sin(omega t) dt`
/// (Chopra, *Dynamics of Structures*, Sec. 3.8).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EquivalentDamper {
    /// `c_eq` \[N s/m\].
    pub coefficient: f64,
    /// `k_eq` \[N/m\].
    pub stiffness: f64,
    /// `E_D` \[J\], the energy dissipated per cycle (the loop's area).
    pub energy_per_cycle_j: f64,
    /// The largest `|F|` over the cycle \[N\].
    pub peak_force_n: f64,
}

/// One sample of a stroke test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StrokeSample {
    /// `t` \[s\].
    pub t: f64,
    /// `x` \[m\].
    pub x: f64,
    /// `x'` \[m/s\].
    pub x_dot: f64,
    /// `F` \[N\], the damper's force less the accumulator's preload
    /// (`c1 y' + k1 x` for Bouc-Wen; a test machine reads `k1 x0` less).
    pub force: f64,
    /// The filtered command `u` \[V\].
    pub u: f64,
    /// The energy dissipated since t = 0, `int F x' dt` \[J\].
    pub energy_j: f64,
}

/// The damper driven alone by `motion` for `cycles` cycles, sampled
/// `per_cycle` times a cycle, by classical RK4 at `substeps` steps between
/// samples (the hysteresis, the command filter and the energy together).
/// The command filter starts at `motion.command_v`.
pub fn stroke_test(
    model: &MrModel,
    filter: CommandFilter,
    motion: &Stroke,
    cycles: usize,
    per_cycle: usize,
    substeps: usize,
) -> Vec<StrokeSample> {
    let dt = 1.0 / (motion.frequency_hz * per_cycle as f64);
    let h = dt / substeps as f64;
    // [y, z, u, E]
    let rhs = |t: f64, q: [f64; 4]| -> ([f64; 4], f64) {
        let (x, x_dot) = motion.at(t);
        let s = MrState {
            x,
            x_dot,
            y: q[0],
            z: q[1],
            u: q[2],
        };
        let r = model.rates(&s);
        (
            [
                r.y_dot,
                r.z_dot,
                -filter.eta * (q[2] - motion.command_v),
                r.force * x_dot,
            ],
            r.force,
        )
    };
    let mut q = [0.0, 0.0, motion.command_v, 0.0];
    let mut out = Vec::with_capacity(cycles * per_cycle + 1);
    for k in 0..=cycles * per_cycle {
        let t = k as f64 * dt;
        let (x, x_dot) = motion.at(t);
        let (_, force) = rhs(t, q);
        out.push(StrokeSample {
            t,
            x,
            x_dot,
            force,
            u: q[2],
            energy_j: q[3],
        });
        for j in 0..substeps {
            let tj = t + j as f64 * h;
            q = rk4_step(&rhs, tj, q, h);
        }
    }
    out
}

/// One classical Runge-Kutta step of `q' = f(t, q)`.
fn rk4_step(
    f: &impl Fn(f64, [f64; 4]) -> ([f64; 4], f64),
    t: f64,
    q: [f64; 4],
    h: f64,
) -> [f64; 4] {
    let add = |a: [f64; 4], b: [f64; 4], s: f64| std::array::from_fn(|i| a[i] + s * b[i]);
    let (k1, _) = f(t, q);
    let (k2, _) = f(t + 0.5 * h, add(q, k1, 0.5 * h));
    let (k3, _) = f(t + 0.5 * h, add(q, k2, 0.5 * h));
    let (k4, _) = f(t + h, add(q, k3, h));
    std::array::from_fn(|i| q[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
}

/// The equivalent linear damper of `model` at `motion` (the last of four
/// cycles, by the trapezoidal rule over 2000 samples).
pub fn equivalent_linearization(
    model: &MrModel,
    filter: CommandFilter,
    motion: &Stroke,
) -> EquivalentDamper {
    let (cycles, per_cycle) = (EQUIVALENT_CYCLES, EQUIVALENT_PER_CYCLE);
    let sub = substeps(model, filter.eta, motion, per_cycle, DERIVED_STEP);
    let samples = stroke_test(model, filter, motion, cycles, per_cycle, sub);
    equivalent_of(&samples[(cycles - 1) * per_cycle..], motion)
}

/// The equivalent damper of one cycle's samples (first and last included).
fn equivalent_of(cycle: &[StrokeSample], motion: &Stroke) -> EquivalentDamper {
    let omega = 2.0 * std::f64::consts::PI * motion.frequency_hz;
    let x = motion.amplitude_m;
    let (mut sin_part, mut cos_part) = (0.0, 0.0);
    for w in cycle.windows(2) {
        let h = w[1].t - w[0].t;
        let g = |s: &StrokeSample| (s.force * (omega * s.t).sin(), s.force * (omega * s.t).cos());
        let (a, b) = (g(&w[0]), g(&w[1]));
        sin_part += 0.5 * h * (a.0 + b.0);
        cos_part += 0.5 * h * (a.1 + b.1);
    }
    EquivalentDamper {
        coefficient: cos_part / (std::f64::consts::PI * x),
        stiffness: omega * sin_part / (std::f64::consts::PI * x),
        energy_per_cycle_j: cycle[cycle.len() - 1].energy_j - cycle[0].energy_j,
        peak_force_n: cycle.iter().fold(0.0f64, |m, s| m.max(s.force.abs())),
    }
}

/// The MR damper of `Params::semiactive` at `position_m` \[m\] on `model`'s
/// cable, with `law`: its model scaled to `semiactive.max_force_n` at the
/// cable's first taut-string frequency; clipped-optimal clips the force of
/// the `[control]` design made with its actuator at the damper (and no
/// limit or lag: the damper is the actuator).
///
/// # Errors
/// A position off the cable; the design's failure; a clipped-optimal damper
/// whose design would need another mesh (the actuator elsewhere puts a node
/// there): [`ParamError`] on `semiactive.position_m`.
pub fn mr_damper(
    model: &CableRivuletModel,
    position_m: f64,
    law: SemiactiveLaw,
) -> Result<MrDamper, RwivError> {
    let params = model.params();
    let sp = &params.semiactive;
    let cable = model.cable();
    let point = cable.locate(position_m, params.damper.snap_to_node)?;
    let f1 = taut_string_frequency_hz(&cable.string(), 1);
    let mr = MrModel::of(sp, f1)?;
    let filter = CommandFilter {
        eta: sp.bouc_wen.eta,
        v_max: sp.bouc_wen.v_max,
    };
    let running = match law {
        SemiactiveLaw::PassiveOff => RunningLaw::Constant(0.0),
        SemiactiveLaw::PassiveOn => RunningLaw::Constant(filter.v_max),
        SemiactiveLaw::ClippedOptimal => {
            RunningLaw::ClippedOptimal(Box::new(clipped_controller(model, position_m)?))
        }
        SemiactiveLaw::ClippedViscous => {
            let a = point.support_distance_m(cable.length);
            let kappa = sp.negative_stiffness_ratio;
            RunningLaw::ClippedViscous {
                coefficient: (1.0 + kappa) * krenk_optimal_coefficient(&cable.string(), 1, a),
                stiffness: kappa * cable.tension / a,
            }
        }
    };
    let description = format!(
        "MR damper ({}, {}) at {}, capacity {} N at V_max and {} m/s",
        sp.model.name(),
        law.name(),
        point.describe(),
        Num(sp.max_force_n),
        Num(sp.reference_velocity_mps)
    );
    Ok(MrDamper::new(
        mr,
        filter,
        running,
        sp.power_at_max_w,
        point,
        model.layout(),
        &model.static_state(),
        description,
    )
    .with_switching(sp.max_force_n, sp.switching_band)
    .with_equivalent_at(sp.linearization_stroke(f1), f1))
}

/// The `[control]` design with its actuator at the MR damper, no limit and
/// no lag, on `model`'s mesh.
fn clipped_controller(
    model: &CableRivuletModel,
    position_m: f64,
) -> Result<ActiveController, RwivError> {
    let mut p = model.params().clone();
    p.control.actuator.position_m = Some(position_m);
    p.control.actuator.force_limit_n = None;
    p.control.actuator.time_constant_s = None;
    let at_damper = model.with_params(&p)?;
    if at_damper.cable().mesh != model.cable().mesh {
        return Err(ParamError::number(
            "position_m of the MR damper (semiactive, or its [[device]])",
            position_m,
            "the clipped-optimal law designs its force at the MR damper, which needs the mesh of control.actuator_position_m: set both to the same position",
        )
        .into());
    }
    Ok(design_controller(&at_damper)?.controller)
}

/// The most samples a stroke test keeps (commands x cycles x samples).
pub const MAX_STROKE_SAMPLES: usize = 2_000_000;

/// The most RK4 steps a stroke test takes (about ten seconds).
pub const MAX_STROKE_STEPS: f64 = 2e8;

/// A stroke test of the MR damper of a `Params::semiactive`: the damper
/// alone under `X sin(2 pi f t)` at each constant command.
#[derive(Debug, Clone, PartialEq)]
pub struct StrokeTestSpec {
    /// `X` \[m\]. Valid: (0, 1].
    pub amplitude_m: f64,
    /// `f` \[Hz\]; `None`: the cable's first taut-string frequency.
    /// Valid: (0, 100].
    pub frequency_hz: Option<f64>,
    /// The commands \[V\]; empty: 0, `V_max / 2` and `V_max`. Valid: each
    /// in [0, V_max]; at most 20.
    pub commands_v: Vec<f64>,
    /// Cycles. Valid: 1 to 100.
    pub cycles: usize,
    /// Samples a cycle. Valid: 8 to 100000.
    pub samples_per_cycle: usize,
}

/// A stroke test's outcome: the damper's scaled parameters and, per
/// command, its history and its equivalent linear damper (last cycle).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DeviceTest {
    /// `bouc-wen` or `bingham`.
    pub model: &'static str,
    /// Every parameter by its name in the model, SI, after scaling.
    pub parameters: std::collections::BTreeMap<&'static str, f64>,
    /// The factor on the laboratory damper's force parameters.
    pub force_scale: f64,
    /// `F_max` \[N\] at `V_max` and the reference velocity.
    pub max_force_n: f64,
    /// The stroke.
    pub amplitude_m: f64,
    pub frequency_hz: f64,
    /// One per command.
    pub runs: Vec<StrokeRun>,
}

/// One command of a [`DeviceTest`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StrokeRun {
    /// `v` \[V\].
    pub command_v: f64,
    /// `c_eq` \[N s/m\], `k_eq` \[N/m\], `E_D` \[J\] over the last cycle.
    pub equivalent_coefficient: f64,
    pub equivalent_stiffness: f64,
    pub energy_per_cycle_j: f64,
    pub peak_force_n: f64,
    /// The history: `t` \[s\], `x` \[m\], `x'` \[m/s\], `F` \[N\], the
    /// energy dissipated since t = 0 \[J\].
    pub t_s: Vec<f64>,
    pub x_m: Vec<f64>,
    pub x_dot_mps: Vec<f64>,
    pub force_n: Vec<f64>,
    pub energy_j: Vec<f64>,
}

/// `h` times the hysteresis's fastest rate for a stroke test shown to a
/// user or compared with scipy (1e-6 of the peak force).
const FINE_STEP: f64 = 0.01;

/// The same for the figures rwiv derives itself (the force scale, the
/// equivalent damper): within 1e-4, at a tenth of the cost (RK4's error
/// falls as the fourth power of the step).
const DERIVED_STEP: f64 = 0.1;

/// RK4 steps between two samples that keep `h` times the hysteresis's
/// fastest rate, `2 (gamma + beta) z_max X w`, (and the filter's `eta h`)
/// at most `accuracy`.
fn substeps(model: &MrModel, eta: f64, motion: &Stroke, per_cycle: usize, accuracy: f64) -> usize {
    (substep_count(model, eta, motion, per_cycle, accuracy) as usize).clamp(1, 100_000)
}

/// [`substeps`] before its clamp (what the accuracy asks for).
fn substep_count(
    model: &MrModel,
    eta: f64,
    motion: &Stroke,
    per_cycle: usize,
    accuracy: f64,
) -> f64 {
    let w = 2.0 * std::f64::consts::PI * motion.frequency_hz;
    let rate = match model {
        MrModel::BoucWen(b) => {
            let (hysteresis, elastic) = b.rate_parts(motion);
            hysteresis + elastic
        }
        MrModel::Bingham(b) => motion.amplitude_m * w / b.smoothing,
    }
    .max(eta);
    let h_sample = 1.0 / (motion.frequency_hz * per_cycle as f64);
    (rate * h_sample / accuracy).ceil()
}

/// Runs a stroke test of `params`' MR damper, scaled as on `params`'
/// cable (to its first taut-string frequency).
///
/// # Errors
/// A [`ParamError`] naming the field of `spec` out of range (as `device.*`),
/// or of `params`.
pub fn device_test(
    params: &crate::params::Params,
    spec: &StrokeTestSpec,
) -> Result<DeviceTest, RwivError> {
    let sp = &params.semiactive;
    params.validate()?;
    let natural_frequency_hz =
        taut_string_frequency_hz(&crate::cable::Cable::new(&params.cable).string(), 1);
    let frequency_hz = spec.frequency_hz.unwrap_or(natural_frequency_hz);
    let v_max = sp.bouc_wen.v_max;
    let bad = |f: &str, v: f64, e: &str| Err(ParamError::number(f, v, e).into());
    if !(spec.amplitude_m.is_finite() && spec.amplitude_m > 0.0 && spec.amplitude_m <= 1.0) {
        return bad(
            "device.amplitude_m",
            spec.amplitude_m,
            "must be in (0, 1] m",
        );
    }
    if !(frequency_hz.is_finite() && frequency_hz > 0.0 && frequency_hz <= 100.0) {
        return bad(
            "device.frequency_hz",
            frequency_hz,
            "must be in (0, 100] Hz",
        );
    }
    let commands_v = if spec.commands_v.is_empty() {
        vec![0.0, 0.5 * v_max, v_max]
    } else {
        spec.commands_v.clone()
    };
    if commands_v.len() > 20 {
        return bad(
            "device.command_v",
            commands_v.len() as f64,
            "give at most 20 commands",
        );
    }
    if let Some(&v) = commands_v.iter().find(|v| !(0.0..=v_max).contains(*v)) {
        return bad(
            "device.command_v",
            v,
            &format!("must be in [0, V_max = {}] V", Num(v_max)),
        );
    }
    if !(1..=100).contains(&spec.cycles) {
        return bad("device.cycles", spec.cycles as f64, "must be 1 to 100");
    }
    if !(8..=100_000).contains(&spec.samples_per_cycle) {
        return bad(
            "device.samples_per_cycle",
            spec.samples_per_cycle as f64,
            "must be 8 to 100000",
        );
    }
    let samples = commands_v.len() * spec.cycles * spec.samples_per_cycle;
    if samples > MAX_STROKE_SAMPLES {
        return bad(
            "device.samples_per_cycle",
            spec.samples_per_cycle as f64,
            &format!(
                "commands x cycles x samples_per_cycle = {samples} exceeds {MAX_STROKE_SAMPLES} samples"
            ),
        );
    }
    let lab = BoucWen { p: sp.bouc_wen };
    let scale = force_scale(&lab, sp, natural_frequency_hz)?;
    let model = MrModel::of(sp, natural_frequency_hz)?;
    let filter = CommandFilter {
        eta: sp.bouc_wen.eta,
        v_max,
    };
    let probe = Stroke {
        amplitude_m: spec.amplitude_m,
        frequency_hz,
        command_v: v_max,
    };
    // What the accuracy asks for, as the scaling run's guard counts it (the
    // run's substeps are clamped: a count past the clamp would run coarser).
    let steps = samples as f64
        * substep_count(
            &model,
            filter.eta,
            &probe,
            spec.samples_per_cycle,
            FINE_STEP,
        );
    if steps > MAX_STROKE_STEPS {
        return bad(
            "device.amplitude_m",
            spec.amplitude_m,
            &format!(
                "this stroke needs {steps:.1e} integration steps (the hysteresis is fast at this amplitude and frequency), more than {MAX_STROKE_STEPS:.0e}: fewer cycles, commands or samples, or a smaller stroke"
            ),
        );
    }
    let runs = commands_v
        .iter()
        .map(|&v| {
            let motion = Stroke {
                amplitude_m: spec.amplitude_m,
                frequency_hz,
                command_v: v,
            };
            let per = spec.samples_per_cycle;
            let sub = substeps(&model, filter.eta, &motion, per, FINE_STEP);
            let s = stroke_test(&model, filter, &motion, spec.cycles, per, sub);
            if let Some(bad) = s.iter().find(|x| !x.force.is_finite()) {
                return Err(RwivError::from(ParamError::number(
                    "semiactive.bouc_wen",
                    bad.t,
                    "gives a non-finite force (reported here as the time [s] it appeared): the parameters are outside what the model can represent",
                )));
            }
            let eq = equivalent_of(&s[(spec.cycles - 1) * per..], &motion);
            Ok(StrokeRun {
                command_v: v,
                equivalent_coefficient: eq.coefficient,
                equivalent_stiffness: eq.stiffness,
                energy_per_cycle_j: eq.energy_per_cycle_j,
                peak_force_n: eq.peak_force_n,
                t_s: s.iter().map(|x| x.t).collect(),
                x_m: s.iter().map(|x| x.x).collect(),
                x_dot_mps: s.iter().map(|x| x.x_dot).collect(),
                force_n: s.iter().map(|x| x.force).collect(),
                energy_j: s.iter().map(|x| x.energy_j).collect(),
            })
        })
        .collect::<Result<Vec<_>, RwivError>>()?;
    Ok(DeviceTest {
        model: sp.model.name(),
        parameters: model
            .named()
            .into_iter()
            .chain([("eta", filter.eta), ("v_max", v_max)])
            .collect(),
        force_scale: scale,
        max_force_n: sp.max_force_n,
        amplitude_m: spec.amplitude_m,
        frequency_hz,
        runs,
    })
}
