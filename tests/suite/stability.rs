//! The stability diagram from the linear model: the unstable band of the
//! shipped data, its edges independent of the mesh, and the edges where the
//! largest real part changes sign.

use rwiv::stability::{max_real_part, stability_diagram, yaw_map};
use rwiv::{AeroData, ControlCase, Params, wind_speed_grid};

fn params(n: usize) -> Params {
    let mut p = Params::default();
    p.cable.elements = n;
    p
}

#[test]
fn the_band_edges_do_not_depend_on_the_mesh() {
    let data = AeroData::default();
    let speeds = wind_speed_grid(6.0, 14.0, 0.1).unwrap();
    let d50 = stability_diagram(&params(50), &data, &speeds, ControlCase::None, 3).unwrap();
    let d20 = stability_diagram(&params(20), &data, &speeds, ControlCase::None, 3).unwrap();
    assert!(!d50.bands.is_empty());
    assert_eq!(d50.bands.len(), d20.bands.len());
    for (a, b) in d50.bands.iter().zip(&d20.bands) {
        assert!(a.from_is_edge && a.to_is_edge, "{a:?}");
        assert!((a.from_mps - b.from_mps).abs() < 1e-3, "{a:?} vs {b:?}");
        assert!((a.to_mps - b.to_mps).abs() < 1e-3, "{a:?} vs {b:?}");
        // The edges are where the largest real part changes sign.
        let p = params(50);
        assert!(max_real_part(&p, &data, a.from_mps - 1e-3, ControlCase::None).unwrap() < 0.0);
        assert!(max_real_part(&p, &data, a.from_mps + 1e-3, ControlCase::None).unwrap() > 0.0);
        assert!(max_real_part(&p, &data, a.to_mps - 1e-3, ControlCase::None).unwrap() > 0.0);
        assert!(max_real_part(&p, &data, a.to_mps + 1e-3, ControlCase::None).unwrap() < 0.0);
    }
    // Inside the band the unstable eigenvalue is the tracked cable mode 1.
    let m1 = &d50.modes[0];
    assert_eq!(m1.cable_mode, 1);
    for (k, &u) in d50.wind_speeds.iter().enumerate() {
        if u > d50.bands[0].from_mps + 0.05 && u < d50.bands[0].to_mps - 0.05 {
            assert!(m1.real_part[k] > 0.0, "U0 = {u}: {}", m1.real_part[k]);
            assert!(
                (m1.real_part[k] - d50.max_real_part[k]).abs() < 1e-9,
                "U0 = {u}"
            );
        }
    }
}

#[test]
fn every_case_runs_and_the_yaw_map_agrees_with_the_diagram() {
    let data = AeroData::default();
    let speeds = wind_speed_grid(8.0, 12.0, 0.5).unwrap();
    let p = params(20);
    let none = stability_diagram(&p, &data, &speeds, ControlCase::None, 1).unwrap();
    let active = stability_diagram(&p, &data, &speeds, ControlCase::Active, 1).unwrap();
    assert!(none.max_real_part.iter().any(|&r| r > 0.0));
    // At 9 m/s (index 2) the controller moves the galloping mode-1 pair
    // (Re = +2.35 1/s) to its target; the largest real part left belongs to an
    // eigenvalue it does not control.
    assert!(none.max_real_part[2] > 2.0, "{:?}", none.max_real_part);
    assert!(
        active.max_real_part[2] < none.max_real_part[2] - 0.3,
        "{:?}",
        active.max_real_part
    );
    let map = yaw_map(&p, &data, &speeds[..3], &[0.0, 45.0], ControlCase::None).unwrap();
    assert_eq!(map.len(), 6);
    assert_eq!(map[3], none.max_real_part[0]);
}
