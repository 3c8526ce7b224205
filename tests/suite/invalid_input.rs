//! Every class of invalid input is refused at assembly with an error naming the
//! field (or table line) and the value.

use rwiv::{
    AeroCoefficients, AeroData, CableRivuletModel, DamperCoefficient, Params, RivuletEquilibrium,
    RwivError, TableError,
};

fn assemble(p: &Params, u0: f64) -> Result<CableRivuletModel, RwivError> {
    CableRivuletModel::assemble(p, &AeroData::default(), u0)
}

fn expect_param_error(mutate: impl Fn(&mut Params), field: &str, value: &str) {
    let mut p = Params::default();
    mutate(&mut p);
    let err = assemble(&p, 9.0).expect_err(field);
    let msg = err.to_string();
    assert!(matches!(err, RwivError::Param(_)), "{msg}");
    assert!(msg.contains(&format!("`{field}`")), "{msg}");
    assert!(msg.contains(&format!("= {value}")), "{msg}");
    assert!(err.is_input_error());
}

#[test]
fn negative_zero_and_nan_parameters() {
    expect_param_error(|p| p.cable.tension = -1.147e6, "cable.tension", "-1147000");
    expect_param_error(|p| p.cable.tension = 0.0, "cable.tension", "0");
    expect_param_error(
        |p| p.cable.mass_per_length = f64::NAN,
        "cable.mass_per_length",
        "NaN",
    );
    expect_param_error(|p| p.cable.length = -150.0, "cable.length", "-150");
    expect_param_error(|p| p.cable.diameter = 0.0, "cable.diameter", "0");
    expect_param_error(
        |p| p.cable.damping_ratio = f64::NAN,
        "cable.damping_ratio",
        "NaN",
    );
    expect_param_error(|p| p.wind.air_density = -1.25, "wind.air_density", "-1.25");
    expect_param_error(
        |p| p.wind.influence_factor = 1.5,
        "wind.influence_factor",
        "1.5",
    );
    expect_param_error(
        |p| p.rivulet.damping_ratio = -10.0,
        "rivulet.damping_ratio",
        "-10",
    );
    expect_param_error(
        |p| p.rivulet.frequency_rad_s = Some(f64::NAN),
        "rivulet.frequency_rad_s",
        "NaN",
    );
    expect_param_error(|p| p.damper.position_m = 0.0, "damper.position_m", "0");
    expect_param_error(
        |p| p.damper.coefficient = DamperCoefficient::Value(f64::NAN),
        "damper.coefficient",
        "NaN",
    );
    expect_param_error(
        |p| p.simulation.output_interval_s = -0.02,
        "simulation.output_interval_s",
        "-0.02",
    );
}

#[test]
fn fewer_than_two_elements() {
    expect_param_error(|p| p.cable.elements = 1, "cable.elements", "1");
    expect_param_error(|p| p.cable.elements = 0, "cable.elements", "0");
    // N = 2 (one free node) is the smallest model and works.
    let mut p = Params::default();
    p.cable.elements = 2;
    p.initial.perturbation_mode = 1;
    assert_eq!(assemble(&p, 9.0).unwrap().layout().dim(), 6);
}

#[test]
fn tolerances_must_be_positive() {
    expect_param_error(|p| p.solver.rtol = 0.0, "solver.rtol", "0");
    expect_param_error(|p| p.solver.rtol = -1e-6, "solver.rtol", "-1e-6");
    expect_param_error(|p| p.solver.atol = 0.0, "solver.atol", "0");
    expect_param_error(|p| p.solver.atol = f64::NAN, "solver.atol", "NaN");
    expect_param_error(|p| p.solver.max_steps = 0, "solver.max_steps", "0");
}

#[test]
fn short_unsorted_and_malformed_tables() {
    let short =
        AeroCoefficients::from_csv("a.csv", "# note\nphi_deg,cl,cd\n-50,1.0,1.2\n").unwrap_err();
    assert!(
        matches!(
            short,
            TableError::TooShort {
                rows: 1,
                min: 2,
                ..
            }
        ),
        "{short}"
    );
    assert!(short.to_string().contains("a.csv"));

    let unsorted =
        AeroCoefficients::from_csv("a.csv", "phi_deg,cl,cd\n0,1,1\n-1,1,1\n").unwrap_err();
    assert!(unsorted.to_string().contains("line 3"), "{unsorted}");
    assert!(
        unsorted.to_string().contains("`phi_deg` = -1"),
        "{unsorted}"
    );

    let repeated =
        RivuletEquilibrium::from_csv("r.csv", "u0_mps,theta0_deg\n0,80\n5,70\n5,60\n").unwrap_err();
    assert!(
        matches!(repeated, TableError::NotIncreasing { line: 4, .. }),
        "{repeated}"
    );

    let nan =
        RivuletEquilibrium::from_csv("r.csv", "u0_mps,theta0_deg\n0,80\n5,nan\n").unwrap_err();
    assert!(nan.to_string().contains("not finite"), "{nan}");

    let ragged = AeroCoefficients::from_arrays(&[0.0, 1.0], &[1.0, 1.0], &[1.0]).unwrap_err();
    assert!(matches!(ragged, TableError::Parse { .. }), "{ragged}");

    // Array input builds the same table as CSV.
    let a = AeroCoefficients::from_arrays(&[0.0, 2.0], &[1.0, 3.0], &[0.5, 0.5]).unwrap();
    assert_eq!(a.eval(1.0), (2.0, 0.5));
}

#[test]
fn wind_speed_outside_the_theta0_table() {
    for u0 in [-0.5, 20.01, 35.0] {
        let err = assemble(&Params::default(), u0).unwrap_err();
        assert!(matches!(err, RwivError::Model(_)), "{err}");
        assert!(err.to_string().contains("[0, 20] m/s"), "{err}");
    }
    // Not a number is not "outside the table": it is named as such.
    for (u0, shown) in [(f64::NAN, "NaN"), (f64::INFINITY, "inf")] {
        let err = assemble(&Params::default(), u0).unwrap_err();
        assert!(matches!(err, RwivError::Model(_)), "{err}");
        assert_eq!(
            err.to_string(),
            format!("wind speed {shown} m/s: must be a finite number")
        );
    }
    // A huge value is echoed in scientific notation, not as 301 digits.
    let err = assemble(&Params::default(), 1e300).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("wind speed 1e300 m/s is outside"),
        "{err}"
    );
    // The ends are inside.
    assert!(assemble(&Params::default(), 0.0).is_ok());
    assert!(assemble(&Params::default(), 20.0).is_ok());
}
