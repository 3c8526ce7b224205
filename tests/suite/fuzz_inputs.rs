//! Property-based hardening: arbitrary bytes and TOML documents to the config
//! and table parsers, arbitrary finite and non-finite values to every
//! parameter. Nothing panics, and every refusal names a field, a section or a
//! line.

use proptest::prelude::*;
use rwiv::{
    AeroCoefficients, AeroData, CableRivuletModel, OdeSystem, Params, RivuletEquilibrium,
    StudyConfig,
};

/// Every f64 a user can type, and the awkward ones.
fn any_number() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>(),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-0.0),
        Just(f64::MIN_POSITIVE),
        Just(1e-300),
        Just(1e300),
        -1e7..1e7f64,
        -10.0..10.0f64,
    ]
}

/// The f64 fields of `Params`, by their config names.
type Setter = fn(&mut Params, f64);
const FIELDS: &[(&str, Setter)] = &[
    ("cable.length", |p, v| p.cable.length = v),
    ("cable.diameter", |p, v| p.cable.diameter = v),
    ("cable.tension", |p, v| p.cable.tension = v),
    ("cable.mass_per_length", |p, v| p.cable.mass_per_length = v),
    ("cable.damping_ratio", |p, v| p.cable.damping_ratio = v),
    ("wind.inclination_deg", |p, v| p.wind.inclination_deg = v),
    ("wind.yaw_deg", |p, v| p.wind.yaw_deg = v),
    ("wind.influence_factor", |p, v| p.wind.influence_factor = v),
    ("wind.air_density", |p, v| p.wind.air_density = v),
    ("rivulet.damping_ratio", |p, v| p.rivulet.damping_ratio = v),
    ("rivulet.damping_exponent", |p, v| {
        p.rivulet.damping_exponent = v
    }),
    ("rivulet.frequency_rad_s", |p, v| {
        p.rivulet.frequency_rad_s = Some(v)
    }),
    ("damper.position_m", |p, v| p.damper.position_m = v),
    ("damper.coefficient", |p, v| {
        p.damper.coefficient = rwiv::DamperCoefficient::Value(v)
    }),
    ("control.rivulet_velocity_std", |p, v| {
        p.control.rivulet_velocity_std = v
    }),
    ("control.target_damping_ratio", |p, v| {
        p.control.modal.target_damping_ratio = rwiv::DampingTarget::All(v)
    }),
    ("control.actuator_position_m", |p, v| {
        p.control.actuator.position_m = Some(v)
    }),
    ("initial.perturbation_m", |p, v| {
        p.initial.perturbation_m = v
    }),
    ("initial.rivulet_angle_rad", |p, v| {
        p.initial.rivulet_angle_rad = v
    }),
    ("solver.rtol", |p, v| p.solver.rtol = v),
    ("solver.atol", |p, v| p.solver.atol = v),
    ("solver.max_step_s", |p, v| p.solver.max_step_s = Some(v)),
    ("simulation.duration_s", |p, v| p.simulation.duration_s = v),
    ("simulation.output_interval_s", |p, v| {
        p.simulation.output_interval_s = v
    }),
    ("simulation.max_displacement_ratio", |p, v| {
        p.simulation.max_displacement_ratio = v
    }),
    ("simulation.max_time_outside_table_s", |p, v| {
        p.simulation.max_time_outside_table_s = v
    }),
    ("simulation.max_record_mib", |p, v| {
        p.simulation.max_record_mib = v
    }),
];

/// The sections and keys a config may hold, plus some it may not.
const KEYS: &[(&str, &str)] = &[
    ("cable", "tension"),
    ("cable", "elements"),
    ("cable", "length"),
    ("wind", "yaw_deg"),
    ("wind", "air_density"),
    ("rivulet", "damping_ratio"),
    ("rivulet", "frequency_rad_s"),
    ("damper", "coefficient"),
    ("damper", "target_mode"),
    ("control", "modes"),
    ("control", "target_damping_ratio"),
    ("control", "target_poles"),
    ("initial", "perturbation_mode"),
    ("solver", "max_steps"),
    ("solver", "max_step_s"),
    ("simulation", "duration_s"),
    ("data", "aero"),
    ("cable", "tensoin"),
    ("wnd", "yaw_deg"),
];

fn toml_value() -> impl Strategy<Value = String> {
    prop_oneof![
        any_number().prop_map(|v| {
            if v.is_nan() {
                "nan".to_owned()
            } else if v.is_infinite() {
                if v > 0.0 { "inf".into() } else { "-inf".into() }
            } else {
                format!("{v:?}")
            }
        }),
        any::<i64>().prop_map(|v| v.to_string()),
        (0i64..60).prop_map(|v| v.to_string()),
        "[a-zA-Z ]{0,10}".prop_map(|s| format!("\"{s}\"")),
        Just("\"optimal\"".to_owned()),
        Just("\"unstable\"".to_owned()),
        Just("true".to_owned()),
        prop::collection::vec(-3i64..60, 0..4).prop_map(|v| format!("{v:?}")),
        Just("[[-0.1, 3.0], [-0.1, -3.0]]".to_owned()),
        Just("{ a = 1 }".to_owned()),
    ]
}

fn toml_document() -> impl Strategy<Value = String> {
    prop::collection::vec((0..KEYS.len(), toml_value()), 0..6).prop_map(|entries| {
        let mut doc = String::new();
        for (k, v) in entries {
            let (section, key) = KEYS[k];
            doc.push_str(&format!("[{section}]\n{key} = {v}\n"));
        }
        doc
    })
}

/// A refusal is useful if it points somewhere.
fn names_a_place(msg: &str) -> bool {
    msg.contains('`') || msg.contains("line ") || msg.contains("data row")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, .. ProptestConfig::default() })]

    #[test]
    fn arbitrary_bytes_as_tables(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        for e in [
            AeroCoefficients::from_csv("t.csv", &text).err(),
            RivuletEquilibrium::from_csv("t.csv", &text).err(),
        ].into_iter().flatten() {
            prop_assert!(e.to_string().contains("table `t.csv`"), "{e}");
        }
    }

    #[test]
    fn near_tables(rows in prop::collection::vec((any_number(), any_number(), any_number()), 0..6),
                   sep in prop_oneof![Just(","), Just(";"), Just(", ")]) {
        let mut text = String::from("phi_deg,cl,cd\n");
        for (a, b, c) in &rows {
            text.push_str(&format!("{a}{sep}{b}{sep}{c}\n"));
        }
        match AeroCoefficients::from_csv("t.csv", &text) {
            Ok(t) => {
                // A table that is accepted evaluates to finite numbers anywhere.
                let (cl, cd) = t.eval(-50.0);
                prop_assert!(cl.is_finite() && cd.is_finite());
            }
            Err(e) => prop_assert!(names_a_place(&e.to_string()), "{e}"),
        }
    }

    #[test]
    fn arbitrary_bytes_as_config(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
        let text = String::from_utf8_lossy(&bytes);
        if let Err(e) = StudyConfig::from_toml(&text, "c.toml") {
            prop_assert!(e.to_string().starts_with("config `c.toml`"), "{e}");
        }
    }

    #[test]
    fn arbitrary_config_documents(doc in toml_document()) {
        match StudyConfig::from_toml(&doc, "c.toml") {
            Ok(cfg) => {
                if let Err(e) = cfg.params.validate() {
                    prop_assert!(e.to_string().contains(&format!("`{}`", e.field)), "{e}");
                }
            }
            Err(e) => prop_assert!(names_a_place(&e.to_string()) || e.to_string().contains("line"), "{doc}\n{e}"),
        }
    }

    #[test]
    fn arbitrary_values_in_every_field(k in 0..FIELDS.len(), v in any_number()) {
        let (name, set) = FIELDS[k];
        let mut p = Params::default();
        p.cable.elements = 8;
        p.simulation.duration_s = 0.5;
        set(&mut p, v);
        match p.validate() {
            Err(e) => {
                prop_assert!(FIELDS.iter().any(|(f, _)| *f == e.field) || e.field.contains('.'), "{e}");
                prop_assert!(e.to_string().contains(&format!("`{}`", e.field)), "{e}");
                if !v.is_finite() {
                    prop_assert!(!e.value.is_empty());
                }
            }
            Ok(()) => {
                prop_assert!(v.is_finite(), "{name} = {v} accepted");
                // An accepted value assembles (or is refused by name) and gives a finite RHS.
                if let Ok(model) = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0) {
                    let z = model.initial_state();
                    let mut dz = vec![0.0; z.len()];
                    model.system(None).rhs(0.0, &z, &mut dz);
                    prop_assert!(dz.iter().all(|x| x.is_finite()), "{name} = {v}");
                }
            }
        }
    }
}
