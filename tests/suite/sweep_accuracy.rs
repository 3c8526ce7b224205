//! The default sweep (default method and tolerance) against the reference made
//! by DOPRI5 at rtol 1e-9 (`tests/data/sweep_reference.csv`, see its README):
//! every peak and steady midspan amplitude within 1 % (or 1 mm, whichever is
//! larger), every peak force within 2 %.

use rwiv::{AeroData, ControlCase, Params, sweep, wind_speed_grid};

struct Row {
    wind: f64,
    case: String,
    peak: f64,
    steady: f64,
    force: f64,
}

fn reference() -> Vec<Row> {
    let text = include_str!("../data/sweep_reference.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    let (w, c, p, s, f, st) = (
        col("wind_speed_mps"),
        col("case"),
        col("peak_midspan_m"),
        col("steady_midspan_m"),
        col("peak_force_n"),
        col("status"),
    );
    lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            assert_eq!(v[st], "ok", "{l}");
            Row {
                wind: v[w].parse().unwrap(),
                case: v[c].to_owned(),
                peak: v[p].parse().unwrap(),
                steady: v[s].parse().unwrap(),
                force: v[f].parse().unwrap(),
            }
        })
        .collect()
}

#[test]
fn the_default_sweep_matches_the_tight_tolerance_reference() {
    let reference = reference();
    let speeds = wind_speed_grid(6.0, 14.0, 0.5).unwrap();
    let points = sweep(
        &Params::default(),
        &AeroData::default(),
        &speeds,
        &ControlCase::ALL,
        &|_| {},
    )
    .unwrap();
    assert_eq!(points.len(), reference.len());
    let mut worst = 0.0f64;
    for (p, r) in points.iter().zip(&reference) {
        assert_eq!((p.wind_speed, p.case.name()), (r.wind, r.case.as_str()));
        let s = p
            .result
            .as_ref()
            .unwrap_or_else(|e| panic!("{} {}: {e}", r.wind, r.case));
        for (what, got, want, rel, abs) in [
            ("peak midspan", s.peak_midspan_m, r.peak, 0.01, 1e-3),
            ("steady midspan", s.steady_midspan_m, r.steady, 0.01, 1e-3),
            ("peak force", s.peak_force_n, r.force, 0.02, 0.0),
        ] {
            let tol = (rel * want.abs()).max(abs).max(1e-12);
            let used = (got - want).abs() / tol;
            worst = worst.max(used);
            assert!(
                used <= 1.0,
                "U0 = {} m/s, {}: {what} {got:.6e} against the reference {want:.6e} ({:.2} of the tolerance)",
                r.wind,
                r.case,
                used
            );
        }
    }
    // The margin, for the record (benches/README.md quotes it).
    eprintln!("worst point used {:.0} % of its tolerance", 100.0 * worst);
}
