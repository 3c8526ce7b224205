//! Files written whole or not at all, and the CSV layouts.

use std::io::{self, Write};
use std::path::Path;

use rwiv_core::control::{ActiveDesign, ClosedLoop, Pole};
use rwiv_core::modal::ModeInfo;
use rwiv_core::{FreeNode, Simulation, SweepPoint};

/// Writes `path` through a temporary file in the same folder, renamed into place
/// only when `fill` succeeded: a failure leaves no partial file. `-` is stdout;
/// a device or pipe is written directly.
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
    // A device or pipe (`/dev/null`, `/dev/stdout`, a FIFO) is written in place:
    // renaming a temporary over it would replace the device with a file.
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() && !meta.is_dir() {
            let mut f = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .map_err(|e| format!("cannot write `{}`: {e}", path.display()))?;
            return fill(&mut f)
                .and_then(|_| f.flush())
                .map_err(|e| format!("cannot write `{}`: {e}", path.display()));
        }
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

/// One row per sweep point; a failed point has empty numbers and its error in
/// `status` (never NaN).
pub fn write_sweep(w: &mut dyn Write, points: &[SweepPoint]) -> io::Result<()> {
    let mut out = csv::Writer::from_writer(w);
    out.write_record(rwiv_core::SWEEP_COLUMNS)
        .map_err(csv_err)?;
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

/// What `rwiv poles` reports (Fig. 3b data), as JSON or as tables.
#[derive(serde::Serialize)]
pub struct PolesReport {
    pub wind_speed_mps: f64,
    pub elements: usize,
    /// 1-based node number.
    pub actuator_node: FreeNode,
    pub actuator_distance_m: f64,
    pub rivulet_equivalent_damping_per_s: f64,
    /// Open-loop modes (conjugate pairs), by natural frequency.
    pub open_loop: Vec<ModeInfo>,
    /// The controlled open-loop modes.
    pub controlled: Vec<ModeInfo>,
    /// Selected modes left alone: already damped beyond their target.
    pub already_damped: Vec<ModeInfo>,
    /// Target poles.
    pub targets: Vec<Pole>,
    /// The eigenvalue of A - b k nearest each target.
    pub closed_loop_at_targets: Vec<Pole>,
    /// Every eigenvalue of A - b k.
    pub closed_loop: Vec<Pole>,
    /// Largest distance from an uncontrolled open-loop eigenvalue to the nearest
    /// closed-loop one, relative to its modulus.
    pub max_relative_shift_of_uncontrolled: f64,
    /// Closed-loop eigenvalues with a positive real part.
    pub closed_loop_unstable: usize,
    /// The gain row k (f_c = -k (z - z_s)), state order [u, theta, u', theta'].
    pub gain: Vec<f64>,
    /// The label of each gain entry (`u1`, `theta1`, `u1'`, `theta1'`, 1-based).
    pub gain_labels: Vec<String>,
    pub gain_imag_ratio: f64,
    #[serde(skip)]
    list_all: bool,
}

impl PolesReport {
    pub fn new(d: &ActiveDesign, cl: &ClosedLoop, wind: f64, list_all: bool) -> Self {
        let layout = d.state_space.layout;
        let poles = |v: &[rwiv_core::modal::Complex64]| v.iter().map(|&z| z.into()).collect();
        PolesReport {
            wind_speed_mps: wind,
            elements: layout.elements(),
            actuator_node: d.state_space.actuator.node,
            actuator_distance_m: d.state_space.actuator.distance_m,
            rivulet_equivalent_damping_per_s: d.state_space.rivulet_damping,
            open_loop: d.open_loop.clone(),
            controlled: d.controlled_modes.clone(),
            already_damped: d.already_damped.clone(),
            targets: poles(&d.placement.targets),
            closed_loop_at_targets: poles(&cl.at_targets),
            closed_loop: poles(&cl.eigenvalues),
            max_relative_shift_of_uncontrolled: cl.max_relative_shift_of_uncontrolled,
            closed_loop_unstable: cl.unstable.len(),
            gain: d.placement.gain.clone(),
            gain_labels: (0..layout.dim()).map(|i| layout.label(i)).collect(),
            gain_imag_ratio: d.placement.gain_imag_ratio,
            list_all,
        }
    }

    pub fn table(&self) -> String {
        let mut s = self.modes_table();
        s.push_str(&self.controlled_table());
        s.push_str(&self.gain_table());
        s
    }

    fn modes_table(&self) -> String {
        let mut s = format!(
            "U0 = {} m/s, N = {}, actuator at node {} (x = {:.3} m); rivulet c_eq = {:.4} 1/s\n\nopen-loop modes{}:\n",
            self.wind_speed_mps,
            self.elements,
            self.actuator_node,
            self.actuator_distance_m,
            self.rivulet_equivalent_damping_per_s,
            if self.list_all {
                ""
            } else {
                " (the 12 lowest; --all for every one)"
            }
        );
        s.push_str(&format!(
            "{:>12} {:>12} {:>9} {:>10}  {:<8} {:>6} {:>6} {:>10}\n",
            "Re [1/s]", "Im [rad/s]", "f [Hz]", "zeta", "kind", "cable", "mode", "ctrl"
        ));
        for (i, m) in self.open_loop.iter().enumerate() {
            let controlled = self.controlled.iter().any(|c| c.index == m.index);
            if !self.list_all && i >= 12 && !controlled {
                continue;
            }
            s.push_str(&format!(
                "{:>12.5} {:>12.5} {:>9.4} {:>10.5}  {:<8} {:>6.2} {:>6} {:>10}\n",
                m.re,
                m.im,
                m.natural_frequency_hz,
                m.damping_ratio,
                format!("{:?}", m.kind).to_lowercase(),
                m.cable_participation,
                m.cable_mode,
                if controlled { "controlled" } else { "" }
            ));
        }
        s
    }

    fn controlled_table(&self) -> String {
        let mut s = "\ncontrolled pairs: open loop -> target | eig(A - b k) nearest the target\n"
            .to_owned();
        for (t, c) in self.targets.iter().zip(&self.closed_loop_at_targets) {
            let zeta = -t.re / t.re.hypot(t.im);
            s.push_str(&format!(
                "  target {:>10.5} {:+.5}i (zeta {:.4})  |  closed loop {:>10.5} {:+.5}i\n",
                t.re, t.im, zeta, c.re, c.im
            ));
        }
        for m in &self.controlled {
            s.push_str(&format!(
                "  open loop cable mode {}: {:.5} {:+.5}i (zeta {:+.4})\n",
                m.cable_mode, m.re, m.im, m.damping_ratio
            ));
        }
        for m in &self.already_damped {
            s.push_str(&format!(
                "  cable mode {} left alone: open-loop zeta {:+.4} already reaches the target (control.only_add_damping)\n",
                m.cable_mode, m.damping_ratio
            ));
        }
        s.push_str(&format!(
            "uncontrolled eigenvalues moved by at most {:.2e} (relative); {} closed-loop eigenvalue(s) with Re > 0\n",
            self.max_relative_shift_of_uncontrolled, self.closed_loop_unstable
        ));
        s
    }

    fn gain_table(&self) -> String {
        let mut s = format!(
            "\ngain row k (f_c = -k (z - z_s); |Im| / |Re| = {:.1e}):\n",
            self.gain_imag_ratio
        );
        let entries: Vec<String> = self
            .gain_labels
            .iter()
            .zip(&self.gain)
            .map(|(l, g)| format!("{l:>10} {g:>12.4e}"))
            .collect();
        for chunk in entries.chunks(4) {
            s.push_str(&format!("  {}\n", chunk.join("  ")));
        }
        s
    }
}
