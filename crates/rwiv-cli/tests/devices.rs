//! `[[device]]` end to end: a config with a viscous damper near each support
//! runs in `simulate`, `sweep` and `poles` as the `devices` case.

mod common;

use common::{expect_failure, rwiv, text};

const TWO_DAMPERS: &str = "[cable]\nelements = 20\n\n[[device]]\nkind = \"viscous\"\nposition_m = 3.0\n\n[[device]]\nkind = \"viscous\"\nposition_m = 147.0\n";

#[test]
fn two_dampers_run_in_simulate_sweep_and_poles() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("two.toml"), TWO_DAMPERS).unwrap();
    let base = ["--config", "two.toml"];

    // simulate: both ports' forces; equal and opposite in mode 1's symmetry
    // would need a symmetric initial state, so only their presence and sizes.
    let mut args = vec!["simulate", "--wind", "9", "--duration", "4"];
    args.extend(["--control", "passive,devices", "--out", "ts.csv"]);
    args.extend(base);
    let out = rwiv(dir.path(), &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(stdout.contains("at x = 147.000 m"), "{stdout}");
    let csv = std::fs::read_to_string(dir.path().join("ts.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert_eq!(
        header,
        "t_s,midspan_m_passive,force_n_passive,demand_n_passive,midspan_m_devices,force_n_devices,demand_n_devices,force_port2_n_devices"
    );
    // Mode 1 is symmetric: the two dampers' forces agree to 1 % of the peak
    // once the start-up has passed (the mesh is symmetric about midspan).
    let rows: Vec<Vec<f64>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    let peak = rows.iter().map(|r| r[5].abs()).fold(0.0, f64::max);
    assert!(peak > 10.0, "{peak}");
    for r in &rows {
        assert!((r[5] - r[7]).abs() <= 0.01 * peak, "{r:?}");
    }

    // sweep: the devices case as a row like the others.
    let mut args = vec!["sweep", "--from", "8", "--to", "9", "--step", "1"];
    args.extend([
        "--duration",
        "20",
        "--cases",
        "passive,devices",
        "--out",
        "s.csv",
    ]);
    args.extend(base);
    let out = rwiv(dir.path(), &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(dir.path().join("s.csv")).unwrap();
    let devices: Vec<&str> = csv.lines().filter(|l| l.contains(",devices,")).collect();
    assert_eq!(devices.len(), 2, "{csv}");
    assert!(devices.iter().all(|l| l.ends_with(",ok")), "{csv}");

    // poles at still air: the devices' mode-1 damping is about twice the
    // damper's share (0.005 structural + 2 x 0.0102).
    let mut args = vec!["poles", "--wind", "0", "--json"];
    args.extend(base);
    let out = rwiv(dir.path(), &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let d = &v["devices"];
    assert_eq!(d["case"], "devices");
    assert_eq!(d["unstable"], 0);
    let zeta_1 = d["modes"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|m| m["kind"] == "cable" && m["cable_mode"] == 1 && m["im"].as_f64().unwrap() > 0.0)
        .map(|m| m["damping_ratio"].as_f64().unwrap())
        .next()
        .unwrap();
    assert!((zeta_1 - 0.0259).abs() < 0.0005, "{zeta_1}");

    // Without any [[device]], the case is refused by name.
    let out = rwiv(
        dir.path(),
        &[
            "simulate",
            "--wind",
            "9",
            "--duration",
            "2",
            "--control",
            "devices",
        ],
    );
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("[[device]]"),
        "{}",
        text(&out.stderr)
    );
}

/// The semi-active MR damper from the command line: a case of `simulate`
/// and `sweep` with its own records, `[[device]] kind = "mr"`, and the
/// stroke test of `rwiv device`.
#[test]
fn the_semiactive_damper_runs_in_simulate_sweep_and_device() {
    let dir = tempfile::tempdir().unwrap();
    let small = ["--elements", "12", "--duration", "20"];
    let mut args = vec!["simulate", "--wind", "9", "--control", "semiactive"];
    args.extend(["--semiactive-law", "clipped-viscous", "--out", "ts.csv"]);
    args.extend(small);
    let out = rwiv(dir.path(), &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let report = text(&out.stdout);
    assert!(
        report.contains("MR damper (bouc-wen, clipped-viscous)"),
        "{report}"
    );
    assert!(report.contains("energy taken out of the cable"), "{report}");
    let csv = std::fs::read_to_string(dir.path().join("ts.csv")).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "t_s,midspan_m,force_n,demand_n,command_v,dissipated_energy_j,electrical_power_w,capacity_n"
    );
    let last: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    assert!(last[5] > 0.0 && last[2].abs() <= last[7], "{last:?}");

    let mut args = vec!["sweep", "--from", "9", "--to", "10", "--step", "1"];
    args.extend(["--cases", "passive,semiactive", "--out", "sw.csv"]);
    args.extend(small);
    let out = rwiv(dir.path(), &args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let sweep = std::fs::read_to_string(dir.path().join("sw.csv")).unwrap();
    let semi: Vec<&str> = sweep
        .lines()
        .filter(|l| l.contains(",semiactive,"))
        .collect();
    assert_eq!(semi.len(), 2, "{sweep}");
    assert!(
        semi.iter()
            .all(|l| l.ends_with(",ok") || l.contains(",ok,")),
        "{sweep}"
    );

    // A device list with the MR damper runs the same damper.
    std::fs::write(
        dir.path().join("mr.toml"),
        "[semiactive]\nlaw = \"passive-on\"\n\n[[device]]\nkind = \"mr\"\n",
    )
    .unwrap();
    let run = |case: &str, file: &str| {
        let mut args = vec!["simulate", "--wind", "9", "--config", "mr.toml"];
        args.extend(["--control", case, "--out", file]);
        args.extend(small);
        let out = rwiv(dir.path(), &args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        std::fs::read_to_string(dir.path().join(file)).unwrap()
    };
    assert_eq!(run("semiactive", "a.csv"), run("devices", "b.csv"));
    // `poles` shows the devices case beside the active design: the MR
    // damper's settings are used there, not inert; without the device they are.
    let poles = |file: &str| {
        let out = rwiv(
            dir.path(),
            &["poles", "--wind", "9", "--elements", "12", "--config", file],
        );
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stderr)
    };
    let stderr = poles("mr.toml");
    assert!(!stderr.contains("are not used"), "{stderr}");
    std::fs::write(
        dir.path().join("no_device.toml"),
        "[semiactive]\nlaw = \"passive-on\"\n",
    )
    .unwrap();
    let stderr = poles("no_device.toml");
    assert!(
        stderr.contains("semiactive") && stderr.contains("are not used"),
        "{stderr}"
    );

    let out = rwiv(dir.path(), &["device", "--json", "--command", "0,2.25"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let names: Vec<&str> = json["parameters"]
        .as_object()
        .unwrap()
        .keys()
        .map(String::as_str)
        .collect();
    for name in [
        "alpha_a", "alpha_b", "c0_a", "c0_b", "c1_a", "c1_b", "k0", "k1", "x0",
    ] {
        assert!(names.contains(&name), "{names:?}");
    }
    for name in ["gamma", "beta", "a", "n", "eta", "v_max"] {
        assert!(names.contains(&name), "{names:?}");
    }
    let runs = json["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    // More current, more force and more energy per cycle.
    let e = |i: usize| runs[i]["energy_per_cycle_j"].as_f64().unwrap();
    assert!(e(1) > 3.0 * e(0), "{} {}", e(0), e(1));
    let out = rwiv(
        dir.path(),
        &["device", "--out", "loops.csv", "--plot", "loops.svg"],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let loops = std::fs::read_to_string(dir.path().join("loops.csv")).unwrap();
    assert_eq!(
        loops.lines().next().unwrap(),
        "command_v,t_s,x_m,x_dot_mps,force_n,energy_j"
    );
    assert_eq!(loops.lines().count(), 1 + 3 * (3 * 400 + 1));
}

/// Bad semi-active input: exit 2, naming the field or the flag.
#[test]
fn bad_semiactive_input_exits_2_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    expect_failure(
        d,
        &["device", "--command", "3"],
        2,
        &["device.command_v", "V_max"],
    );
    expect_failure(
        d,
        &["device", "--amplitude", "0"],
        2,
        &["device.amplitude_m"],
    );
    expect_failure(
        d,
        &[
            "simulate",
            "--wind",
            "9",
            "--control",
            "semiactive",
            "--semiactive-law",
            "clipped",
        ],
        2,
        &["--semiactive-law", "clipped-optimal"],
    );
    expect_failure(
        d,
        &[
            "simulate",
            "--wind",
            "9",
            "--control",
            "semiactive",
            "--mr-max-force",
            "-5",
        ],
        2,
        &["semiactive.max_force_n"],
    );
    // A fixed design the clipped-optimal damper cannot get: refused up
    // front, not in every row.
    expect_failure(
        d,
        &[
            "sweep",
            "--cases",
            "semiactive",
            "--design-wind",
            "30",
            "--elements",
            "12",
        ],
        2,
        &["control.design_wind_speed_mps"],
    );
    // MR settings with no MR case: a warning, and the run goes on.
    let out = rwiv(
        d,
        &[
            "simulate",
            "--wind",
            "9",
            "--mr-max-force",
            "5000",
            "--elements",
            "12",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("warning: semiactive:"),
        "{}",
        text(&out.stderr)
    );
    std::fs::write(d.join("bad.toml"), "[semiactive.bouc_wen]\nv_max = 0.0\n").unwrap();
    expect_failure(
        d,
        &["device", "--config", "bad.toml"],
        2,
        &["semiactive.bouc_wen.v_max"],
    );
}
