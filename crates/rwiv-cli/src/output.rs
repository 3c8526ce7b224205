//! Files written whole or not at all, and the CSV layouts.

use std::io::{self, Write};
use std::path::Path;

use rwiv_core::{Simulation, SweepPoint};

/// Writes `path` through a temporary file in the same folder, renamed into place
/// only when `fill` succeeded: a failure leaves no partial file. `-` is stdout.
pub fn write_atomic(
    path: &Path,
    fill: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), String> {
    if path == Path::new("-") {
        let stdout = io::stdout();
        let mut lock = stdout.lock();
        return fill(&mut lock)
            .and_then(|_| lock.flush())
            .map_err(|e| format!("writing to stdout: {e}"));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    let name = path
        .file_name()
        .ok_or_else(|| format!("output path `{}` names no file", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> io::Result<()> {
        let file = std::fs::File::create(&tmp)?;
        let mut w = io::BufWriter::new(file);
        fill(&mut w)?;
        let file = w.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(format!("cannot write `{}`: {e}", path.display()));
    }
    Ok(())
}

fn csv_err(e: csv::Error) -> io::Error {
    io::Error::other(e)
}

/// `t_s,midspan_m,force_n`, and with a full record `u_1_m..` and `theta_1_rad..`.
pub fn write_timeseries(w: &mut dyn Write, sim: &Simulation) -> io::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    let mut header = vec![
        "t_s".to_owned(),
        "midspan_m".to_owned(),
        "force_n".to_owned(),
    ];
    let nt = sim.t.len();
    let nu = sim.displacement.as_ref().map_or(0, |d| d.len() / nt.max(1));
    let ne = sim
        .rivulet_angle
        .as_ref()
        .map_or(0, |r| r.len() / nt.max(1));
    header.extend((1..=nu).map(|k| format!("u_{k}_m")));
    header.extend((1..=ne).map(|e| format!("theta_{e}_rad")));
    out.write_record(&header).map_err(csv_err)?;
    let mut row: Vec<String> = Vec::with_capacity(header.len());
    for i in 0..nt {
        row.clear();
        row.push(format!("{:.6}", sim.t[i]));
        row.push(format!("{:.9e}", sim.midspan[i]));
        row.push(format!("{:.6e}", sim.force[i]));
        if let Some(d) = &sim.displacement {
            row.extend(d[i * nu..(i + 1) * nu].iter().map(|v| format!("{v:.9e}")));
        }
        if let Some(r) = &sim.rivulet_angle {
            row.extend(r[i * ne..(i + 1) * ne].iter().map(|v| format!("{v:.9e}")));
        }
        out.write_record(&row).map_err(csv_err)?;
    }
    out.flush()
}

/// The columns of the sweep CSV.
pub const SWEEP_HEADER: [&str; 10] = [
    "wind_speed_mps",
    "case",
    "peak_midspan_m",
    "steady_midspan_m",
    "rms_midspan_m",
    "peak_force_n",
    "n_rhs",
    "n_accepted",
    "n_rejected",
    "status",
];

/// One row per sweep point; a failed point has empty numbers and its error in
/// `status` (never NaN).
pub fn write_sweep(w: &mut dyn Write, points: &[SweepPoint]) -> io::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    out.write_record(SWEEP_HEADER).map_err(csv_err)?;
    for p in points {
        let mut row = vec![format!("{}", p.wind_speed), p.case.to_string()];
        match &p.result {
            Ok(s) => {
                row.push(format!("{:.6e}", s.peak_midspan_m));
                row.push(format!("{:.6e}", s.steady_midspan_m));
                row.push(format!("{:.6e}", s.rms_midspan_m));
                row.push(format!("{:.6e}", s.peak_force_n));
                row.push(s.stats.n_rhs.to_string());
                row.push(s.stats.n_accepted.to_string());
                row.push(s.stats.n_rejected.to_string());
                row.push("ok".to_owned());
            }
            Err(e) => {
                row.extend(std::iter::repeat_n(String::new(), 7));
                row.push(format!("error: {e}"));
            }
        }
        out.write_record(&row).map_err(csv_err)?;
    }
    out.flush()
}

/// A readable table of the sweep for the terminal.
pub fn sweep_table(points: &[SweepPoint]) -> String {
    let mut s = format!(
        "{:>7}  {:<8} {:>10} {:>10} {:>10} {:>12} {:>10}  {}\n",
        "U0 m/s", "case", "peak m", "steady m", "rms m", "peak force N", "RHS evals", "status"
    );
    for p in points {
        match &p.result {
            Ok(r) => s.push_str(&format!(
                "{:>7.2}  {:<8} {:>10.4} {:>10.4} {:>10.4} {:>12.1} {:>10}  ok\n",
                p.wind_speed,
                p.case.name(),
                r.peak_midspan_m,
                r.steady_midspan_m,
                r.rms_midspan_m,
                r.peak_force_n,
                r.stats.n_rhs
            )),
            Err(e) => s.push_str(&format!(
                "{:>7.2}  {:<8} {:>10} {:>10} {:>10} {:>12} {:>10}  error: {e}\n",
                p.wind_speed,
                p.case.name(),
                "-",
                "-",
                "-",
                "-",
                "-"
            )),
        }
    }
    s
}
