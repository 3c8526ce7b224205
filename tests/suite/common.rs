//! Helpers shared by the integration tests (each test file uses some of them).
#![allow(dead_code)]

use rwiv::faer::Mat;
use rwiv::integrate::LinearlyImplicit;
use rwiv::modal::Complex64;
use rwiv::{CablePoint, CableRivuletModel, Device};

/// A constant unit force at one point: `b = d(z')/d(f)` from the RHS.
pub struct UnitForce(pub CablePoint);

impl Device for UnitForce {
    fn ports(&self) -> &[CablePoint] {
        std::slice::from_ref(&self.0)
    }
    fn forces(&self, _t: f64, _z: &[f64], _own: &[f64], out: &mut [f64]) {
        out[0] = 1.0;
    }
    fn describe(&self) -> String {
        String::new()
    }
}

/// `(I - g A) x` for a dense `A`.
pub fn apply(a: &Mat<f64>, g: f64, x: &[f64]) -> Vec<f64> {
    (0..x.len())
        .map(|i| x[i] - g * (0..x.len()).map(|j| a[(i, j)] * x[j]).sum::<f64>())
        .collect()
}

/// The W-method's structured solve with `device` inverts `I - g A` for the
/// dense `A` to 1e-9 of the right-hand side.
pub fn check_inverse(model: &CableRivuletModel, device: Option<&dyn Device>, a: &Mat<f64>, g: f64) {
    let nz = a.nrows();
    let mut sys = model.system(device);
    let z = model.static_state();
    sys.prepare(0.0, &z, g);
    let r: Vec<f64> = (0..nz)
        .map(|i| ((i * 37) % 11) as f64 / 11.0 - 0.5)
        .collect();
    let mut x = r.clone();
    sys.solve(&mut x);
    let back = apply(a, g, &x);
    let scale = r.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    for i in 0..nz {
        assert!(
            (back[i] - r[i]).abs() <= 1e-9 * scale,
            "g = {g}: row {i}: (I - gA) x = {} vs r = {}",
            back[i],
            r[i]
        );
    }
}

/// Every eigenvalue of `a` has a distinct partner in `b` within `tol`,
/// relative to `max(|z|, 1)` (the nearest unused one, greedily).
pub fn same_spectrum(a: &[Complex64], b: &[Complex64], tol: f64) {
    assert_eq!(a.len(), b.len(), "spectra of different sizes");
    let mut used = vec![false; b.len()];
    for z in a {
        let (k, d) = b
            .iter()
            .enumerate()
            .filter(|(k, _)| !used[*k])
            .map(|(k, w)| (k, (z - w).norm() / z.norm().max(1.0)))
            .min_by(|x, y| x.1.total_cmp(&y.1))
            .unwrap();
        assert!(d < tol, "eigenvalue {z}: nearest partner {} at {d:e}", b[k]);
        used[k] = true;
    }
}

/// The default parameters at `n` elements for `duration` s in a turbulent
/// wind of I_u = 10 %.
pub fn windy_params(n: usize, duration: f64) -> rwiv::Params {
    let mut p = rwiv::Params::default();
    p.cable.elements = n;
    p.simulation.duration_s = duration;
    p.turbulence.intensity_u = 0.1;
    p
}

/// One run of `case` at `u0` in the turbulent wind of `p` and `seed`.
pub fn buffeted_run(
    p: &rwiv::Params,
    u0: f64,
    seed: u64,
    case: rwiv::ControlCase,
) -> rwiv::Simulation {
    let model = CableRivuletModel::assemble(p, &rwiv::AeroData::default(), u0)
        .unwrap()
        .with_turbulence(seed)
        .unwrap();
    rwiv::simulate(&model, case, rwiv::Record::Midspan).unwrap()
}
