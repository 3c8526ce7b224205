//! Stability from the linear model: for each mean wind speed the eigenvalues of
//! the case's state matrix (open loop, with the damper, or closed loop), the
//! cable modes followed across speeds, the wind-speed bands where some
//! eigenvalue has a positive real part with their edges found by bisection,
//! and maps of the largest real part over wind speed x yaw.

use num_complex::Complex64;
use rayon::prelude::*;
use serde::Serialize;

use crate::aero::AeroData;
use crate::control::{ControlCase, closed_loop};
use crate::device::Device;
use crate::error::{ModalError, ParamError, RwivError};
use crate::linearize::linearize;
use crate::modal::{ModeInfo, classify, decompose, find_cable_mode, mac};
use crate::params::Params;
use crate::spectrum::{Declined, ModalBlocks};
use crate::system::CableRivuletModel;

/// The state matrix whose eigenvalues decide the stability of `case`.
pub fn case_state_matrix(
    model: &CableRivuletModel,
    case: ControlCase,
) -> Result<faer::Mat<f64>, RwivError> {
    // The case's devices on the full plant at this wind speed: dampers in
    // `C`, a controller (designed on its own model, perhaps at another wind
    // speed or without the rivulet) fed back.
    device_state_matrix(model, crate::control::build(model, case)?.as_deref())
}

/// The state matrix of `model` with `device` (the bare plant without one).
fn device_state_matrix(
    model: &CableRivuletModel,
    device: Option<&dyn Device>,
) -> Result<faer::Mat<f64>, RwivError> {
    Ok(match device {
        None => linearize(model, &[])?.a,
        Some(device) => closed_loop(model, device)?,
    })
}

/// The linear model of one case at one wind speed, assessed: its devices,
/// its modes and whether any grows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CaseModes {
    /// The case.
    pub case: ControlCase,
    /// `U0` \[m/s\].
    pub wind_speed_mps: f64,
    /// The case's devices, described (`None` for the bare cable).
    pub devices: Option<String>,
    /// Every mode (conjugate pairs), classified, by natural frequency; empty
    /// when a device adds states of its own (an observer, a lag), whose modes
    /// the classification (by the plant's layout) cannot name.
    pub modes: Vec<ModeInfo>,
    /// `max Re(lambda)` \[1/s\] over every eigenvalue.
    pub max_real_part_per_s: f64,
    /// The eigenvalues with `Re > 0`.
    pub unstable: usize,
}

/// The modes of `case`'s linear model (plant, dampers and closed loop) for an
/// assembled model: what `rwiv poles` shows for the configured devices.
///
/// # Errors
/// As [`case_state_matrix`], and a failed decomposition or classification.
pub fn case_modes(model: &CableRivuletModel, case: ControlCase) -> Result<CaseModes, RwivError> {
    // The case's devices, built (and an active one designed) once.
    let device = crate::control::build(model, case)?;
    let a = match &device {
        None => linearize(model, &[])?.a,
        Some(d) => closed_loop(model, d.as_ref())?,
    };
    let mut dec = decompose(a.as_ref())?;
    let modes = if a.nrows() == model.layout().dim() {
        dec.layout = Some(model.layout());
        dec.mesh = Some(model.cable().mesh.clone());
        classify(&dec)?
    } else {
        Vec::new()
    };
    Ok(CaseModes {
        case,
        wind_speed_mps: model.wind_speed(),
        devices: device.map(|d| d.describe()),
        modes,
        max_real_part_per_s: largest_real_part(&dec.eigenvalues),
        unstable: dec.eigenvalues.iter().filter(|l| l.re > 0.0).count(),
    })
}

/// The largest real part \[1/s\] of the eigenvalues of `case` at `wind_speed`.
pub fn max_real_part(
    params: &Params,
    data: &AeroData,
    wind_speed: f64,
    case: ControlCase,
) -> Result<f64, RwivError> {
    let model = CableRivuletModel::assemble(params, data, wind_speed)?;
    model_max_real_part(&model, case)
}

/// The largest real part \[1/s\] of the eigenvalues of `case` for an assembled
/// model (eigenvalues only).
pub fn model_max_real_part(model: &CableRivuletModel, case: ControlCase) -> Result<f64, RwivError> {
    device_max_real_part(model, crate::control::build(model, case)?.as_deref())
}

/// The largest real part \[1/s\] of the eigenvalues of `model` with `device`
/// (a device already built: a sweep's point simulates and assesses the same one).
pub fn device_max_real_part(
    model: &CableRivuletModel,
    device: Option<&dyn Device>,
) -> Result<f64, RwivError> {
    let a = device_state_matrix(model, device)?;
    let ev = a
        .eigenvalues()
        .map_err(|_| ModalError::NoConvergence { n: a.nrows() })?;
    Ok(largest_real_part(&ev))
}

/// [`max_real_part`] mode by mode where the linear model decouples (a
/// uniform mesh, the bare cable or one dashpot: [`crate::spectrum`]), the
/// dense eigenvalues otherwise, or where the mode-by-mode roots are not
/// certified. The two agree to 1e-9 in the tests (`tests/suite/spectrum.rs`);
/// the bridge's band scans take this one.
pub fn scan_max_real_part(
    params: &Params,
    data: &AeroData,
    wind_speed: f64,
    case: ControlCase,
) -> Result<f64, RwivError> {
    let model = CableRivuletModel::assemble(params, data, wind_speed)?;
    let device = crate::control::build(&model, case)?;
    mode_by_mode_max_real_part(&model, device.as_deref())
        .or_else(|_| device_max_real_part(&model, device.as_deref()))
}

/// The largest real part \[1/s\] of `model` with `device` by
/// [`crate::spectrum`].
///
/// # Errors
/// Why that route does not apply, or its roots are not certified: the
/// dense route ([`device_max_real_part`]) is then the one to take.
pub fn mode_by_mode_max_real_part(
    model: &CableRivuletModel,
    device: Option<&dyn Device>,
) -> Result<f64, Declined> {
    let dashpot = match device {
        None => None,
        Some(d) => {
            let lin = d.linearization().ok_or(Declined::NotOneDashpot)?;
            if !lin.blocks.is_empty() || lin.dashpots.len() > 1 {
                return Err(Declined::NotOneDashpot);
            }
            lin.dashpots.first().copied()
        }
    };
    let ev = ModalBlocks::of(model)?.eigenvalues(dashpot.as_ref())?;
    Ok(largest_real_part(&ev))
}

/// `max_j Re(lambda_j)`.
fn largest_real_part(eigenvalues: &[Complex64]) -> f64 {
    eigenvalues
        .iter()
        .map(|l| l.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// One cable mode followed across the wind speeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackedMode {
    /// Cable mode number at the first speed.
    pub cable_mode: usize,
    /// Damped frequency `Im(lambda) / 2 pi` \[Hz\] at each speed.
    pub frequency_hz: Vec<f64>,
    /// `-Re(lambda) / |lambda|` at each speed.
    pub damping_ratio: Vec<f64>,
    /// `Re(lambda)` \[1/s\] at each speed.
    #[serde(rename = "real_part_per_s")]
    pub real_part: Vec<f64>,
}

/// A wind-speed range in which some eigenvalue has a positive real part.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, serde::Deserialize)]
pub struct Band {
    /// Lower edge \[m/s\] (the first speed if the band starts below the range).
    pub from_mps: f64,
    /// Upper edge \[m/s\] (the last speed if it goes beyond the range).
    pub to_mps: f64,
    /// Whether `from_mps` is a located edge (else: the range's start).
    pub from_is_edge: bool,
    /// Whether `to_mps` is a located edge (else: the range's end).
    pub to_is_edge: bool,
}

/// The stability diagram of one case over a range of wind speeds.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityDiagram {
    pub case: ControlCase,
    /// The mean wind speeds `U0` \[m/s\].
    #[serde(rename = "wind_speed_mps")]
    pub wind_speeds: Vec<f64>,
    /// The largest real part of all eigenvalues at each speed \[1/s\].
    #[serde(rename = "max_real_part_per_s")]
    pub max_real_part: Vec<f64>,
    pub modes: Vec<TrackedMode>,
    pub bands: Vec<Band>,
    /// Tolerance to which the band edges are located \[m/s\].
    pub edge_tolerance_mps: f64,
}

/// The eigenvalues with `Im > 0` at one speed and the cable-displacement part
/// of their eigenvectors (what the tracking compares).
struct Candidates {
    eigenvalues: Vec<Complex64>,
    shapes: Vec<Vec<Complex64>>,
    /// The index (in `eigenvalues`) of each cable mode 1..=n at this speed, by
    /// classification (used to start the tracks).
    classified: Vec<Option<usize>>,
    /// The largest real part of all the eigenvalues.
    max_re: f64,
}

fn candidates_at(
    model: &CableRivuletModel,
    case: ControlCase,
    n_modes: usize,
) -> Result<Candidates, RwivError> {
    let a = case_state_matrix(model, case)?;
    if a.nrows() != model.layout().dim() {
        return Err(crate::error::ControlError::BadMatrix {
            what: "the stability diagram".to_owned(),
            reason: format!(
                "tracks the cable modes of the plant's {} states, but this controller adds {} states of its own (an observer's estimate, an actuator lag, a tuned controller's states): use `rwiv poles --wind U --wind-range FROM:TO:STEP` (with --controller FILE for a tuned one) for its closed loop over wind speed, or a controller without states here",
                model.layout().dim(),
                a.nrows() - model.layout().dim()
            ),
        }
        .into());
    }
    let mut dec = decompose(a.as_ref())?;
    dec.layout = Some(model.layout());
    dec.mesh = Some(model.cable().mesh.clone());
    let modes = classify(&dec)?;
    let nu = model.layout().cable_dofs();
    let upper: Vec<usize> = (0..dec.eigenvalues.len())
        .filter(|&j| dec.eigenvalues[j].im > 0.0)
        .collect();
    let classified = (1..=n_modes)
        .map(|n| find_cable_mode(&modes, n).and_then(|m| upper.iter().position(|&j| j == m.index)))
        .collect();
    Ok(Candidates {
        max_re: largest_real_part(&dec.eigenvalues),
        eigenvalues: upper.iter().map(|&j| dec.eigenvalues[j]).collect(),
        shapes: upper
            .iter()
            .map(|&j| (0..nu).map(|i| dec.right[(i, j)]).collect())
            .collect(),
        classified,
    })
}

/// Follows cable mode `n` (index `k = n - 1`) from speed to speed: among the
/// eigenvalues whose shape is like the previous one (MAC > 0.5), the nearest;
/// failing that, the most alike.
fn track(all: &[Candidates], k: usize) -> Option<Vec<usize>> {
    let mut path = vec![all.first()?.classified[k]?];
    for w in all.windows(2) {
        let (prev, next) = (&w[0], &w[1]);
        let j = *path.last()?;
        let (lam, shape) = (prev.eigenvalues[j], &prev.shapes[j]);
        let macs: Vec<f64> = next.shapes.iter().map(|s| mac(shape, s)).collect();
        let alike = (0..macs.len()).filter(|&i| macs[i] > 0.5).min_by(|&a, &b| {
            (next.eigenvalues[a] - lam)
                .norm()
                .total_cmp(&(next.eigenvalues[b] - lam).norm())
        });
        let best =
            alike.or_else(|| (0..macs.len()).max_by(|&a, &b| macs[a].total_cmp(&macs[b])))?;
        path.push(best);
    }
    Some(path)
}

/// `U0 -> max Re` at one wind speed (dense or mode by mode).
type MaxRealPart<'a> = dyn Fn(f64) -> Result<f64, RwivError> + 'a;

/// Bisection on the sign of `max Re` between `lo` (sign `s_lo`) and `hi`.
fn edge(
    max_re: &MaxRealPart<'_>,
    (mut lo, mut hi): (f64, f64),
    unstable_at_lo: bool,
    tol: f64,
) -> Result<f64, RwivError> {
    while hi - lo > tol {
        let mid = 0.5 * (lo + hi);
        let unstable = max_re(mid)? > 0.0;
        if unstable == unstable_at_lo {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok(0.5 * (lo + hi))
}

/// The bands where `max Re > 0`, edges bisected to `tol` \[m/s\].
fn bands(
    max_re_at: &MaxRealPart<'_>,
    speeds: &[f64],
    max_re: &[f64],
    tol: f64,
) -> Result<Vec<Band>, RwivError> {
    let unstable: Vec<bool> = max_re.iter().map(|&r| r > 0.0).collect();
    let mut out = Vec::new();
    let mut k = 0;
    while k < speeds.len() {
        if !unstable[k] {
            k += 1;
            continue;
        }
        let start = k;
        while k + 1 < speeds.len() && unstable[k + 1] {
            k += 1;
        }
        let from = if start == 0 {
            (speeds[0], false)
        } else {
            (
                edge(max_re_at, (speeds[start - 1], speeds[start]), false, tol)?,
                true,
            )
        };
        let to = if k + 1 == speeds.len() {
            (speeds[k], false)
        } else {
            (
                edge(max_re_at, (speeds[k], speeds[k + 1]), true, tol)?,
                true,
            )
        };
        out.push(Band {
            from_mps: from.0,
            to_mps: to.0,
            from_is_edge: from.1,
            to_is_edge: to.1,
        });
        k += 1;
    }
    Ok(out)
}

/// The speeds of a diagram or a band scan: not too many, at least two,
/// increasing.
fn check_speeds(wind_speeds: &[f64]) -> Result<(), ParamError> {
    crate::params::check_wind_speed_count("wind_speeds", wind_speeds.len())?;
    if wind_speeds.len() < 2 || wind_speeds.windows(2).any(|w| w[1] <= w[0]) {
        return Err(ParamError::new(
            "wind_speeds",
            wind_speeds.len(),
            "need at least two, increasing",
        ));
    }
    Ok(())
}

/// The largest real part over a grid of wind speeds and the unstable bands,
/// eigenvalues only (no mode tracking): what [`band_scan`] gives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandScan {
    /// `U0` \[m/s\].
    pub wind_speeds: Vec<f64>,
    /// `max Re(lambda)` \[1/s\] at each speed.
    pub max_real_part: Vec<f64>,
    /// The bands where it is positive, edges bisected to the tolerance.
    pub bands: Vec<Band>,
}

/// The largest real part of `case` at each of `wind_speeds` (increasing, in
/// parallel) and the bands where it is positive, edges bisected to `tol`
/// \[m/s\]: the cheap half of [`stability_diagram`], its eigenvalues by
/// [`scan_max_real_part`] (mode by mode where the model decouples).
///
/// # Errors
/// Bad parameters or tables, a wind speed outside the tables, or a failed
/// decomposition.
pub fn band_scan(
    params: &Params,
    data: &AeroData,
    wind_speeds: &[f64],
    case: ControlCase,
    tol: f64,
) -> Result<BandScan, RwivError> {
    params.validate()?;
    check_speeds(wind_speeds)?;
    let at = |u: f64| scan_max_real_part(params, data, u, case);
    let max_re: Vec<f64> = wind_speeds
        .par_iter()
        .map(|&u| at(u))
        .collect::<Result<_, RwivError>>()?;
    let bands = bands(&at, wind_speeds, &max_re, tol)?;
    Ok(BandScan {
        wind_speeds: wind_speeds.to_vec(),
        max_real_part: max_re,
        bands,
    })
}

/// The stability diagram of `case` over `wind_speeds` (increasing), with cable
/// modes `1..=n_modes` tracked, in parallel over the speeds.
///
/// # Errors
/// Bad parameters or tables, a wind speed outside the tables, fewer than two
/// speeds, or a decomposition that fails.
pub fn stability_diagram(
    params: &Params,
    data: &AeroData,
    wind_speeds: &[f64],
    case: ControlCase,
    n_modes: usize,
) -> Result<StabilityDiagram, RwivError> {
    params.validate()?;
    check_speeds(wind_speeds)?;
    if !(1..params.cable.elements).contains(&n_modes) {
        return Err(ParamError::new(
            "modes",
            n_modes,
            &format!(
                "must lie in [1, cable.elements - 1 = {}]",
                params.cable.elements - 1
            ),
        )
        .into());
    }
    let all: Vec<Candidates> = wind_speeds
        .par_iter()
        .map(|&u| {
            let model = CableRivuletModel::assemble(params, data, u)?;
            candidates_at(&model, case, n_modes)
        })
        .collect::<Result<_, RwivError>>()?;
    let max_re: Vec<f64> = all.iter().map(|c| c.max_re).collect();
    let modes = (0..n_modes)
        .filter_map(|k| {
            let path = track(&all, k)?;
            let lam: Vec<Complex64> = path
                .iter()
                .zip(&all)
                .map(|(&j, c)| c.eigenvalues[j])
                .collect();
            Some(TrackedMode {
                cable_mode: k + 1,
                frequency_hz: lam
                    .iter()
                    .map(|l| l.im / (2.0 * std::f64::consts::PI))
                    .collect(),
                damping_ratio: lam.iter().map(|l| -l.re / l.norm()).collect(),
                real_part: lam.iter().map(|l| l.re).collect(),
            })
        })
        .collect();
    let tol = 1e-5;
    let at = |u: f64| max_real_part(params, data, u, case);
    let bands = bands(&at, wind_speeds, &max_re, tol)?;
    Ok(StabilityDiagram {
        case,
        wind_speeds: wind_speeds.to_vec(),
        max_real_part: max_re,
        modes,
        bands,
        edge_tolerance_mps: tol,
    })
}

/// The largest real part over `wind_speeds x yaws_deg` (row-major: one row per
/// yaw), in parallel.
pub fn yaw_map(
    params: &Params,
    data: &AeroData,
    wind_speeds: &[f64],
    yaws_deg: &[f64],
    case: ControlCase,
) -> Result<Vec<f64>, RwivError> {
    // Every yaw is checked before anything runs.
    for &b in yaws_deg {
        let mut p = params.clone();
        p.wind.yaw_deg = b;
        p.validate()?;
    }
    let cells: Vec<(f64, f64)> = yaws_deg
        .iter()
        .flat_map(|&b| wind_speeds.iter().map(move |&u| (b, u)))
        .collect();
    cells
        .par_iter()
        .map(|&(b, u)| {
            let mut p = params.clone();
            p.wind.yaw_deg = b;
            max_real_part(&p, data, u, case)
        })
        .collect()
}
