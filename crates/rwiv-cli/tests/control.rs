//! The active controllers from the command line: LQR, the observer and its
//! sensors, a user's gain file, force limits, fixed gains; bad input.

mod common;

use common::{expect_failure, files, rwiv, text};

const LQG: [&str; 10] = [
    "--design",
    "lqr",
    "--model",
    "cable",
    "--observer",
    "--sensor",
    "velocity@3",
    "--sensor",
    "displacement@75",
    "--elements=10",
];

/// A 5 s simulation at 9 m/s on 10 elements: the quick run the flag tests extend.
const SHORT_RUN: [&str; 7] = [
    "simulate",
    "--wind",
    "9",
    "--duration",
    "5",
    "--elements",
    "10",
];

fn args<'a>(head: &[&'a str], tail: &[&'a str]) -> Vec<&'a str> {
    head.iter().chain(tail).copied().collect()
}

#[test]
fn poles_report_the_observer_design_and_its_robustness() {
    let dir = tempfile::tempdir().unwrap();
    let out = rwiv(
        dir.path(),
        &args(
            &["poles", "--wind", "9", "--json", "--wind-range", "9:11:1"],
            &LQG,
        ),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &j["controller"];
    assert_eq!(c["design"], "lqr");
    assert_eq!(c["feedback"], "observer");
    assert_eq!(c["model"], "cable");
    assert!(c["lqr_relative_residual"].as_f64().unwrap() < 1e-8);
    assert!(c["kalman_relative_residual"].as_f64().unwrap() < 1e-8);
    // 38 regulator and 38 observer poles; the closed loop has both (76).
    assert_eq!(c["regulator_poles"].as_array().unwrap().len(), 38);
    assert_eq!(c["observer_poles"].as_array().unwrap().len(), 38);
    assert_eq!(j["closed_loop"].as_array().unwrap().len(), 76);
    assert_eq!(c["observer_gain"].as_array().unwrap().len(), 38);
    assert_eq!(c["sigma_robustness"].as_array().unwrap().len(), 8);
    let winds: Vec<f64> = c["wind_robustness"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["at"].as_f64().unwrap())
        .collect();
    assert_eq!(winds, vec![9.0, 10.0, 11.0]);
    // The table names the sensors and flags the unstable sigma rows.
    let out = rwiv(dir.path(), &args(&["poles", "--wind", "9"], &LQG));
    let t = text(&out.stdout);
    assert!(t.contains("sensor: velocity at 3.000 m"), "{t}");
    assert!(t.contains("robustness over the rivulet model"), "{t}");
    assert!(t.contains("UNSTABLE"), "{t}");
}

#[test]
fn a_gain_file_runs_like_the_design_that_wrote_it() {
    let dir = tempfile::tempdir().unwrap();
    let common = ["--wind", "9", "--elements", "10", "--duration", "10"];
    let out = rwiv(
        dir.path(),
        &args(
            &["poles", "--design", "lqr", "--save-gain", "k.txt"],
            &common[..4],
        ),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let saved = std::fs::read_to_string(dir.path().join("k.txt")).unwrap();
    assert_eq!(saved.lines().filter(|l| !l.starts_with('#')).count(), 38);
    assert!(saved.contains("# theta1'"), "{saved}");
    let sim = |extra: &[&str], out: &str| {
        let a = args(
            &args(&["simulate", "--control", "active", "--out", out], &common),
            extra,
        );
        let o = rwiv(dir.path(), &a);
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    sim(&["--design", "lqr"], "lqr.csv");
    let report = sim(&["--gain", "k.txt"], "given.csv");
    assert!(report.contains("active given-gain controller"), "{report}");
    let a = std::fs::read_to_string(dir.path().join("lqr.csv")).unwrap();
    let b = std::fs::read_to_string(dir.path().join("given.csv")).unwrap();
    let first = a.lines().zip(b.lines()).position(|(x, y)| x != y);
    assert!(
        first.is_none() && a.lines().count() == b.lines().count(),
        "the given gain must reproduce the LQR run byte for byte; first difference at line {first:?}: {:?} vs {:?}",
        first.map(|i| a.lines().nth(i)),
        first.map(|i| b.lines().nth(i))
    );
}

#[test]
fn the_force_limit_is_reported_and_holds() {
    let dir = tempfile::tempdir().unwrap();
    let out = rwiv(
        dir.path(),
        &args(
            &[
                "simulate",
                "--wind",
                "9",
                "--control",
                "active",
                "--duration",
                "20",
                "--force-limit",
                "1000",
                "--actuator-lag",
                "0.02",
            ],
            &LQG,
        ),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let t = text(&out.stdout);
    assert!(t.contains("against the limit 1000.0 N, saturated"), "{t}");
    assert!(t.contains("actuator lag 0.02 s"), "{t}");
    let csv = std::fs::read_to_string(dir.path().join("ts.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next().unwrap(), "t_s,midspan_m,force_n,demand_n");
    let mut beyond = 0;
    for l in lines {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        assert!(v[2].abs() <= 1000.0, "{l}");
        if v[3].abs() > 1000.0 {
            beyond += 1;
        }
    }
    assert!(
        beyond > 0,
        "the demand never reached the limit: the test would prove nothing"
    );
}

#[test]
fn a_fixed_gain_sweep_names_its_design_speed() {
    let dir = tempfile::tempdir().unwrap();
    let out = rwiv(
        dir.path(),
        &[
            "sweep",
            "--from",
            "9",
            "--to",
            "11",
            "--step",
            "1",
            "--cases",
            "active",
            "--design",
            "lqr",
            "--model",
            "cable",
            "--design-wind",
            "9",
            "--elements",
            "10",
            "--duration",
            "20",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let t = text(&out.stdout) + &text(&out.stderr);
    assert!(t.contains("fixed gain designed at 9 m/s"), "{t}");
    let csv = std::fs::read_to_string(dir.path().join("sweep.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4);
}

#[test]
fn bad_controller_input_is_named_and_writes_nothing() {
    let cases: [(&[&str], &str); 8] = [
        (
            &["--sensor", "speed@3", "--observer"],
            "unknown sensor quantity `speed`",
        ),
        (
            &["--sensor", "velocity@200", "--observer"],
            "control.sensor[1].position_m",
        ),
        (
            &["--sensor", "velocity@0", "--observer"],
            "control.sensor[1].position_m",
        ),
        (&["--observer"], "needs at least one sensor"),
        (
            &["--design", "pid"],
            "control.design `pid`: expected modal, lqr or given",
        ),
        (&["--gain", "short.txt"], "control.gain"),
        (&["--gain", "missing.txt"], "cannot read --gain"),
        (&["--force-limit", "-5"], "control.force_limit_n"),
    ];
    for (extra, message) in cases {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("short.txt"), "1, 2, 3\n").unwrap();
        let a = args(
            &[
                "simulate",
                "--wind",
                "9",
                "--control",
                "active",
                "--elements",
                "10",
            ],
            extra,
        );
        expect_failure(dir.path(), &a, 2, &[message]);
        assert_eq!(files(dir.path()), vec!["short.txt"], "{extra:?}");
    }
    // A robustness sigma below zero: named by core, exit 2.
    let dir = tempfile::tempdir().unwrap();
    expect_failure(
        dir.path(),
        &[
            "poles",
            "--wind",
            "9",
            "--elements",
            "10",
            "--sigma-grid",
            "0,-1",
        ],
        2,
        &["`sigmas` = -1", ">= 0 rad/s"],
    );
    // An unstable mode the sensors cannot see: named, exit 2 (the sensor set
    // the user chose cannot make the design).
    let dir = tempfile::tempdir().unwrap();
    expect_failure(
        dir.path(),
        &[
            // The README's command, at the default N = 50 (its uniform mesh
            // is symmetric: FE mode 2 has its node at midspan).
            "poles",
            "--wind",
            "9",
            "--design",
            "lqr",
            "--observer",
            "--sensor",
            "displacement@75",
        ],
        2,
        &["cannot see the unstable mode"],
    );
}

#[test]
fn simulate_reports_the_integrator_and_its_work() {
    let dir = tempfile::tempdir().unwrap();
    let base = SHORT_RUN;
    let run = |extra: &[&str]| {
        let o = rwiv(dir.path(), &args(&base, extra));
        assert!(o.status.success(), "{}", text(&o.stderr));
        text(&o.stdout)
    };
    let t = run(&["--control", "passive"]);
    assert!(t.contains("integrator: ros34pw2 (rtol 5e-5)"), "{t}");
    assert!(
        t.contains("Jacobian preparations") && t.contains("linear solves"),
        "{t}"
    );
    let t = run(&[
        "--control",
        "passive",
        "--method",
        "dopri5",
        "--rtol",
        "1e-6",
    ]);
    assert!(t.contains("integrator: dopri5 (rtol 1e-6)"), "{t}");
    assert!(!t.contains("linear solves"), "{t}");
    let t = run(&["--control", "active"]);
    assert!(t.contains("integrator: dopri5"), "{t}");
    expect_failure(
        dir.path(),
        &args(&base, &["--method", "euler"]),
        2,
        &["unknown solver method `euler`"],
    );
}

#[test]
fn simulate_overlays_several_cases() {
    let dir = tempfile::tempdir().unwrap();
    let base = SHORT_RUN;
    let o = rwiv(
        dir.path(),
        &args(
            &base,
            &["--control", "none,passive,active", "--plot", "ts.svg"],
        ),
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let t = text(&o.stdout);
    assert_eq!(t.matches("U0 = 9 m/s, case").count(), 3, "{t}");
    assert_eq!(t.matches("wrote ts.csv").count(), 1, "{t}");
    let csv = std::fs::read_to_string(dir.path().join("ts.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "t_s,midspan_m_none,force_n_none,demand_n_none,midspan_m_passive,force_n_passive,demand_n_passive,midspan_m_active,force_n_active,demand_n_active"
    );
    assert_eq!(csv.lines().count(), 1 + 251);
    let svg = std::fs::read_to_string(dir.path().join("ts.svg")).unwrap();
    assert!(svg.contains("passive") && svg.contains("active"));
    for (extra, message) in [
        (&["--control", "none,none"][..], "lists `none` twice"),
        (
            &["--control", "none,passive", "--full"][..],
            "give one --control case",
        ),
    ] {
        let d = tempfile::tempdir().unwrap();
        expect_failure(d.path(), &args(&base, extra), 2, &[message]);
        assert!(files(d.path()).is_empty());
    }
}

#[test]
fn the_stability_diagram_names_what_it_cannot_track() {
    let dir = tempfile::tempdir().unwrap();
    let o = rwiv(
        dir.path(),
        &args(
            &[
                "stability",
                "--from",
                "9",
                "--to",
                "9.2",
                "--step",
                "0.1",
                "--control",
                "active",
            ],
            &LQG,
        ),
    );
    assert_ne!(o.status.code(), Some(0));
    let e = text(&o.stderr);
    assert!(
        e.contains("adds 38 states of its own") && e.contains("--wind-range"),
        "{e}"
    );
}
