//! The turbulent wind generator checked as a wind engineer checks one: the
//! target spectra's normalisation, the closed-form coherence factor against
//! a Cholesky decomposition, and generated records against the target (Welch
//! spectrum per octave band, standard deviation, Davenport co-coherence,
//! mean), and their determinism for a seed.

use num_complex::Complex64;
use rustfft::FftPlanner;
use rwiv::turbulence::{Component, davenport, markov_factor, spectrum};
use rwiv::{SpectrumKind, TurbulenceParams, TurbulentField, WindField};

use crate::common::windy_params;

const U0: f64 = 9.0;

fn params(intensity: f64) -> TurbulenceParams {
    TurbulenceParams {
        intensity_u: intensity,
        ..TurbulenceParams::default()
    }
}

/// Points every `dx` metres, `n` of them.
fn line(n: usize, dx: f64) -> Vec<f64> {
    (0..n).map(|i| i as f64 * dx).collect()
}

/// Each target spectrum integrates to sigma^2 (1e-3, a log-spaced
/// trapezoid over 1e-6 .. 1e4 Hz, with the tails' power laws added).
#[test]
fn each_spectrum_integrates_to_its_variance() {
    for kind in [SpectrumKind::VonKarman, SpectrumKind::Kaimal] {
        for c in [Component::U, Component::W] {
            let (sigma, len) = (1.3, 80.0);
            let (lo, hi, n) = (1e-6f64, 1e4f64, 200_000);
            let r = (hi / lo).powf(1.0 / n as f64);
            let mut total = 0.0;
            let mut f = lo;
            for _ in 0..n {
                let g = f * r;
                total += 0.5
                    * (spectrum(kind, c, f, sigma, len, U0) + spectrum(kind, c, g, sigma, len, U0))
                    * (g - f);
                f = g;
            }
            // Above 1e4 Hz, S ~ f^(-5/3): its integral is 1.5 f S(f).
            total += 1.5 * hi * spectrum(kind, c, hi, sigma, len, U0);
            let ratio = total / (sigma * sigma);
            assert!((ratio - 1.0).abs() < 1e-3, "{kind:?} {c:?}: {ratio}");
        }
    }
}

/// The recursion's factor `H` is the Cholesky factor of the Davenport
/// coherence matrix, on an uneven line of points: `H H^T` equals the matrix
/// and `H` equals its Cholesky decomposition (computed here), to 1e-12.
#[test]
fn the_markov_factor_is_the_cholesky_factor_of_the_coherence_matrix() {
    let x = [0.0, 1.5, 4.0, 4.5, 9.0, 17.0, 18.0, 30.0];
    let n = x.len();
    for f in [0.01, 0.3, 2.0] {
        let h = markov_factor(10.0, f, &x, U0);
        let mut c = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                c[i * n + j] = davenport(10.0, f, x[i] - x[j], U0);
                let hh: f64 = (0..n).map(|m| h[i * n + m] * h[j * n + m]).sum();
                assert!(
                    (hh - c[i * n + j]).abs() < 1e-12,
                    "H H^T at ({i}, {j}), f = {f}"
                );
            }
        }
        // Cholesky-Banachiewicz.
        let mut l = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..=i {
                let s: f64 = (0..j).map(|k| l[i * n + k] * l[j * n + k]).sum();
                l[i * n + j] = if i == j {
                    (c[i * n + i] - s).sqrt()
                } else {
                    (c[i * n + j] - s) / l[j * n + j]
                };
            }
        }
        for (a, b) in h.iter().zip(&l) {
            assert!((a - b).abs() < 1e-12, "f = {f}: {a} vs {b}");
        }
    }
}

/// One-sided Welch estimates of the auto-spectra of `a` and `b` and of their
/// cross-spectrum, Hann window, 50 % overlap, segments of `nseg` samples at
/// rate `fs`: `(f, S_aa, S_bb, S_ab)` for the bins 1 .. nseg/2 - 1.
#[allow(clippy::type_complexity)]
fn welch(
    a: &[f64],
    b: &[f64],
    fs: f64,
    nseg: usize,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<Complex64>) {
    let fft = FftPlanner::<f64>::new().plan_fft_forward(nseg);
    let w: Vec<f64> = (0..nseg)
        .map(|i| 0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / nseg as f64).cos())
        .collect();
    let norm = fs * w.iter().map(|v| v * v).sum::<f64>();
    let bins = nseg / 2 - 1;
    let (mut saa, mut sbb, mut sab) = (
        vec![0.0; bins],
        vec![0.0; bins],
        vec![Complex64::new(0.0, 0.0); bins],
    );
    let mut count = 0.0;
    let mut start = 0;
    while start + nseg <= a.len() {
        let seg = |x: &[f64]| -> Vec<Complex64> {
            let mean = x[start..start + nseg].iter().sum::<f64>() / nseg as f64;
            let mut v: Vec<Complex64> = (0..nseg)
                .map(|i| Complex64::new((x[start + i] - mean) * w[i], 0.0))
                .collect();
            fft.process(&mut v);
            v
        };
        let (xa, xb) = (seg(a), seg(b));
        for k in 0..bins {
            saa[k] += 2.0 * xa[k + 1].norm_sqr() / norm;
            sbb[k] += 2.0 * xb[k + 1].norm_sqr() / norm;
            sab[k] += 2.0 * xa[k + 1] * xb[k + 1].conj() / norm;
        }
        count += 1.0;
        start += nseg / 2;
    }
    let f = (1..=bins).map(|k| k as f64 * fs / nseg as f64).collect();
    saa.iter_mut().for_each(|v| *v /= count);
    sbb.iter_mut().for_each(|v| *v /= count);
    sab.iter_mut().for_each(|v| *v /= count);
    (f, saa, sbb, sab)
}

/// A one-hour field on 26 points 2 m apart (50 m of cable), seed `seed`.
fn hour_field(seed: u64) -> TurbulentField {
    let mut p = params(0.1);
    p.frequency_resolution_hz = Some(1.0 / 3600.0);
    TurbulentField::generate(&p, &line(26, 2.0), U0, 3600.0, seed, f64::INFINITY).unwrap()
}

/// The Welch spectrum of `u` (200 s segments, averaged over 8 seeds and over
/// the points 0 and 25, 50 m apart) lies within 10 % of the target's power in
/// every octave band from 0.01 Hz to the cut-off (4 Hz); the same holds for
/// `w`. The target spectrum is the von Karman one at I_u = 0.1, I_w = 0.05.
#[test]
fn the_welch_spectrum_matches_the_target_in_every_octave_band() {
    let p = params(0.1);
    let fs = 1.0 / hour_field(1).dt();
    let nseg = (200.0 * fs).round() as usize;
    let mut est_u: Vec<f64> = Vec::new();
    let mut est_w: Vec<f64> = Vec::new();
    let mut freqs = Vec::new();
    let seeds = 8;
    for seed in 0..seeds {
        let field = hour_field(seed);
        for e in [0, 25] {
            let (u, w) = field.series(e);
            let (f, su, sw, _) = welch(&u, &w, fs, nseg);
            if est_u.is_empty() {
                est_u = vec![0.0; f.len()];
                est_w = vec![0.0; f.len()];
                freqs = f;
            }
            for k in 0..freqs.len() {
                est_u[k] += su[k] / (2 * seeds) as f64;
                est_w[k] += sw[k] / (2 * seeds) as f64;
            }
        }
    }
    let (su_sigma, sw_sigma) = (0.1 * U0, 0.05 * U0);
    let mut lo = 0.01;
    let mut bands = 0;
    while lo < p.cutoff_hz {
        let hi = (2.0 * lo).min(p.cutoff_hz);
        let inside: Vec<usize> = (0..freqs.len())
            .filter(|&k| freqs[k] >= lo && freqs[k] < hi)
            .collect();
        assert!(
            inside.len() >= 2,
            "band [{lo}, {hi}) holds {} bins",
            inside.len()
        );
        for (name, est, sigma, len, c) in [
            ("u", &est_u, su_sigma, p.length_scale_u_m, Component::U),
            ("w", &est_w, sw_sigma, p.length_scale_w_m, Component::W),
        ] {
            let got: f64 = inside.iter().map(|&k| est[k]).sum();
            let want: f64 = inside
                .iter()
                .map(|&k| spectrum(p.spectrum, c, freqs[k], sigma, len, U0))
                .sum();
            let r = got / want;
            assert!(
                (r - 1.0).abs() < 0.10,
                "{name}, band [{lo:.3}, {hi:.3}) Hz: estimate / target = {r:.3}"
            );
        }
        bands += 1;
        lo = hi;
    }
    assert_eq!(bands, 9);
}

/// Over a long record, ten hours, the standard deviation of `u` is within
/// 3 % of I_u U0 at every point, its mean within 1 % of that standard
/// deviation of U0 (a whole period: 0 to round-off), and `w`'s the same with
/// I_w = I_u / 2. (One hour is not long enough for 3 %: most of `u`'s
/// variance is in a few bins below 0.01 Hz, and over one hour the standard
/// deviation at these points misses it by up to 6.7 % over seeds 0 to 19;
/// over ten hours by at most 2.6 %, both components, checked when this was
/// written.) Three points at 0, 14 and 50 m: their coherence is that of
/// the points 0, 7 and 25 of a 2 m line, and the field's memory stays small.
#[test]
fn the_standard_deviation_and_the_mean_match_the_intensity() {
    const HOURS: f64 = 10.0;
    let mut p = params(0.1);
    p.frequency_resolution_hz = Some(1.0 / (3600.0 * HOURS));
    let x = [0.0, 14.0, 50.0];
    let field = TurbulentField::generate(&p, &x, U0, 3600.0 * HOURS, 3, f64::INFINITY).unwrap();
    // `realised_std` (what `rwiv wind` prints) is the elements' mean of it.
    let sd = |x: &[f64]| {
        let m = x.iter().sum::<f64>() / x.len() as f64;
        (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
    };
    let mean_sd = (0..x.len()).fold([0.0, 0.0], |[a, b], e| {
        let (u, w) = field.series(e);
        let n = x.len() as f64;
        [a + sd(&u) / n, b + sd(&w) / n]
    });
    let got = field.realised_std();
    assert!((got[0] - mean_sd[0]).abs() < 1e-12 && (got[1] - mean_sd[1]).abs() < 1e-12);
    assert!((got[0] / (0.1 * U0) - 1.0).abs() < 0.03, "{got:?}");
    for e in 0..x.len() {
        let (u, w) = field.series(e);
        for (name, x, mean, sigma) in [("u", &u, U0, 0.1 * U0), ("w", &w, 0.0, 0.05 * U0)] {
            let n = x.len() as f64;
            let m = x.iter().sum::<f64>() / n;
            let sd = (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / n).sqrt();
            assert!(
                (sd / sigma - 1.0).abs() < 0.03,
                "{name} at point {e}: sd {sd} vs {sigma}"
            );
            assert!(
                (m - mean).abs() < 0.01 * sd,
                "{name} at point {e}: mean {m} vs {mean}"
            );
        }
    }
}

/// The co-coherence (the real part of the coherency: Davenport's is real)
/// of `u` between points 10 m and 40 m apart, in every octave band from
/// 0.01 Hz to the cut-off, within 0.05 of Davenport's `exp(-C f dx / U0)`
/// averaged over the same bins (16 seeds, 200 s segments); `w` with its own
/// decay coefficient the same. (With 8 seeds the estimate's scatter reaches
/// 0.059 for one of six groups of seeds; with 16 it stays below 0.036 in
/// each of four groups, every band, checked when this was written.)
#[test]
fn the_coherence_follows_davenport_at_10_and_40_m() {
    let p = params(0.1);
    let fs = 1.0 / hour_field(1).dt();
    let nseg = (200.0 * fs).round() as usize;
    for (dx, j) in [(10.0, 5), (40.0, 20)] {
        for (name, decay) in [("u", p.coherence_decay_u), ("w", p.coherence_decay_w)] {
            let mut saa: Vec<f64> = Vec::new();
            let mut sbb: Vec<f64> = Vec::new();
            let mut sab: Vec<Complex64> = Vec::new();
            let mut freqs = Vec::new();
            for seed in 0..16 {
                let field = hour_field(seed);
                let (a, b) = if name == "u" {
                    (field.series(0).0, field.series(j).0)
                } else {
                    (field.series(0).1, field.series(j).1)
                };
                let (f, xa, xb, xab) = welch(&a, &b, fs, nseg);
                if saa.is_empty() {
                    saa = vec![0.0; f.len()];
                    sbb = vec![0.0; f.len()];
                    sab = vec![Complex64::new(0.0, 0.0); f.len()];
                    freqs = f;
                }
                for k in 0..freqs.len() {
                    saa[k] += xa[k];
                    sbb[k] += xb[k];
                    sab[k] += xab[k];
                }
            }
            let mut lo = 0.01;
            let mut checked = 0;
            while lo < p.cutoff_hz {
                let hi = 2.0 * lo;
                let inside: Vec<usize> = (0..freqs.len())
                    .filter(|&k| freqs[k] >= lo && freqs[k] < hi.min(p.cutoff_hz))
                    .collect();
                let got = inside
                    .iter()
                    .map(|&k| sab[k].re / (saa[k] * sbb[k]).sqrt())
                    .sum::<f64>()
                    / inside.len() as f64;
                let want = inside
                    .iter()
                    .map(|&k| davenport(decay, freqs[k], dx, U0))
                    .sum::<f64>()
                    / inside.len() as f64;
                assert!(
                    (got - want).abs() < 0.05,
                    "{name}, dx = {dx} m, band [{lo:.3}, {hi:.3}) Hz: {got:.3} vs {want:.3}"
                );
                checked += 1;
                lo = hi;
            }
            assert_eq!(checked, 9, "{name}, dx = {dx}: {checked} bands");
        }
    }
}

/// A seed gives the same field to the bit (generated twice, and on a
/// one-thread and a two-thread pool); another seed another field; the
/// interpolated field passes through its samples and `sample` equals the
/// element-wise reads to the bit.
#[test]
fn a_seed_fixes_the_field_to_the_bit() {
    let p = params(0.1);
    let x = line(50, 3.0);
    let make = |seed| TurbulentField::generate(&p, &x, U0, 600.0, seed, 6.4).unwrap();
    let a = make(7);
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let b = pool(1).install(|| make(7));
    let c = pool(2).install(|| make(7));
    let d = make(8);
    let bits = |f: &TurbulentField| -> Vec<u64> {
        (0..f.samples())
            .flat_map(|k| {
                f.speed_row(k)
                    .iter()
                    .chain(f.vertical_row(k))
                    .map(|v| v.to_bits())
                    .collect::<Vec<_>>()
            })
            .collect()
    };
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(bits(&a), bits(&c));
    let (ba, bd) = (bits(&a), bits(&d));
    let same = ba.iter().zip(&bd).filter(|(x, y)| x == y).count();
    assert!(
        same < ba.len() / 1000,
        "seeds 7 and 8 share {same} of {} values",
        ba.len()
    );
    let k = 1234;
    let t = k as f64 * a.dt();
    assert!((a.speed(t, 3) - a.speed_row(k)[3]).abs() < 1e-12);
    let (mut s, mut w) = (vec![0.0; 50], vec![0.0; 50]);
    a.sample(t + 0.37 * a.dt(), &mut s, &mut w);
    for e in 0..50 {
        assert_eq!(s[e].to_bits(), a.speed(t + 0.37 * a.dt(), e).to_bits());
        assert_eq!(w[e].to_bits(), a.vertical(t + 0.37 * a.dt(), e).to_bits());
    }
}

/// A field that would reverse the wind is refused with the element and
/// time; a zero intensity gives the mean speed everywhere.
#[test]
fn a_reversing_wind_is_a_named_error() {
    let mut p = params(0.5);
    p.length_scale_u_m = 10.0;
    let x = line(10, 3.0);
    let Err(e) = TurbulentField::generate(&p, &x, 1.0, 600.0, 3, 6.4) else {
        panic!("sigma_u = 0.5 m/s at U0 = 1 m/s did not reverse the wind in 600 s");
    };
    let e = e.to_string();
    assert!(
        e.contains("reverses") && e.contains("element") && e.contains("intensity_u"),
        "{e}"
    );
    let calm = TurbulentField::generate(&params(0.0), &x, U0, 600.0, 3, 6.4).unwrap();
    assert!((0..calm.samples()).all(|k| calm.speed_row(k).iter().all(|&v| v == U0)));
}

/// A vertical air velocity `w` acts as a cable velocity of `-w cos alpha`
/// (Eq. 6: `U sin gamma + u' - w cos alpha`), at any inclination; `w = 0`
/// is the horizontal inflow to the bit.
#[test]
fn a_vertical_gust_acts_as_minus_w_cos_alpha_of_cable_velocity() {
    for alpha in [0.0, 30.0, 45.0, 80.0] {
        let mut p = rwiv::Params::default();
        p.wind.inclination_deg = alpha;
        let model = rwiv::CableRivuletModel::assemble(&p, &rwiv::AeroData::default(), 9.0).unwrap();
        let load = model.load();
        let theta0 = load.theta0();
        assert_eq!(
            load.inflow_with_vertical(9.0, 0.0, theta0),
            load.inflow_at(9.0, theta0)
        );
        for (w, v, th) in [(0.4, 0.1, 0.02), (-0.7, -0.2, -0.05), (1.1, 0.0, 0.0)] {
            let got = load.eval_in(&load.inflow_with_vertical(9.0, w, theta0), v, th);
            let want = load.eval(v - w * alpha.to_radians().cos(), th);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs().max(1.0),
                "alpha {alpha}, w {w}: {got} vs {want}"
            );
        }
    }
}

/// Turbulence off (both intensities 0) attaches no field: the model is the
/// steady one. On, the field is attached, at the model's mesh.
#[test]
fn turbulence_off_leaves_the_steady_model() {
    let mut p = windy_params(12, 20.0);
    p.turbulence.intensity_u = 0.0;
    let m = rwiv::CableRivuletModel::assemble(&p, &rwiv::AeroData::default(), 9.0).unwrap();
    assert!(m.with_turbulence(3).unwrap().wind_field().is_none());
    let p = windy_params(12, 20.0);
    let m = rwiv::CableRivuletModel::assemble(&p, &rwiv::AeroData::default(), 9.0).unwrap();
    assert!(m.with_turbulence(3).unwrap().wind_field().is_some());
}

/// Turbulence intensity 0 is the steady wind to the bit, whatever the rest of
/// `[turbulence]` says (another spectrum, seed, length scales, coherence,
/// cut-off, sampling, time constant): `simulate`'s records for the three
/// cases and a sweep's figures are bitwise those of the default parameters.
#[test]
fn intensity_zero_reproduces_the_steady_results_to_the_bit() {
    let mut steady = rwiv::Params::default();
    steady.cable.elements = 12;
    steady.simulation.duration_s = 20.0;
    let mut off = steady.clone();
    off.turbulence = rwiv::TurbulenceParams {
        intensity_u: 0.0,
        intensity_w: Some(0.0),
        spectrum: rwiv::SpectrumKind::Kaimal,
        length_scale_u_m: 90.0,
        length_scale_w_m: 9.0,
        coherence_decay_u: 7.0,
        coherence_decay_w: 4.0,
        cutoff_hz: 2.0,
        sample_rate_hz: 10.0,
        frequency_resolution_hz: Some(0.01),
        seed: 7,
        equilibrium_time_constant_s: Some(1.0),
        exceedance_m: 0.02,
    };
    assert!(!off.turbulence.is_on() && off.turbulence != steady.turbulence);
    let data = rwiv::AeroData::default();
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    for case in [
        rwiv::ControlCase::None,
        rwiv::ControlCase::Passive,
        rwiv::ControlCase::Active,
    ] {
        let run = |p: &rwiv::Params| {
            let m = rwiv::CableRivuletModel::assemble(p, &data, 9.0)
                .unwrap()
                .with_turbulence(p.turbulence.seed)
                .unwrap();
            rwiv::simulate(&m, case, rwiv::Record::Full).unwrap()
        };
        let (a, b) = (run(&steady), run(&off));
        assert_eq!(a.t.len(), 1001, "{case:?}");
        assert_eq!(bits(&a.midspan), bits(&b.midspan), "{case:?}");
        assert_eq!(bits(&a.force), bits(&b.force), "{case:?}");
        let (da, db) = (a.displacement.unwrap(), b.displacement.unwrap());
        assert_eq!(bits(&da), bits(&db), "{case:?}");
        assert_eq!(a.stats.n_accepted, b.stats.n_accepted, "{case:?}");
    }
    let speeds = [8.0, 9.0, 11.0];
    let cases = [rwiv::ControlCase::None, rwiv::ControlCase::Passive];
    let (a, b) = (
        rwiv::sweep(&steady, &data, &speeds, &cases, &|_| {}).unwrap(),
        rwiv::sweep(&off, &data, &speeds, &cases, &|_| {}).unwrap(),
    );
    assert_eq!(a.len(), 6);
    for (x, y) in a.iter().zip(&b) {
        let (rx, ry) = (x.result.as_ref().unwrap(), y.result.as_ref().unwrap());
        for (u, v) in [
            (rx.peak_midspan_m, ry.peak_midspan_m),
            (rx.steady_midspan_m, ry.steady_midspan_m),
            (rx.rms_midspan_m, ry.rms_midspan_m),
            (rx.peak_force_n, ry.peak_force_n),
        ] {
            assert_eq!(u.to_bits(), v.to_bits(), "{} m/s", x.wind_speed);
        }
        assert!(rx.peak_midspan_m > 0.0);
    }
}

/// A seed fixes the response to the bit, in `simulate` and in a sweep over
/// realisations on one or two threads; another seed gives another response.
/// The statistics are the mean and sample standard deviation of the
/// realisations' figures (recomputed here, 1e-12).
#[test]
fn a_seed_fixes_the_response_and_the_statistics_are_over_the_seeds() {
    let p = windy_params(16, 30.0);
    let data = rwiv::AeroData::default();
    let m = rwiv::CableRivuletModel::assemble(&p, &data, 9.0).unwrap();
    let run = |seed| {
        let windy = m.clone().with_turbulence(seed).unwrap();
        rwiv::simulate(&windy, rwiv::ControlCase::None, rwiv::Record::Midspan).unwrap()
    };
    let bits = |s: &rwiv::Simulation| s.midspan.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
    let (a, b, c) = (run(5), run(5), run(6));
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(bits(&a), bits(&c));
    let points = [
        (9.0, rwiv::ControlCase::None),
        (9.0, rwiv::ControlCase::Passive),
    ];
    let seeds = [5, 6, 7];
    let stop = std::sync::atomic::AtomicBool::new(false);
    let sweep = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                rwiv::sweep_realisations(&p, &data, &points, &seeds, &|_| {}, &stop).unwrap()
            })
    };
    let (one, two) = (sweep(1), sweep(2));
    assert_eq!(one.len(), 6);
    for (x, y) in one.iter().zip(&two) {
        assert_eq!(x.seed, y.seed);
        let (sx, sy) = (x.result.as_ref().unwrap(), y.result.as_ref().unwrap());
        assert_eq!(sx.rms_midspan_m.to_bits(), sy.rms_midspan_m.to_bits());
    }
    // The none case's seed-5 realisation is `simulate`'s.
    assert_eq!(one[0].seed, Some(5));
    assert_eq!(
        one[0].result.as_ref().unwrap().peak_midspan_m.to_bits(),
        a.summary().peak_midspan_m.to_bits()
    );
    let stats = rwiv::realisation_stats(&one);
    assert_eq!(stats.len(), 2);
    for (s, group) in stats.iter().zip(one.chunks(3)) {
        let rms: Vec<f64> = group
            .iter()
            .map(|p| p.result.as_ref().unwrap().rms_midspan_m)
            .collect();
        let mean = rms.iter().sum::<f64>() / 3.0;
        let sd = (rms.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
        assert!(
            (s.rms_mean_m.unwrap() - mean).abs() < 1e-12
                && (s.rms_spread_m.unwrap() - sd).abs() < 1e-12
        );
        assert_eq!((s.seeds, s.ok, s.status.as_str()), (3, 3, "ok"));
        let above = group.iter().map(|p| p.above_fraction.unwrap()).sum::<f64>() / 3.0;
        assert!((s.above_mean.unwrap() - above).abs() < 1e-12);
        assert!(
            group
                .iter()
                .all(|p| (0.0..=1.0).contains(&p.above_fraction.unwrap()))
        );
    }
    // No realisations without turbulence.
    let mut calm = p.clone();
    calm.turbulence.intensity_u = 0.0;
    let e = rwiv::sweep_realisations(&calm, &data, &points, &seeds, &|_| {}, &stop).unwrap_err();
    assert!(e.to_string().contains("turbulence.intensity_u"), "{e}");
}

/// The rivulet's equilibrium speed is the cable-mean speed through the
/// first-order filter, in its periodic steady state (the recursion holds
/// across the period's end too, 1e-9); tau = 0 is the cable mean itself and
/// tau = inf the mean wind. A field whose equilibrium speed leaves the
/// rivulet table is refused with the speed.
#[test]
fn the_equilibrium_follows_the_filtered_cable_mean_speed() {
    let p = params(0.1);
    let x = line(20, 3.0);
    let tau = 6.4;
    let f = TurbulentField::generate(&p, &x, U0, 600.0, 9, tau).unwrap();
    let n = f.samples();
    let mean = |k: usize| f.speed_row(k).iter().sum::<f64>() / 20.0;
    let a = 1.0 - (-f.dt() / tau).exp();
    for k in [0, 1, 500, n - 2, n - 1] {
        let next = (k + 1) % n;
        let want = f.equilibrium_sample(k) + a * (mean(k) - f.equilibrium_sample(k));
        assert!(
            (f.equilibrium_sample(next) - want).abs() < 1e-9,
            "sample {k}"
        );
    }
    let now = TurbulentField::generate(&p, &x, U0, 600.0, 9, 0.0).unwrap();
    assert!((0..n).all(|k| (now.equilibrium_sample(k) - mean(k)).abs() < 1e-12));
    let never = TurbulentField::generate(&p, &x, U0, 600.0, 9, f64::INFINITY).unwrap();
    assert_eq!(never.equilibrium_range(), (U0, U0));
    // At 19.5 m/s the cable mean reaches past the table's 20 m/s.
    let mut q = windy_params(20, 600.0);
    q.turbulence.equilibrium_time_constant_s = Some(0.0);
    let m = rwiv::CableRivuletModel::assemble(&q, &rwiv::AeroData::default(), 19.5).unwrap();
    let e = m.with_turbulence(1).unwrap_err().to_string();
    assert!(
        e.contains("equilibrium speed") && e.contains("[0, 20]"),
        "{e}"
    );
}

/// `captured_variance` (the share of the target variance the generated
/// frequencies hold) is what the records realise: their variance over a
/// period, averaged over 10 points and 40 seeds, within 3 % of it (most of
/// `u`'s variance is in a few low bins, so it takes many seeds); at 600 s
/// it falls short of 1 (the spectrum below df/2), and the note says so below
/// 90 % (a 60 s run).
#[test]
fn the_captured_variance_is_what_the_records_hold() {
    let p = params(0.1);
    let x = line(10, 20.0);
    let mut realised = [0.0; 2];
    let mut captured = [0.0; 2];
    for seed in 0..40 {
        let f = TurbulentField::generate(&p, &x, U0, 600.0, seed, 6.4).unwrap();
        captured = f.captured_variance();
        for e in 0..10 {
            let (u, w) = f.series(e);
            for (c, (v, sigma)) in [(&u, 0.1 * U0), (&w, 0.05 * U0)].into_iter().enumerate() {
                let m = v.iter().sum::<f64>() / v.len() as f64;
                let var = v.iter().map(|y| (y - m).powi(2)).sum::<f64>() / v.len() as f64;
                realised[c] += var / (sigma * sigma) / (40.0 * 10.0);
            }
        }
    }
    for c in 0..2 {
        assert!(
            (realised[c] / captured[c] - 1.0).abs() < 0.03,
            "component {c}: {realised:?} vs {captured:?}"
        );
        assert!(captured[c] > 0.9 && captured[c] < 0.99, "{captured:?}");
    }
    let short = TurbulentField::generate(&p, &x, U0, 60.0, 1, 6.4).unwrap();
    assert!(short.captured_variance()[0] < 0.9);
    assert!(short.variance_note().unwrap().contains("target variance"));
    assert!(
        TurbulentField::generate(&p, &x, U0, 600.0, 1, 6.4)
            .unwrap()
            .variance_note()
            .is_none()
    );
}
