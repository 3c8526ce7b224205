//! Devices: everything that acts on the cable through force ports (a viscous
//! damper, an active controller with its actuator, several of them at once).
//!
//! A [`Device`] has
//! - **ports**, the cable points where it applies force (one force per port);
//! - **states** of its own (an observer's estimate, an actuator's lag, an MR
//!   damper's hysteresis), appended after the plant's state and integrated
//!   with it;
//! - a **linear part** for the implicit solve ([`LinearPart`]: dashpots go into
//!   `C`, full-state feedback rows into a rank-m Woodbury update);
//! - a description for reports.
//!
//! Every method sees the plant's state `plant` (`StateLayout::dim` entries)
//! and the device's own states `own` apart, so that devices compose:
//! [`Devices`] is itself a device, whose ports, forces and states are those of
//! its members in order. A new kind of device is one file implementing this
//! trait and one arm of `control::build_device`.

use faer::Mat;

use crate::cable::{CablePoint, Dashpot};
pub use crate::implicit::{FeedbackRow, LinearPart, LocalJacobian};
use crate::params::Quantity;

/// What an LTI block reads from the plant.
#[derive(Debug, Clone, PartialEq)]
pub enum Measurement {
    /// The plant's whole state deviation `e = z - z_s` (full-state feedback).
    State,
    /// Sensor readings `y = C e + D f` (displacement, velocity or
    /// acceleration at cable points).
    Sensors(Vec<(Quantity, CablePoint)>),
}

/// A device's linear(ised) dynamics as a block of the closed loop:
/// `x' = A x + B y`, `f = C x + D y`, with `y` its [`Measurement`] and `f`
/// the forces at its `ports`.
#[derive(Debug, Clone, PartialEq)]
pub struct LtiBlock {
    /// Where its outputs act (one force each).
    pub ports: Vec<CablePoint>,
    /// Its inputs.
    pub measures: Measurement,
    /// `A` (states x states).
    pub a: Mat<f64>,
    /// `B` (states x inputs).
    pub b: Mat<f64>,
    /// `C` (ports x states).
    pub c: Mat<f64>,
    /// `D` (ports x inputs).
    pub d: Mat<f64>,
}

impl LtiBlock {
    /// A static full-state gain `f = -k e` at `point` (no states).
    pub fn state_feedback(gain: &[f64], point: CablePoint) -> Self {
        let n = gain.len();
        LtiBlock {
            ports: vec![point],
            measures: Measurement::State,
            a: Mat::zeros(0, 0),
            b: Mat::zeros(0, n),
            c: Mat::zeros(1, 0),
            d: Mat::from_fn(1, n, |_, j| -gain[j]),
        }
    }

    /// A spring `k` \[N/m\] to the ground at `point` of a plant of `layout`:
    /// the static gain `f = -k x` on the displacement there (an MR damper's
    /// equivalent stiffness).
    pub fn spring(stiffness: f64, point: CablePoint, layout: crate::layout::StateLayout) -> Self {
        let mut gain = vec![0.0; layout.dim()];
        for (node, w) in point.weights() {
            gain[layout.u().start + node.index()] += stiffness * w;
        }
        LtiBlock::state_feedback(&gain, point)
    }

    /// Its own states.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }
}

/// A device's linear model: dashpots, which enter the plant's damping `C`
/// exactly, and LTI blocks, fed back around the plant (one after another).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Linearization {
    pub dashpots: Vec<Dashpot>,
    pub blocks: Vec<LtiBlock>,
}

impl Linearization {
    /// The linear model of a force whose [`LinearPart`] is complete (nothing
    /// explicit): its dashpots and a static block per feedback row.
    pub fn of_part(part: LinearPart) -> Option<Self> {
        (!part.explicit).then(|| Linearization {
            dashpots: part.dashpots,
            blocks: part
                .feedback
                .iter()
                .map(|r| LtiBlock::state_feedback(&r.gain, r.point))
                .collect(),
        })
    }
}

/// Force ports on the cable: the control input `B f` of Eq. 11.
pub trait Device: Send + Sync {
    /// Where the forces act, one per port.
    fn ports(&self) -> &[CablePoint];
    /// The force on the cable at each port \[N\] (positive in +y) at time `t`,
    /// plant state `plant` and own states `own`, into `out` (one per port).
    fn forces(&self, t: f64, plant: &[f64], own: &[f64], out: &mut [f64]);
    /// The force the law demands at each port before the actuator's limit and
    /// lag \[N\] (the applied force when there are none).
    fn demands(&self, t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        self.forces(t, plant, own, out);
    }
    /// The actuator's force limit \[N\], if any.
    fn force_limit(&self) -> Option<f64> {
        None
    }
    /// Number of own states, appended after the plant's. Default 0.
    fn states(&self) -> usize {
        0
    }
    /// The own states at t = 0 given the plant's initial state `plant`
    /// (default: zero).
    fn initial_states(&self, _plant: &[f64], x: &mut [f64]) {
        x.fill(0.0);
    }
    /// The own states' derivatives into `d_own`, given the plant state, the own
    /// states, the plant's cable accelerations `accel` (u'' at the free nodes,
    /// what an accelerometer reads) and the applied `forces` (one per port).
    /// `scratch` has one entry per free node.
    #[allow(clippy::too_many_arguments)]
    fn state_derivative(
        &self,
        _t: f64,
        _plant: &[f64],
        _own: &[f64],
        _accel: &[f64],
        _forces: &[f64],
        _d_own: &mut [f64],
        _scratch: &mut [f64],
    ) {
    }
    /// The forces' linear part for an implicit integrator (default: none, the
    /// force is explicit).
    fn linear_part(&self) -> LinearPart {
        LinearPart::explicit()
    }
    /// The local Jacobians of its nonlinear forces at this state, for an
    /// implicit integrator (pushed onto `out`, state indices into `own`): a
    /// force that is stiff in its own states (an MR damper's hysteresis) is
    /// then bordered into the implicit solve. Default: none. A device that
    /// gives them also sets [`LinearPart::bordered`] in its
    /// [`Device::linear_part`], so that `auto` knows its states are stiff.
    fn local_jacobians(
        &self,
        _t: f64,
        _plant: &[f64],
        _own: &[f64],
        _out: &mut Vec<LocalJacobian>,
    ) {
    }
    /// The device's linear model for the closed loop (stability, poles,
    /// the sweep's linear prediction): by default its [`LinearPart`], when
    /// that holds the whole force. `None`: the device has no linear model (a
    /// nonlinear law; an amplitude-dependent equivalent linearisation, such
    /// as an MR damper's, overrides this).
    fn linearization(&self) -> Option<Linearization> {
        Linearization::of_part(self.linear_part())
    }
    /// A one-line description for reports (law, node, distance, coefficient).
    fn describe(&self) -> String;
    /// What a user should know before the run (a stiff observer); default none.
    fn warnings(&self) -> Vec<String> {
        Vec::new()
    }
    /// The names (with units) of extra quantities a simulation records for
    /// this device at each output time (an MR damper's command, the energy
    /// it took out of the cable, its electrical power); default none.
    fn channels(&self) -> Vec<String> {
        Vec::new()
    }
    /// The values of [`Device::channels`] at time `t`, into `out`.
    fn channel_values(&self, _t: f64, _plant: &[f64], _own: &[f64], _out: &mut [f64]) {}
}

/// Several devices on one cable, acting as one: the ports, forces and states
/// of each member in order.
pub struct Devices {
    members: Vec<Box<dyn Device>>,
    ports: Vec<CablePoint>,
    /// Port `p` of member `i` is port `port_start[i] + p` of the set.
    port_start: Vec<usize>,
    /// Own state `s` of member `i` is state `state_start[i] + s` of the set.
    state_start: Vec<usize>,
}

impl Devices {
    /// The devices `members`, in order (their ports and states are numbered
    /// in that order).
    pub fn new(members: Vec<Box<dyn Device>>) -> Self {
        let (mut port_start, mut state_start) = (vec![0], vec![0]);
        let mut ports = Vec::new();
        for d in &members {
            ports.extend_from_slice(d.ports());
            port_start.push(ports.len());
            state_start.push(state_start.last().copied().unwrap_or(0) + d.states());
        }
        Devices {
            members,
            ports,
            port_start,
            state_start,
        }
    }

    /// The members.
    pub fn members(&self) -> &[Box<dyn Device>] {
        &self.members
    }

    fn ranges(&self, i: usize) -> (std::ops::Range<usize>, std::ops::Range<usize>) {
        (
            self.port_start[i]..self.port_start[i + 1],
            self.state_start[i]..self.state_start[i + 1],
        )
    }
}

impl std::fmt::Debug for Devices {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Devices")
            .field("members", &self.describe())
            .finish()
    }
}

impl Device for Devices {
    fn ports(&self) -> &[CablePoint] {
        &self.ports
    }

    fn forces(&self, t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        for (i, d) in self.members.iter().enumerate() {
            let (p, s) = self.ranges(i);
            d.forces(t, plant, &own[s], &mut out[p]);
        }
    }

    fn demands(&self, t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        for (i, d) in self.members.iter().enumerate() {
            let (p, s) = self.ranges(i);
            d.demands(t, plant, &own[s], &mut out[p]);
        }
    }

    /// The first member's limit: a simulation's saturation figures are those
    /// of its first port (list a limited actuator first to have them).
    fn force_limit(&self) -> Option<f64> {
        self.members.first().and_then(|d| d.force_limit())
    }

    fn states(&self) -> usize {
        self.state_start.last().copied().unwrap_or(0)
    }

    fn initial_states(&self, plant: &[f64], x: &mut [f64]) {
        for (i, d) in self.members.iter().enumerate() {
            let (_, s) = self.ranges(i);
            d.initial_states(plant, &mut x[s]);
        }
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
        for (i, d) in self.members.iter().enumerate() {
            let (p, s) = self.ranges(i);
            if !s.is_empty() {
                let own_i = &own[s.clone()];
                d.state_derivative(t, plant, own_i, accel, &forces[p], &mut d_own[s], scratch);
            }
        }
    }

    fn linear_part(&self) -> LinearPart {
        let mut all = LinearPart::default();
        for d in &self.members {
            let part = d.linear_part();
            all.dashpots.extend(part.dashpots);
            all.feedback.extend(part.feedback);
            all.explicit |= part.explicit;
            all.bordered |= part.bordered;
        }
        all
    }

    fn local_jacobians(&self, t: f64, plant: &[f64], own: &[f64], out: &mut Vec<LocalJacobian>) {
        for (i, d) in self.members.iter().enumerate() {
            let (_, s) = self.ranges(i);
            let from = out.len();
            d.local_jacobians(t, plant, &own[s.clone()], out);
            for j in &mut out[from..] {
                *j = j.shifted(s.start);
            }
        }
    }

    fn linearization(&self) -> Option<Linearization> {
        let mut all = Linearization::default();
        for d in &self.members {
            let l = d.linearization()?;
            all.dashpots.extend(l.dashpots);
            all.blocks.extend(l.blocks);
        }
        Some(all)
    }

    fn warnings(&self) -> Vec<String> {
        self.members.iter().flat_map(|d| d.warnings()).collect()
    }

    /// Each member's channels in order; when more than one member keeps
    /// records, each name ends in `_device<k>`, `k` the member's 1-based
    /// place in `[[device]]` (so that no two channels share a name).
    fn channels(&self) -> Vec<String> {
        let keeping = self
            .members
            .iter()
            .filter(|d| !d.channels().is_empty())
            .count();
        self.members
            .iter()
            .enumerate()
            .flat_map(|(k, d)| {
                d.channels().into_iter().map(move |n| {
                    if keeping > 1 {
                        format!("{n}_device{}", k + 1)
                    } else {
                        n
                    }
                })
            })
            .collect()
    }

    fn channel_values(&self, t: f64, plant: &[f64], own: &[f64], out: &mut [f64]) {
        let mut k = 0;
        for (i, d) in self.members.iter().enumerate() {
            let n = d.channels().len();
            if n > 0 {
                let (_, s) = self.ranges(i);
                d.channel_values(t, plant, &own[s], &mut out[k..k + n]);
            }
            k += n;
        }
    }

    fn describe(&self) -> String {
        if self.members.is_empty() {
            return "no device".to_owned();
        }
        self.members
            .iter()
            .map(|d| d.describe())
            .collect::<Vec<_>>()
            .join("; ")
    }
}
