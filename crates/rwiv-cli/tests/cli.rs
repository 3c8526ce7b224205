//! The `rwiv` binary end to end: outputs, exit codes, error messages, and that a
//! failed run leaves no file behind.

mod common;

use std::path::Path;

use common::{expect_failure, files, rwiv, text};

#[test]
fn simulate_writes_the_time_series() {
    let dir = tempfile::tempdir().unwrap();
    let out = rwiv(
        dir.path(),
        &[
            "simulate",
            "--wind",
            "9",
            "--duration",
            "4",
            "--out",
            "ts.csv",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(text(&out.stdout).contains("peak midspan"));
    let csv = std::fs::read_to_string(dir.path().join("ts.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "t_s,midspan_m,force_n,demand_n");
    assert_eq!(lines.len(), 1 + 201, "4 s at 0.02 s plus t = 0");
    let first: Vec<f64> = lines[1].split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(first[0], 0.0);
    assert!(
        (first[1] - 0.005).abs() < 1e-12,
        "mode-1 perturbation at midspan"
    );
    assert_eq!(first[2], 0.0, "no force without control");

    let out = rwiv(
        dir.path(),
        &[
            "simulate",
            "--wind",
            "9",
            "--duration",
            "2",
            "--control",
            "passive",
            "--full",
            "--elements",
            "10",
            "--out",
            "full.csv",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("x = 3.000 m from the lower support, at node 1"),
        "{}",
        text(&out.stdout)
    );
    let csv = std::fs::read_to_string(dir.path().join("full.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 4 + 9 + 10);
    assert_eq!(header[4], "u_1_m");
    assert_eq!(header[22], "theta_10_rad");
    let forces: Vec<f64> = csv
        .lines()
        .skip(2)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert!(
        forces.iter().any(|f| f.abs() > 1.0),
        "the damper pushes back"
    );
}

#[test]
fn sweep_writes_every_point_and_a_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = rwiv(
        dir.path(),
        &[
            "sweep",
            "--from",
            "8",
            "--to",
            "9",
            "--step",
            "1",
            "--duration",
            "10",
            "--out",
            "s.csv",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("U0 m/s") && stdout.contains("passive"),
        "{stdout}"
    );
    // Not a terminal: no progress bar.
    assert!(
        !text(&out.stderr).contains("points"),
        "{}",
        text(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.path().join("s.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "wind_speed_mps,case,peak_midspan_m,steady_midspan_m,rms_midspan_m,peak_force_n,n_rhs,n_accepted,n_rejected,linear_max_real_part_per_s,settled,rms_force_n,peak_demand_n,saturated_fraction,method,n_solves,status"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // The default cases: none, passive, active for each speed.
    assert_eq!(rows.len(), 6);
    assert_eq!((rows[0][0], rows[0][1]), ("8", "none"));
    assert_eq!((rows[4][0], rows[4][1]), ("9", "passive"));
    assert_eq!((rows[5][0], rows[5][1]), ("9", "active"));
    for r in &rows {
        assert_eq!(r[16], "ok");
        // 10 s is far too short to settle at 9 m/s, where the cable gallops.
        assert!(r[10] == "true" || r[10] == "false", "{r:?}");
        let peak: f64 = r[2].parse().unwrap();
        assert!((0.005 - 1e-9..2.0).contains(&peak));
    }
    // The linear prediction: the bare cable is stable at 8 m/s and gallops at
    // 9 m/s (the band is 8.82-11.29 m/s).
    let linear = |k: usize| rows[k][9].parse::<f64>().unwrap();
    assert!(
        linear(0) < 0.0 && linear(3) > 1.0,
        "{} {}",
        linear(0),
        linear(3)
    );
    assert_eq!(files(dir.path()), vec!["s.csv"], "no temporary files left");
}

#[test]
fn a_failed_point_is_reported_and_the_others_complete() {
    let dir = tempfile::tempdir().unwrap();
    // With DOPRI5 the damped case needs ~4x the steps of the bare cable (the
    // dashpot bounds its step): with this budget only it fails.
    std::fs::write(
        dir.path().join("c.toml"),
        "[solver]\nmethod = \"dopri5\"\nmax_steps = 2000\n",
    )
    .unwrap();
    let out = rwiv(
        dir.path(),
        &[
            "sweep",
            "--from",
            "9",
            "--to",
            "9",
            "--duration",
            "10",
            "--cases",
            "none,passive",
            "--config",
            "c.toml",
            "--out",
            "s.csv",
        ],
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("1 of 2 points failed"),
        "{}",
        text(&out.stderr)
    );
    let csv = std::fs::read_to_string(dir.path().join("s.csv")).unwrap();
    assert!(!csv.to_lowercase().contains("nan"));
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert!(
        rows[0].starts_with("9,none,") && rows[0].ends_with(",ok"),
        "{}",
        rows[0]
    );
    // The failed run keeps its linear prediction (the damper's linear system).
    assert!(
        rows[1].starts_with("9,passive,,,,,,,,")
            && rows[1].contains(",error: more than 2000 steps"),
        "{}",
        rows[1]
    );
}

#[test]
fn bad_input_is_named_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("short.csv"),
        "# one row\nphi_deg,cl,cd\n0,1,1\n",
    )
    .unwrap();
    std::fs::write(
        dir.path().join("unsorted.csv"),
        "u0_mps,theta0_deg\n0,80\n10,50\n5,60\n",
    )
    .unwrap();
    std::fs::write(dir.path().join("bad.toml"), "[cable]\ntension = -3.0\n").unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["simulate", "--wind", "9", "--tension", "-5"],
            "`cable.tension` = -5",
        ),
        (
            &["simulate", "--wind", "9", "--elements", "1"],
            "`cable.elements` = 1",
        ),
        (
            &["simulate", "--wind", "9", "--rtol", "NaN"],
            "`solver.rtol` = NaN",
        ),
        (
            &["simulate", "--wind", "9", "--atol", "0"],
            "`solver.atol` = 0",
        ),
        (
            &["simulate", "--wind", "9", "--duration", "-1"],
            "`simulation.duration_s` = -1",
        ),
        (
            &["simulate", "--wind", "25"],
            "wind speed 25 m/s is outside",
        ),
        (
            &["simulate", "--wind", "NaN"],
            "wind speed NaN m/s: must be a finite number",
        ),
        (
            &["simulate", "--wind", "9", "--aero", "short.csv"],
            "1 data row(s)",
        ),
        (
            &[
                "simulate",
                "--wind",
                "9",
                "--rivulet-equilibrium",
                "unsorted.csv",
            ],
            "line 4",
        ),
        (
            &["simulate", "--wind", "9", "--aero", "missing.csv"],
            "cannot read table `missing.csv`",
        ),
        (
            &["simulate", "--wind", "9", "--config", "bad.toml"],
            "`cable.tension` = -3",
        ),
        (
            &["sweep", "--from", "6", "--to", "25"],
            "outside the rivulet-equilibrium table",
        ),
        (&["sweep", "--step", "0"], "`sweep.step` = 0"),
        (
            &["sweep", "--damper-position", "200"],
            "`damper.position_m` = 200",
        ),
    ];
    for (args, needle) in cases {
        let mut a = args.to_vec();
        a.extend(["--out", "out.csv"]);
        expect_failure(dir.path(), &a, 2, &[needle]);
        assert!(!dir.path().join("out.csv").exists(), "{args:?} left a file");
    }
    assert_eq!(
        files(dir.path()),
        vec!["bad.toml", "short.csv", "unsorted.csv"]
    );
}

#[test]
fn init_writes_a_config_that_runs() {
    let dir = tempfile::tempdir().unwrap();
    let out = rwiv(dir.path(), &["init", "my.toml"]);
    assert!(out.status.success());
    let cfg = std::fs::read_to_string(dir.path().join("my.toml")).unwrap();
    assert!(cfg.contains("tension = 1.147e6"));
    // Refuses to overwrite without --force.
    assert_eq!(
        rwiv(dir.path(), &["init", "my.toml"]).status.code(),
        Some(2)
    );
    // Edit it: 12 elements and the user's own tables (relative paths).
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join("../rwiv-core/data");
    std::fs::copy(
        shipped.join("aero_coefficients.csv"),
        dir.path().join("aero.csv"),
    )
    .unwrap();
    let cfg = cfg
        .replace("elements = 50", "elements = 12")
        .replace("# aero = \"aero_coefficients.csv\"", "aero = \"aero.csv\"");
    std::fs::write(dir.path().join("my.toml"), cfg).unwrap();
    let out = rwiv(
        dir.path(),
        &[
            "simulate",
            "--config",
            "my.toml",
            "--wind",
            "9",
            "--duration",
            "1",
            "--full",
            "--out",
            "-",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let header = text(&out.stdout).lines().next().unwrap().to_owned();
    assert!(header.ends_with("u_11_m,theta_1_rad,theta_2_rad,theta_3_rad,theta_4_rad,theta_5_rad,theta_6_rad,theta_7_rad,theta_8_rad,theta_9_rad,theta_10_rad,theta_11_rad,theta_12_rad"), "{header}");
    assert!(text(&out.stderr).contains("N = 12"));
}

#[test]
fn poles_reports_the_design_as_json_and_svg() {
    let dir = tempfile::tempdir().unwrap();
    let out = rwiv(
        dir.path(),
        &[
            "poles",
            "--wind",
            "9",
            "--elements",
            "20",
            "--json",
            "--plot",
            "p.svg",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let ctrl = &v["controlled"][0];
    assert_eq!(ctrl["cable_mode"], 1);
    assert!(
        ctrl["re"].as_f64().unwrap() > 0.0,
        "mode 1 is unstable open loop"
    );
    let (t, c) = (&v["targets"][0], &v["closed_loop_at_targets"][0]);
    let dist = (t["re"].as_f64().unwrap() - c["re"].as_f64().unwrap())
        .hypot(t["im"].as_f64().unwrap() - c["im"].as_f64().unwrap());
    assert!(dist < 1e-8, "closed loop {c} vs target {t}");
    assert_eq!(v["gain"].as_array().unwrap().len(), 4 * 20 - 2);
    assert!(v["max_relative_shift_of_uncontrolled"].as_f64().unwrap() < 1e-8);
    let svg = std::fs::read_to_string(dir.path().join("p.svg")).unwrap();
    assert!(
        svg.starts_with("<svg")
            && svg.contains("real part [1/s]")
            && svg.contains("imaginary part [rad/s]")
    );

    // The text report names the controlled mode and the target.
    let out = rwiv(dir.path(), &["poles", "--wind", "9", "--elements", "20"]);
    let table = text(&out.stdout);
    assert!(
        table.contains("controlled") && table.contains("zeta 0.0050"),
        "{table}"
    );
}

#[test]
fn active_control_runs_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let out = rwiv(
        dir.path(),
        &[
            "simulate",
            "--wind",
            "9",
            "--control",
            "active",
            "--duration",
            "5",
            "--elements",
            "20",
            "--plot",
            "ts.svg",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stdout).contains("active modal controller (cable mode 1"),
        "{}",
        text(&out.stdout)
    );
    let svg = std::fs::read_to_string(dir.path().join("ts.svg")).unwrap();
    assert!(svg.contains("time [s]") && svg.contains("force [N]"));
    let out = rwiv(
        dir.path(),
        &[
            "sweep",
            "--from",
            "9",
            "--to",
            "9",
            "--duration",
            "5",
            "--plot",
            "s.svg",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let svg = std::fs::read_to_string(dir.path().join("s.svg")).unwrap();
    assert!(svg.contains("mean wind speed U0 [m/s]") && svg.contains("active modal control"));
}

#[test]
fn bad_control_input_is_named() {
    let dir = tempfile::tempdir().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (
            &["poles", "--wind", "7", "--modes", "unstable"],
            "no eigenvalue with a positive real part",
        ),
        (
            &["poles", "--wind", "9", "--modes", "one"],
            "`one` is not a cable mode number",
        ),
        (
            &["poles", "--wind", "9", "--modes", "0"],
            "`control.modes` = 0",
        ),
        (
            &["poles", "--wind", "9", "--target-damping", "1.5"],
            "`control.target_damping_ratio` = 1.5",
        ),
        (
            &["poles", "--wind", "9", "--rivulet-velocity-std", "-1"],
            "`control.rivulet_velocity_std` = -1",
        ),
        (
            &["poles", "--wind", "30"],
            "outside the rivulet-equilibrium table",
        ),
        (
            &["sweep", "--cases", "none,magic"],
            "unknown control case `magic`",
        ),
    ];
    for (args, needle) in cases {
        expect_failure(dir.path(), args, 2, &[needle]);
    }
    assert!(files(dir.path()).is_empty());
}

#[test]
fn writing_to_a_device_leaves_the_device_alone() {
    // `--out /dev/null` must not rename a temporary file over the device.
    let dir = tempfile::tempdir().unwrap();
    let out = rwiv(
        dir.path(),
        &[
            "simulate",
            "--wind",
            "9",
            "--duration",
            "1",
            "--out",
            "/dev/null",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let meta = std::fs::metadata("/dev/null").unwrap();
    assert!(!meta.is_file(), "/dev/null became a regular file");
}

/// `rwiv wind` writes the field (a `t_s` column, then `u` and `w` per
/// element), the same for a seed and another for another seed; the
/// turbulence parameters' refusals are named, exit 2, nothing written.
#[test]
fn wind_writes_the_field_and_refuses_bad_turbulence() {
    let dir = tempfile::tempdir().unwrap();
    let args = |seed: &'static str, out: &'static str| {
        [
            "wind",
            "--wind",
            "9",
            "--turbulence-intensity",
            "0.1",
            "--duration",
            "60",
            "--elements",
            "10",
            "--seed",
            seed,
            "--out",
            out,
        ]
    };
    for (seed, out) in [("7", "a.csv"), ("7", "b.csv"), ("8", "c.csv")] {
        let o = rwiv(dir.path(), &args(seed, out));
        assert!(o.status.success(), "{}", text(&o.stderr));
        assert!(text(&o.stdout).contains("sigma_u"), "{}", text(&o.stdout));
    }
    let read = |f: &str| std::fs::read_to_string(dir.path().join(f)).unwrap();
    let a = read("a.csv");
    let header: Vec<&str> = a.lines().next().unwrap().split(',').collect();
    assert_eq!(header.len(), 1 + 2 * 10);
    assert_eq!(&header[..3], ["t_s", "u_e1_mps", "w_e1_mps"]);
    assert_eq!(header[20], "w_e10_mps");
    // 60 s at 16 Hz: 960 samples, t = 0 .. 59.9375 s.
    assert_eq!(a.lines().count(), 1 + 960);
    assert_eq!(a, read("b.csv"));
    assert_ne!(a, read("c.csv"));
    let mean_u: f64 = a
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().parse::<f64>().unwrap())
        .sum::<f64>()
        / 960.0;
    assert!(
        // A whole period has mean 0 to round-off; the CSV holds 7 digits.
        (mean_u - 9.0).abs() < 1e-6,
        "mean of U0 + u over the period: {mean_u}"
    );
    let before = files(dir.path());
    for (flags, needles) in [
        (
            vec!["--turbulence-intensity", "-0.1"],
            vec!["turbulence.intensity_u", "-0.1"],
        ),
        (
            vec!["--turbulence-intensity", "0"],
            vec!["--turbulence-intensity above 0"],
        ),
        // The integrator's flags would be ignored: they are refused.
        (
            vec!["--turbulence-intensity", "0.1", "--output-interval", "0.5"],
            vec!["--output-interval", "rwiv wind", "sample_rate_hz"],
        ),
        (
            vec!["--turbulence-intensity", "0.1", "--rtol", "1e-6"],
            vec!["--rtol", "rwiv wind"],
        ),
        (
            vec!["--turbulence-intensity", "0.1", "--method", "dopri5"],
            vec!["--method", "rwiv wind"],
        ),
    ] {
        let mut v = vec!["wind", "--wind", "9", "--out", "x.csv"];
        v.extend(flags);
        expect_failure(dir.path(), &v, 2, &needles);
    }
    for (toml, needles) in [
        (
            "[turbulence]\nintensity_u = 0.1\nlength_scale_u_m = 0\n",
            vec!["turbulence.length_scale_u_m", "0"],
        ),
        (
            "[turbulence]\nintensity_u = 0.1\ncutoff_hz = 9\n",
            vec!["turbulence.cutoff_hz", "Nyquist", "8 Hz"],
        ),
        (
            "[turbulence]\nintensity_u = 0.1\nfrequency_resolution_hz = 0.01\n",
            vec!["turbulence.frequency_resolution_hz", "repeats"],
        ),
    ] {
        std::fs::write(dir.path().join("t.toml"), toml).unwrap();
        expect_failure(
            dir.path(),
            &[
                "wind", "--wind", "9", "--config", "t.toml", "--out", "x.csv",
            ],
            2,
            &needles,
        );
    }
    let mut after = files(dir.path());
    after.retain(|f| f != "t.toml");
    assert_eq!(after, before, "a refused run wrote nothing");
}

/// A turbulent sweep over seeds: the statistics table (one row per wind
/// speed and case) and the realisations table (one row per seed); the
/// seed-only flags are refused without turbulence.
#[test]
fn a_turbulent_sweep_writes_statistics_and_realisations() {
    let dir = tempfile::tempdir().unwrap();
    let o = rwiv(
        dir.path(),
        &[
            "sweep",
            "--from",
            "9",
            "--to",
            "9.5",
            "--cases",
            "none,passive",
            "--duration",
            "20",
            "--elements",
            "12",
            "--turbulence-intensity",
            "0.1",
            "--seeds",
            "3",
            "--above",
            "0.01",
            "--out",
            "s.csv",
        ],
    );
    assert!(o.status.success(), "{}", text(&o.stderr));
    let stats = std::fs::read_to_string(dir.path().join("s.csv")).unwrap();
    let seeds = std::fs::read_to_string(dir.path().join("s_seeds.csv")).unwrap();
    assert!(
        stats.starts_with("wind_speed_mps,case,seeds,ok,rms_mean_m,rms_spread_m,"),
        "{stats}"
    );
    assert_eq!(stats.lines().count(), 1 + 4);
    assert!(
        stats
            .lines()
            .skip(1)
            .all(|l| l.contains(",3,3,") && l.ends_with(",ok")),
        "{stats}"
    );
    assert_eq!(seeds.lines().count(), 1 + 12);
    assert!(
        seeds
            .lines()
            .next()
            .unwrap()
            .ends_with(",status,seed,above_fraction")
    );
    let seed_col: Vec<&str> = seeds
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(17).unwrap())
        .collect();
    assert_eq!(&seed_col[..3], ["1", "2", "3"]);
    assert!(
        text(&o.stdout).contains("seeds 1..=3"),
        "{}",
        text(&o.stdout)
    );
    expect_failure(
        dir.path(),
        &[
            "sweep", "--from", "9", "--to", "9", "--seeds", "3", "--out", "x.csv",
        ],
        2,
        &["--seeds", "--turbulence-intensity"],
    );
}
