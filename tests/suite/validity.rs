//! The divergence guard on the Table-1 cable at 9 m/s, where RWIV grows from the
//! 5 mm perturbation to about 1.1 m: each limit ends the run as `diverged`
//! when (and only when) the response crosses it.

use rwiv::{
    AeroCoefficients, AeroData, CableRivuletModel, IntegrateError, Params, Record, RwivError,
    simulate_with,
};

fn params() -> Params {
    let mut p = Params::default();
    p.cable.elements = 10;
    p.simulation.duration_s = 400.0;
    p
}

fn run(p: &Params, data: &AeroData) -> Result<f64, RwivError> {
    let model = CableRivuletModel::assemble(p, data, 9.0)?;
    simulate_with(&model, None, Record::Midspan).map(|s| s.summary().peak_midspan_m)
}

#[test]
fn the_displacement_limit() {
    let data = AeroData::default();
    let peak = run(&params(), &data).unwrap();
    assert!(peak > 0.5, "the bare cable gallops: {peak}");
    // A limit of 0.15 m (1e-3 L) is crossed on the way up.
    let mut p = params();
    p.simulation.max_displacement_ratio = 1e-3;
    match run(&p, &data).unwrap_err() {
        RwivError::Integrate(IntegrateError::Diverged { time, reason }) => {
            assert!(time > 1.0 && time < 400.0, "{time}");
            assert!(reason.starts_with("|u - u_s| = 0.15"), "{reason}");
            assert!(
                reason.contains("exceeds the validity limit 0.15 m"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_table_range_limit() {
    let data = AeroData::default();
    let model = CableRivuletModel::assemble(&params(), &data, 9.0).unwrap();
    let phi0 = model.load().angle_of_attack_deg(0.0, 0.0);
    // The shipped table cut to +-3 deg about the static angle of attack: the
    // galloping cable leaves it, first briefly, then for long stretches.
    let full = AeroCoefficients::default_surrogate();
    let phi: Vec<f64> = full
        .phi_deg()
        .iter()
        .copied()
        .filter(|x| (x - phi0).abs() <= 3.0)
        .collect();
    let cl: Vec<f64> = phi.iter().map(|&x| full.eval(x).0).collect();
    let cd: Vec<f64> = phi.iter().map(|&x| full.eval(x).1).collect();
    let cut = AeroData {
        coefficients: AeroCoefficients::from_arrays(&phi, &cl, &cd).unwrap(),
        equilibrium: data.equilibrium.clone(),
    };
    let mut p = params();
    p.simulation.max_time_outside_table_s = 0.2;
    match run(&p, &cut).unwrap_err() {
        RwivError::Integrate(IntegrateError::Diverged { reason, .. }) => {
            assert!(reason.contains("angle of attack of element"), "{reason}");
            assert!(
                reason.contains("longer than simulation.max_time_outside_table_s = 0.2 s"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
    // With the guard opened wide the same run completes.
    p.simulation.max_time_outside_table_s = 1e6;
    assert!(run(&p, &cut).is_ok());
}

#[test]
fn the_static_deflection_limit() {
    let mut p = params();
    // Half the default limit's worth of static sag is fine, beyond it is not.
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let sag = model
        .static_displacement()
        .iter()
        .fold(0.0f64, |m, u| m.max(u.abs()));
    p.simulation.max_displacement_ratio = 0.5 * sag / p.cable.length;
    p.initial.perturbation_m = 0.0;
    match run(&p, &AeroData::default()).unwrap_err() {
        RwivError::Integrate(IntegrateError::Diverged { time, reason }) => {
            assert_eq!(time, 0.0);
            assert!(
                reason.starts_with("the static deflection under the mean wind"),
                "{reason}"
            );
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_short_record_is_flagged_unsettled() {
    let data = AeroData::default();
    let summary = |duration: f64, u0: f64| {
        let mut p = Params::default();
        p.simulation.duration_s = duration;
        let model = CableRivuletModel::assemble(&p, &data, u0).unwrap();
        simulate_with(&model, None, Record::Midspan)
            .unwrap()
            .summary()
    };
    // 30 s at 9 m/s: still growing from the 5 mm perturbation, "steady" is the peak.
    let short = summary(30.0, 9.0);
    assert!(!short.settled && short.envelope_ratio > 1.05, "{short:?}");
    assert_eq!(short.steady_midspan_m, short.peak_midspan_m);
    let note = short
        .unsettled_note()
        .expect("an unsettled response has a note");
    let ratio = format!("{:.3} times", short.envelope_ratio);
    assert!(
        note.contains(&ratio) && note.ends_with("(still growing)"),
        "{note}"
    );
    // 600 s (N = 50, the default sweep's point): on the limit cycle.
    let long = summary(600.0, 9.0);
    assert!(
        long.settled && (long.envelope_ratio - 1.0).abs() <= 0.05,
        "{long:?}"
    );
    assert_eq!(long.unsettled_note(), None);
    // At 13 m/s the perturbation dies out: settled at rest.
    let calm = summary(600.0, 13.0);
    assert!(
        calm.settled && calm.steady_midspan_m < 0.01 * calm.peak_midspan_m,
        "{calm:?}"
    );
}
