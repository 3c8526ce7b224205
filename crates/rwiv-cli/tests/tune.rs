//! `rwiv tune` end to end: the controller file, run by `simulate`, `sweep`
//! and `poles --controller` (whose closed loop is the file's check, number
//! for number), and the refusals.

mod common;

use common::{expect_failure, files, rwiv, text};

/// A small plant set: N = 12, two wind speeds x two sigmas, static output
/// feedback, a short search.
const SMALL: [&str; 16] = [
    "--elements",
    "12",
    "--wind-range",
    "10:12:2",
    "--sigma-range",
    "0.3:0.5:0.2",
    "--order",
    "0",
    "--design-modes",
    "10",
    "--starts",
    "0",
    "--max-iterations",
    "20",
    "--out",
    "c.json",
];

#[test]
fn tune_writes_a_controller_that_the_other_commands_run() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut args = vec!["tune"];
    args.extend(SMALL);
    let out = rwiv(d, &args);
    let (so, se) = (text(&out.stdout), text(&out.stderr));
    assert_eq!(out.status.code(), Some(0), "{so}{se}");
    assert!(
        so.contains("full plants (finer grid)") && so.contains("wrote c.json"),
        "{so}"
    );
    assert_eq!(files(d), vec!["c.json"]);
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("c.json")).unwrap()).unwrap();
    assert_eq!(doc["kind"], "rwiv fixed-order controller");
    assert_eq!(doc["controller"]["d"][0].as_array().unwrap().len(), 2);
    let grid = &doc["achieved"]["full_plants"]["max_real_part_per_s"];

    // poles --controller: the same closed loops, to the last digit.
    let out = rwiv(
        d,
        &[
            "poles",
            "--elements",
            "12",
            "--wind",
            "10",
            "--wind-range",
            "10:12:2",
            "--sigma-grid",
            "0.3,0.5",
            "--controller",
            "c.json",
            "--json",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let p: serde_json::Value = serde_json::from_str(&text(&out.stdout)).unwrap();
    assert_eq!(&p["closed_loop"]["max_real_part_per_s"], grid);
    assert!(
        p["controller"]
            .as_str()
            .unwrap()
            .contains("static output feedback")
    );

    // simulate and sweep run it as the tuned case.
    let out = rwiv(
        d,
        &[
            "simulate",
            "--elements",
            "12",
            "--wind",
            "11",
            "--duration",
            "5",
            "--control",
            "tuned",
            "--controller",
            "c.json",
            "--out",
            "ts.csv",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let out = rwiv(
        d,
        &[
            "sweep",
            "--elements",
            "12",
            "--from",
            "10",
            "--to",
            "11",
            "--step",
            "1",
            "--duration",
            "5",
            "--cases",
            "none,tuned",
            "--controller",
            "c.json",
            "--out",
            "s.csv",
        ],
    );
    assert_eq!(out.status.code(), Some(0), "{}", text(&out.stderr));
    let table = std::fs::read_to_string(d.join("s.csv")).unwrap();
    assert_eq!(
        table.lines().filter(|l| l.contains(",tuned,")).count(),
        2,
        "{table}"
    );
}

#[test]
fn tune_and_the_tuned_case_refuse_bad_input() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    expect_failure(
        d,
        &["tune", "--order", "99", "--out", "x.json"],
        2,
        &["tune.order", "99"],
    );
    expect_failure(
        d,
        &["tune", "--sensor", "acceleration@10", "--out", "x.json"],
        2,
        &["acceleration"],
    );
    expect_failure(
        d,
        &["tune", "--margin", "0", "--out", "x.json"],
        2,
        &["tune.margin"],
    );
    expect_failure(
        d,
        &["tune", "--sigma-range", "0:0.5", "--out", "x.json"],
        2,
        &["--sigma-range"],
    );
    std::fs::write(d.join("bad.json"), "{\"kind\": 1}").unwrap();
    expect_failure(
        d,
        &[
            "simulate",
            "--wind",
            "9",
            "--control",
            "tuned",
            "--controller",
            "bad.json",
        ],
        2,
        &["--controller", "bad.json"],
    );
    expect_failure(
        d,
        &["sweep", "--cases", "none,tuned", "--out", "s.csv"],
        2,
        &["tuned", "--controller"],
    );
    expect_failure(
        d,
        &["stability", "--control", "tuned"],
        2,
        &["tuned", "--controller"],
    );
    assert!(!d.join("x.json").exists() && !d.join("s.csv").exists());
}
