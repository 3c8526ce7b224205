//! A fixed-order output-feedback controller as it runs on the nonlinear
//! cable: `x_k' = A_k x_k + B_k y`, `f = C_k x_k + D_k y` on the sensor
//! readings `y` (displacement minus its static value, velocity), through the
//! actuator's force limit and first-order lag ([`crate::params::FixedOrderParams`];
//! `rwiv tune` makes one, the `tuned` case runs it).
//!
//! Own states: the controller's `x_k` (`n_k`), then the actuator force `f_a`
//! with a lag. Its linear block is the same matrices ([`FixedOrderController::block`]),
//! so the stability diagram, `poles` and the tuning's check all see the
//! controller that runs.

use faer::Mat;

use super::law::Actuator;
use crate::cable::CablePoint;
use crate::device::{Device, LinearPart, Linearization, LtiBlock, Measurement};
use crate::error::RwivError;
use crate::layout::StateLayout;
use crate::params::{FixedOrderParams, Quantity};
use crate::system::CableRivuletModel;

/// A fixed-order controller placed on a model's cable.
#[derive(Debug, Clone)]
pub struct FixedOrderController {
    /// `A_k`, `B_k`, `C_k` (one row), `D_k` (one row).
    a: Mat<f64>,
    b: Mat<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    /// What each sensor reads and where.
    sensors: Vec<(Quantity, CablePoint)>,
    /// Each displacement sensor's static reading (removed from `y`).
    offsets: Vec<f64>,
    actuator: Actuator,
    layout: StateLayout,
    block: LtiBlock,
    description: String,
}

impl FixedOrderController {
    /// The controller `p` on `model`'s cable: its sensors placed, the
    /// actuator at the model's actuator point (the parameters' validation
    /// has checked that it is the controller's).
    ///
    /// # Errors
    /// A sensor or the actuator off the cable.
    pub fn on(model: &CableRivuletModel, p: &FixedOrderParams) -> Result<Self, RwivError> {
        let nk = p.order();
        let m = p.sensors.len();
        let a = Mat::from_fn(nk, nk, |i, j| p.a[i][j]);
        let b = Mat::from_fn(nk, m, |i, j| p.b[i][j]);
        let c = p.c.first().cloned().unwrap_or_default();
        let d = p.d.first().cloned().unwrap_or_default();
        let sensors = p
            .sensors
            .iter()
            .map(|s| Ok((s.quantity, model.cable().locate(s.position_m, false)?)))
            .collect::<Result<Vec<_>, RwivError>>()?;
        let layout = model.layout();
        let zs = model.static_state();
        let offsets = sensors
            .iter()
            .map(|(q, pt)| match q {
                Quantity::Displacement => pt.interpolate(&zs[layout.u()]),
                _ => 0.0,
            })
            .collect();
        let actuator = Actuator {
            point: model.actuator_point()?,
            force_limit_n: model
                .params()
                .control
                .actuator
                .force_limit_n
                .or(p.force_limit_n),
            time_constant_s: model
                .params()
                .control
                .actuator
                .time_constant_s
                .or(p.time_constant_s),
        };
        let block = lti_block(&a, &b, &c, &d, &sensors, &actuator);
        let description = describe(nk, &sensors, &actuator);
        Ok(FixedOrderController {
            a,
            b,
            c,
            d,
            sensors,
            offsets,
            actuator,
            layout,
            block,
            description,
        })
    }

    /// Its linear block (with the lag's state when it has one).
    pub fn block(&self) -> &LtiBlock {
        &self.block
    }

    fn order(&self) -> usize {
        self.a.nrows()
    }

    /// The sensor readings into `y`.
    #[inline]
    fn read(&self, plant: &[f64], y: &mut [f64]) {
        let (u, ud) = (&plant[self.layout.u()], &plant[self.layout.u_dot()]);
        for (i, (q, p)) in self.sensors.iter().enumerate() {
            y[i] = match q {
                Quantity::Displacement => p.interpolate(u) - self.offsets[i],
                _ => p.interpolate(ud),
            };
        }
    }

    /// `C_k x_k + D_k y`: the law's demand before the actuator.
    #[inline]
    fn demand(&self, plant: &[f64], own: &[f64]) -> f64 {
        let mut y = [0.0f64; crate::params::MAX_SENSORS];
        let m = self.sensors.len();
        self.read(plant, &mut y[..m]);
        let mut f: f64 = self.d.iter().zip(&y[..m]).map(|(d, y)| d * y).sum();
        f += self.c.iter().zip(own).map(|(c, x)| c * x).sum::<f64>();
        f
    }
}

/// The closed loop's block: `A_k, B_k, C_k, D_k` on the sensors, or with a
/// lag `[x_k; f_a]`: `f_a' = (C_k x_k + D_k y - f_a) / tau`, `f = f_a`.
fn lti_block(
    a: &Mat<f64>,
    b: &Mat<f64>,
    c: &[f64],
    d: &[f64],
    sensors: &[(Quantity, CablePoint)],
    actuator: &Actuator,
) -> LtiBlock {
    let (nk, m) = (a.nrows(), sensors.len());
    let measures = Measurement::Sensors(sensors.to_vec());
    match actuator.time_constant_s {
        None => LtiBlock {
            ports: vec![actuator.point],
            measures,
            a: a.clone(),
            b: b.clone(),
            c: Mat::from_fn(1, nk, |_, j| c[j]),
            d: Mat::from_fn(1, m, |_, j| d[j]),
        },
        Some(tau) => {
            let n = nk + 1;
            let aa = Mat::from_fn(n, n, |i, j| match (i < nk, j < nk) {
                (true, true) => a[(i, j)],
                (true, false) => 0.0,
                (false, true) => c[j] / tau,
                (false, false) => -1.0 / tau,
            });
            let bb = Mat::from_fn(n, m, |i, j| if i < nk { b[(i, j)] } else { d[j] / tau });
            LtiBlock {
                ports: vec![actuator.point],
                measures,
                a: aa,
                b: bb,
                c: Mat::from_fn(1, n, |_, j| if j == nk { 1.0 } else { 0.0 }),
                d: Mat::zeros(1, m),
            }
        }
    }
}

fn describe(nk: usize, sensors: &[(Quantity, CablePoint)], actuator: &Actuator) -> String {
    let on = sensors
        .iter()
        .map(|(q, p)| format!("{}@{:.3} m", q.name(), p.distance_m))
        .collect::<Vec<_>>()
        .join(", ");
    let kind = if nk == 0 {
        "static output feedback".to_owned()
    } else {
        format!("order-{nk} output feedback")
    };
    let mut act = String::new();
    if let Some(f) = actuator.force_limit_n {
        act.push_str(&format!(", force limit {f:.4e} N"));
    }
    if let Some(t) = actuator.time_constant_s {
        act.push_str(&format!(", actuator lag {t} s"));
    }
    format!(
        "tuned fixed-order controller ({kind} on {on}, the same at every wind speed{act}), at {}",
        actuator.point.describe()
    )
}

impl Device for FixedOrderController {
    fn ports(&self) -> &[CablePoint] {
        std::slice::from_ref(&self.actuator.point)
    }

    #[inline]
    fn forces(&self, _t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        out[0] = match self.actuator.time_constant_s {
            Some(_) => self.actuator.limit(own[self.order()]),
            None => self.actuator.limit(self.demand(plant, own)),
        };
    }

    #[inline]
    fn demands(&self, _t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        out[0] = self.demand(plant, own);
    }

    fn force_limit(&self) -> Option<f64> {
        self.actuator.force_limit_n
    }

    fn states(&self) -> usize {
        self.order() + usize::from(self.actuator.time_constant_s.is_some())
    }

    fn state_derivative(
        &self,
        _t: f64,
        plant: &[f64],
        own: &[f64],
        _accel: &[f64],
        _forces: &[f64],
        d_own: &mut [f64],
        _scratch: &mut [f64],
    ) {
        let (nk, m) = (self.order(), self.sensors.len());
        let mut y = [0.0f64; crate::params::MAX_SENSORS];
        self.read(plant, &mut y[..m]);
        for (i, di) in d_own[..nk].iter_mut().enumerate() {
            let mut s = 0.0;
            for (j, xj) in own[..nk].iter().enumerate() {
                s += self.a[(i, j)] * xj;
            }
            for (j, yj) in y[..m].iter().enumerate() {
                s += self.b[(i, j)] * yj;
            }
            *di = s;
        }
        if let Some(tau) = self.actuator.time_constant_s {
            let cmd = self.actuator.limit(self.demand(plant, own));
            d_own[nk] = (cmd - own[nk]) / tau;
        }
    }

    /// Static output feedback without a lag is a feedback row on the state
    /// (`f = D_k C_y e`; a force limit is not linear, a W-method tolerates
    /// the difference); a controller with states is left explicit.
    fn linear_part(&self) -> LinearPart {
        if self.order() > 0 || self.actuator.time_constant_s.is_some() {
            return LinearPart::explicit();
        }
        let mut gain = vec![0.0; self.layout.dim()];
        for ((q, p), dk) in self.sensors.iter().zip(&self.d) {
            let start = match q {
                Quantity::Displacement => self.layout.u().start,
                _ => self.layout.u_dot().start,
            };
            for (node, w) in p.weights() {
                // f = -gain e.
                gain[start + node.index()] -= dk * w;
            }
        }
        LinearPart::feedback(&gain, self.actuator.point)
    }

    fn linearization(&self) -> Option<Linearization> {
        Some(Linearization {
            dashpots: Vec::new(),
            blocks: vec![self.block.clone()],
        })
    }

    fn describe(&self) -> String {
        self.description.clone()
    }
}
