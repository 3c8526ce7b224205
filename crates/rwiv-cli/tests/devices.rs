//! `[[device]]` end to end: a config with a viscous damper near each support
//! runs in `simulate`, `sweep` and `poles` as the `devices` case.

mod common;

use common::{rwiv, text};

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
