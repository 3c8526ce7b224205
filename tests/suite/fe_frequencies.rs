//! FE cable frequencies against the taut string (exact), their O(h^2) convergence,
//! and the closed-form FE frequencies against an independent eigen-solve of the
//! assembled matrices (nalgebra).

use nalgebra::DMatrix;
use rwiv::cable::Cable;
use rwiv::exact::taut_string_frequency_hz;
use rwiv::{CableParams, TautString};

fn cable(n: usize) -> Cable {
    Cable::new(&CableParams {
        elements: n,
        ..CableParams::default()
    })
}

fn string(p: &CableParams) -> TautString {
    TautString {
        length: p.length,
        tension: p.tension,
        mass_per_length: p.mass_per_length,
    }
}

fn fe_frequency_hz(c: &Cable, mode: usize) -> f64 {
    c.circular_frequency(mode) / (2.0 * std::f64::consts::PI)
}

#[test]
fn first_five_frequencies_match_the_taut_string() {
    let p = CableParams::default();
    let c = cable(50);
    for n in 1..=5 {
        let exact = taut_string_frequency_hz(&string(&p), n);
        let fe = fe_frequency_hz(&c, n);
        // Consistent mass overestimates: relative error ~ (n pi / N)^2 / 24.
        let bound = (n as f64 * std::f64::consts::PI / 50.0).powi(2) / 24.0 * 1.05;
        let rel = fe / exact - 1.0;
        assert!(
            rel > 0.0 && rel < bound,
            "mode {n}: fe {fe} Hz, string {exact} Hz, rel {rel:e}"
        );
    }
    // The paper's cable: f1 = 0.5 Hz, to 4 digits.
    assert!((fe_frequency_hz(&c, 1) - 0.49997).abs() < 1e-4);
}

#[test]
fn frequencies_converge_as_h_squared() {
    let p = CableParams::default();
    for mode in 1..=5 {
        let exact = taut_string_frequency_hz(&string(&p), mode);
        let err = |n: usize| (fe_frequency_hz(&cable(n), mode) / exact - 1.0).abs();
        for n in [20, 40, 80] {
            let order = (err(n) / err(2 * n)).log2();
            assert!(
                (order - 2.0).abs() < 0.02,
                "mode {mode}, N = {n}: observed order {order}"
            );
        }
    }
}

#[test]
fn closed_form_equals_an_independent_generalized_eigensolve() {
    for n in [5, 12, 31] {
        let c = cable(n);
        let nf = c.free_nodes();
        let m = DMatrix::from_fn(nf, nf, |i, j| c.mass.to_dense()[i][j]);
        let k = DMatrix::from_fn(nf, nf, |i, j| c.stiffness.to_dense()[i][j]);
        // K phi = w^2 M phi  ->  L^-1 K L^-T with M = L L^T.
        let l = m.clone().cholesky().expect("M0 is SPD").l();
        let linv = l.try_inverse().unwrap();
        let a = &linv * k * linv.transpose();
        let mut w2: Vec<f64> = a.symmetric_eigen().eigenvalues.iter().copied().collect();
        w2.sort_by(f64::total_cmp);
        for (mode, &lam) in w2.iter().enumerate() {
            let closed = c.circular_frequency(mode + 1).powi(2);
            assert!(
                (lam - closed).abs() <= 1e-10 * closed,
                "N = {n}, mode {}: {lam} vs {closed}",
                mode + 1
            );
        }
    }
}
