//! One feedback for every device: the generic closed loop of LTI blocks
//! (`control::feedback`) against the closed loop written out by hand (the
//! `[e, e_hat, f_a]` matrix `closed_loop_matrix` used to assemble itself),
//! for an observer with accelerometers (feed-through `D`), with and without
//! an actuator lag, and a full-state gain with a lag; and a device set of a
//! damper and a controller against the damper in the plant plus the
//! controller's feedback.

use faer::Mat;
use rwiv::control::{
    self, ControllerDesign, Devices, OutputEquation, PassiveDamper, closed_loop, design_controller,
    output_equation,
};
use rwiv::{
    AeroData, CableRivuletModel, Device, DeviceParams, Feedback, Params, Quantity, SensorParams,
    StateSpace, linearize,
};

fn sensor(quantity: Quantity, position_m: f64) -> SensorParams {
    SensorParams {
        quantity,
        position_m,
        noise_std: None,
    }
}

/// The closed loop as it was assembled by hand before the generic feedback.
fn by_hand(d: &ControllerDesign, plant: &StateSpace) -> Mat<f64> {
    let nz = plant.layout.dim();
    let obs = d.kalman.as_ref();
    let tau = d.controller.actuator.time_constant_s;
    let dim = nz + obs.map_or(0, |_| nz) + usize::from(tau.is_some());
    let mut m = Mat::<f64>::zeros(dim, dim);
    let mut fcoef = vec![0.0; dim];
    for i in 0..nz {
        for j in 0..nz {
            m[(i, j)] = plant.a[(i, j)];
        }
        fcoef[i] = plant.b[i];
    }
    let mut kvec = vec![0.0; dim];
    if let Some(k) = obs {
        let own = &d.state_space;
        let plant_out = output_equation(plant, &k.sensors);
        let OutputEquation { c, d: dd } = &k.output;
        let l = &k.gain;
        let s = l.ncols();
        for i in 0..nz {
            for j in 0..nz {
                let (mut lc_p, mut lc) = (0.0, 0.0);
                for r in 0..s {
                    lc_p += l[(i, r)] * plant_out.c[(r, j)];
                    lc += l[(i, r)] * c[(r, j)];
                }
                m[(nz + i, j)] = lc_p;
                m[(nz + i, nz + j)] = own.a[(i, j)] - lc;
            }
            let ld: f64 = (0..s).map(|r| l[(i, r)] * (plant_out.d[r] - dd[r])).sum();
            fcoef[nz + i] = own.b[i] + ld;
            kvec[nz + i] = d.gain[i];
        }
    } else {
        kvec[..nz].copy_from_slice(&d.gain);
    }
    match tau {
        Some(tau) => {
            let fa = dim - 1;
            for (i, c) in fcoef.iter().enumerate().take(fa) {
                m[(i, fa)] += c;
            }
            for (j, k) in kvec.iter().enumerate() {
                m[(fa, j)] -= k / tau;
            }
            m[(fa, fa)] -= 1.0 / tau;
        }
        None => {
            for (i, c) in fcoef.iter().enumerate() {
                for (j, k) in kvec.iter().enumerate() {
                    m[(i, j)] -= c * k;
                }
            }
        }
    }
    m
}

fn assert_close(a: &Mat<f64>, b: &Mat<f64>, what: &str) {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()), "{what}");
    let scale = (0..b.nrows())
        .flat_map(|i| (0..b.ncols()).map(move |j| (i, j)))
        .fold(0.0f64, |m, (i, j)| m.max(b[(i, j)].abs()));
    for i in 0..b.nrows() {
        for j in 0..b.ncols() {
            assert!(
                (a[(i, j)] - b[(i, j)]).abs() <= 1e-12 * scale,
                "{what}: ({i}, {j}) {} vs {}",
                a[(i, j)],
                b[(i, j)]
            );
        }
    }
}

fn base() -> Params {
    let mut p = Params::default();
    p.cable.elements = 10;
    p.control.design = rwiv::DesignMethod::Lqr;
    p
}

#[test]
fn the_generic_feedback_is_the_hand_built_closed_loop() {
    let mut cases = Vec::new();
    for tau in [None, Some(0.05)] {
        let mut p = base();
        p.control.feedback = Feedback::Observer;
        p.control.sensors = vec![
            sensor(Quantity::Velocity, 3.0),
            sensor(Quantity::Acceleration, 75.0),
            sensor(Quantity::Displacement, 45.0),
        ];
        p.control.actuator.time_constant_s = tau;
        cases.push(p);
    }
    let mut p = base();
    p.control.actuator.time_constant_s = Some(0.05);
    cases.push(p);
    cases.push(base());
    for p in cases {
        let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
        let d = design_controller(&model).unwrap();
        // On its own plant and on another (sigma 0.3, 10 m/s).
        let mut q = p.clone();
        q.control.rivulet_velocity_std = 0.3;
        let other = CableRivuletModel::assemble(&q, &AeroData::default(), 10.0).unwrap();
        for plant in [d.state_space.clone(), linearize(&other, &[]).unwrap()] {
            let what = format!(
                "feedback {:?}, tau {:?}",
                p.control.feedback, p.control.actuator.time_constant_s
            );
            assert_close(
                &d.closed_loop_matrix(&plant).unwrap(),
                &by_hand(&d, &plant),
                &what,
            );
        }
        // The case's closed loop is the controller's on the running plant.
        let case = control::build(&model, rwiv::ControlCase::Active)
            .unwrap()
            .unwrap();
        let plant = linearize(&model, &[]).unwrap();
        assert_close(
            &closed_loop(&model, case.as_ref()).unwrap(),
            &by_hand(&d, &plant),
            "case",
        );
    }
}

#[test]
fn a_damper_and_a_controller_close_one_loop() {
    // Devices [damper at 3 m, active at 75 m]: the damper in the plant's C,
    // the controller fed back around it.
    let mut p = base();
    p.control.actuator.position_m = Some(75.0);
    p.devices = vec![
        DeviceParams::Viscous {
            position_m: 3.0,
            coefficient: rwiv::DamperCoefficient::Value(1e5),
            target_mode: 1,
        },
        DeviceParams::Active,
    ];
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let set = control::build_devices(&model).unwrap();
    let damper = PassiveDamper::at(&model, 3.0, rwiv::DamperCoefficient::Value(1e5), 1).unwrap();
    let d = design_controller(&model).unwrap();
    let damped = linearize(&model, std::slice::from_ref(&damper.dashpot)).unwrap();
    assert_close(
        &closed_loop(&model, &set).unwrap(),
        &by_hand(&d, &damped),
        "set",
    );
    // A set of one device is the device.
    let one = Devices::new(vec![Box::new(damper.clone())]);
    assert_close(
        &closed_loop(&model, &one).unwrap(),
        &closed_loop(&model, &damper).unwrap(),
        "one",
    );
    assert_eq!(one.linearization(), damper.linearization());
}

#[test]
fn the_plant_is_a_true_abcd_with_a_column_per_port() {
    // B has a column per force port (the actuator's is b); C, D of sensors
    // agree with the observer's output equation on the actuator's column,
    // and an accelerometer's D on another port is its u'' row of B.
    let mut p = base();
    p.control.actuator.position_m = Some(75.0);
    p.devices = vec![DeviceParams::Viscous {
        position_m: 140.0,
        coefficient: rwiv::DamperCoefficient::Value(1e5),
        target_mode: 1,
    }];
    let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    let plant = linearize(&model, &[]).unwrap();
    assert_eq!(plant.ports.len(), 3, "actuator, damper, device");
    assert_eq!(plant.ports[0], plant.actuator);
    for i in 0..plant.b.len() {
        assert_eq!(plant.inputs[(i, 0)], plant.b[i]);
    }
    let sensors = [
        (
            Quantity::Velocity,
            model.cable().locate(3.0, false).unwrap(),
        ),
        (
            Quantity::Acceleration,
            model.cable().locate(100.0, false).unwrap(),
        ),
    ];
    let (c, d) = plant.outputs(&sensors);
    let placed: Vec<_> = sensors
        .iter()
        .map(|&(quantity, point)| rwiv::control::PlacedSensor {
            quantity,
            point,
            noise_std: 1.0,
        })
        .collect();
    let oe = output_equation(&plant, &placed);
    assert_close(&c, &oe.c, "C");
    for r in 0..2 {
        assert_eq!(d[(r, 0)], oe.d[r]);
    }
    assert_eq!(d[(0, 2)], 0.0, "a velocity sensor has no feed-through");
    let ud0 = plant.layout.u_dot().start;
    let acc: f64 = sensors[1]
        .1
        .weights()
        .map(|(n, w)| w * plant.inputs[(ud0 + n.index(), 2)])
        .sum();
    assert_eq!(d[(1, 2)], acc);
    assert!(acc != 0.0);
}
