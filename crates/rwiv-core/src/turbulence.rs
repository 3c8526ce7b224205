//! Turbulent wind along the cable: a seeded, sampled field of the along-wind
//! component `u(x, t)` and the vertical component `w(x, t)` at every element
//! midpoint, which loads the model through the [`WindField`] door.
//!
//! # The target
//!
//! - **One-point spectra** (one-sided, `S(f)` in m^2/s^2/Hz, `n = f L / U`):
//!   - von Karman (ESDU 85020; Dyrbye and Hansen 1997, Sect. 2.4):
//!     `f S_u / sigma_u^2 = 4 n / (1 + 70.8 n^2)^(5/6)`,
//!     `f S_w / sigma_w^2 = 4 n (1 + 755.2 n^2) / (1 + 283.2 n^2)^(11/6)`;
//!   - Kaimal in the form of EN 1991-1-4 Annex B, for both components:
//!     `f S / sigma^2 = 6.8 n / (1 + 10.2 n)^(5/3)`.
//!
//!   Each integrates to `sigma^2` over `0 < f < inf` ([`spectrum`]).
//! - **Coherence** (Davenport 1961): the root-coherence of one component at
//!   two points `dx` apart, `|S_jk| / sqrt(S_j S_k) = exp(-C f dx / U)`, real
//!   (no phase), the components `u` and `w` independent of each other.
//!
//! # The method
//!
//! The spectral representation method (Shinozuka and Deodatis 1991; Deodatis
//! 1996), with the one-sided spectrum:
//! `x_j(t) = sum_l sqrt(2 S(f_l) df) sum_m H_jm(f_l) cos(2 pi f_l t + phi_ml)`,
//! `f_l = l df` (l = 1 .. M, `M df <= f_c`), `H(f) H(f)^T` the coherence
//! matrix, `phi_ml` independent and uniform on `[0, 2 pi)`.
//!
//! Points on one line with an exponential coherence have a Markov structure:
//! with `r_j = exp(-C f (x_j - x_{j-1}) / U)`, the Cholesky factor is
//! `H_jm = r_{m+1} ... r_j sqrt(1 - r_m^2)` (`sqrt(1 - r_0^2) = 1`), so the
//! phasor sum `Z_j = sum_m H_jm e^{i phi_ml}` obeys
//! `Z_j = r_j Z_{j-1} + sqrt(1 - r_j^2) e^{i phi_jl}`: the factor is applied
//! in O(N) per frequency instead of O(N^3) ([`markov_factor`] is the dense
//! factor, tested against a Cholesky decomposition). Each element's series
//! is then one inverse FFT (rustfft) of `sqrt(2 S df) Z_j / 2` and its
//! conjugate: `u` and `w` share it as the real and imaginary parts.
//!
//! The record has the period `1 / df` and `n = ceil(f_s / df)` samples; the
//! model reads it between samples with C1 cubic (Catmull-Rom) interpolation.
//! No frequency is at 0: over a whole period every element's mean of `u`
//! and `w` is 0 to round-off.
//!
//! **Random numbers.** Each (component, element) has its own SplitMix64
//! stream (Steele, Lea and Flood 2014), keyed by the seed and the stream's
//! index, and draws its M phases in frequency order: the field depends on
//! the seed only, not on threads or on the order of work.
//!
//! **The rivulet's equilibrium.** `theta0` follows the cable-mean speed
//! through a first-order low-pass filter of time constant `tau`
//! ([`crate::TurbulenceParams::equilibrium_time_constant_s`]), started in
//! its periodic steady state.

use std::f64::consts::PI;

use num_complex::Complex64;
use rustfft::FftPlanner;

use crate::aero::WindField;
use crate::error::{ModelError, Num};
use crate::params::{SpectrumKind, TurbulenceParams};

/// A component of the turbulence.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Component {
    /// Along the mean wind (horizontal).
    U,
    /// Vertical.
    W,
}

/// The one-sided one-point spectrum `S(f)` \[m^2/s^2/Hz\] of `component` with
/// standard deviation `sigma` \[m/s\], integral length scale `length` \[m\]
/// and mean speed `mean` \[m/s\], at frequency `f` \[Hz\] (> 0).
pub fn spectrum(
    kind: SpectrumKind,
    component: Component,
    f: f64,
    sigma: f64,
    length: f64,
    mean: f64,
) -> f64 {
    let n = f * length / mean;
    let reduced = match (kind, component) {
        (SpectrumKind::VonKarman, Component::U) => 4.0 * n / (1.0 + 70.8 * n * n).powf(5.0 / 6.0),
        (SpectrumKind::VonKarman, Component::W) => {
            4.0 * n * (1.0 + 755.2 * n * n) / (1.0 + 283.2 * n * n).powf(11.0 / 6.0)
        }
        (SpectrumKind::Kaimal, _) => 6.8 * n / (1.0 + 10.2 * n).powf(5.0 / 3.0),
    };
    sigma * sigma * reduced / f
}

/// Davenport's root-coherence `exp(-C f dx / U)` of two points `dx` \[m\]
/// apart at frequency `f` \[Hz\], decay coefficient `decay`, mean speed
/// `mean` \[m/s\].
pub fn davenport(decay: f64, f: f64, dx: f64, mean: f64) -> f64 {
    (-decay * f * dx.abs() / mean).exp()
}

/// The lower-triangular factor `H` (row-major, `n x n`) with `H H^T` the
/// Davenport coherence matrix of the points `x` (ascending) at frequency
/// `f`: the closed form the generator applies recursively (module doc).
pub fn markov_factor(decay: f64, f: f64, x: &[f64], mean: f64) -> Vec<f64> {
    let n = x.len();
    let mut h = vec![0.0; n * n];
    for j in 0..n {
        for m in 0..=j {
            let lead = if m == 0 {
                1.0
            } else {
                let r = davenport(decay, f, x[m] - x[m - 1], mean);
                (1.0 - r * r).sqrt()
            };
            h[j * n + m] = lead * davenport(decay, f, x[j] - x[m], mean);
        }
    }
    h
}

/// SplitMix64 (Steele, Lea and Flood 2014): a small, well-mixed generator
/// whose stream is fixed by its 64-bit state.
#[derive(Debug, Clone)]
pub struct SplitMix64(u64);

impl SplitMix64 {
    const GOLDEN: u64 = 0x9e37_79b9_7f4a_7c15;

    /// The stream `index` of `seed`.
    pub fn stream(seed: u64, index: u64) -> Self {
        let mut key = SplitMix64(index.wrapping_mul(Self::GOLDEN) ^ 0x5851_f42d_4c95_7f2d);
        SplitMix64(seed ^ key.next())
    }

    /// The next 64 random bits.
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(Self::GOLDEN);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform on `[0, 1)`, 53 bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
}

/// A generated turbulent field along the cable: `U0 + u` and `w` at every
/// element midpoint, `samples` per period `1 / df`, and the speed the
/// rivulet's equilibrium follows. Periodic in time; read between samples
/// with C1 cubic interpolation.
#[derive(Clone)]
pub struct TurbulentField {
    mean_speed: f64,
    elements: usize,
    samples: usize,
    dt: f64,
    /// `U0 + u`, `[sample][element]`.
    speed: Vec<f64>,
    /// `w`, `[sample][element]`.
    vertical: Vec<f64>,
    /// The low-pass-filtered cable-mean speed, one per sample.
    equilibrium: Vec<f64>,
    /// [`TurbulentField::captured_variance`].
    captured: [f64; 2],
}

impl std::fmt::Debug for TurbulentField {
    /// The shape, not the samples (a field holds millions of numbers).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("TurbulentField")
            .field("mean_speed", &self.mean_speed)
            .field("elements", &self.elements)
            .field("samples", &self.samples)
            .field("dt", &self.dt)
            .finish_non_exhaustive()
    }
}

impl TurbulentField {
    /// Generates the field of `params` for the element midpoints `x` \[m\]
    /// (ascending), mean speed `mean_speed` \[m/s\] and run length
    /// `duration` \[s\], with the seed `seed` (the `params.seed` is not
    /// read: a sweep gives each realisation its own). `tau` \[s\] is the
    /// equilibrium's time constant (`inf`: the mean).
    ///
    /// # Errors
    /// [`ModelError::WindReversed`] if `U0 + u` reaches 0 somewhere (the
    /// quasi-steady load needs a wind from one side).
    pub fn generate(
        params: &TurbulenceParams,
        x: &[f64],
        mean_speed: f64,
        duration: f64,
        seed: u64,
        tau: f64,
    ) -> Result<Self, ModelError> {
        let elements = x.len();
        let df = params.frequency_resolution(duration);
        let period = 1.0 / df;
        let freqs = ((params.cutoff_hz / df) * (1.0 + 1e-12)).floor() as usize;
        let samples = ((params.sample_rate_hz * period) * (1.0 - 1e-12))
            .ceil()
            .max((2 * freqs + 2) as f64) as usize;
        let dt = period / samples as f64;
        let comps = [
            (
                Component::U,
                params.intensity_u * mean_speed,
                params.length_scale_u_m,
                params.coherence_decay_u,
            ),
            (
                Component::W,
                params.intensity_w() * mean_speed,
                params.length_scale_w_m,
                params.coherence_decay_w,
            ),
        ];
        // sqrt(2 S df) / 2 per component and frequency (the 1/2 of the
        // Hermitian pair).
        let half_amp: Vec<Vec<f64>> = comps
            .iter()
            .map(|&(c, sigma, len, _)| {
                (1..=freqs)
                    .map(|l| {
                        let f = l as f64 * df;
                        let s = if sigma > 0.0 {
                            spectrum(params.spectrum, c, f, sigma, len, mean_speed)
                        } else {
                            0.0
                        };
                        0.5 * (2.0 * s * df).sqrt()
                    })
                    .collect()
            })
            .collect();
        let mut z = vec![vec![Complex64::new(0.0, 0.0); freqs]; 2];
        let mut buf = vec![Complex64::new(0.0, 0.0); samples];
        let fft = FftPlanner::<f64>::new().plan_fft_inverse(samples);
        let mut scratch = vec![Complex64::new(0.0, 0.0); fft.get_inplace_scratch_len()];
        let mut speed = vec![0.0; samples * elements];
        let mut vertical = vec![0.0; samples * elements];
        for j in 0..elements {
            for (ci, &(_, _, _, decay)) in comps.iter().enumerate() {
                let mut rng = SplitMix64::stream(seed, (ci * elements + j) as u64);
                let dx = if j == 0 {
                    f64::INFINITY
                } else {
                    x[j] - x[j - 1]
                };
                for (l, zl) in z[ci].iter_mut().enumerate() {
                    let phase = Complex64::from_polar(1.0, 2.0 * PI * rng.uniform());
                    *zl = if j == 0 {
                        phase
                    } else {
                        let r = davenport(decay, (l + 1) as f64 * df, dx, mean_speed);
                        r * *zl + (1.0 - r * r).sqrt() * phase
                    };
                }
            }
            buf.fill(Complex64::new(0.0, 0.0));
            for l in 0..freqs {
                let a = half_amp[0][l] * z[0][l];
                let b = half_amp[1][l] * z[1][l];
                let i = Complex64::new(0.0, 1.0);
                buf[l + 1] += a + i * b;
                buf[samples - l - 1] += a.conj() + i * b.conj();
            }
            fft.process_with_scratch(&mut buf, &mut scratch);
            for (k, v) in buf.iter().enumerate() {
                speed[k * elements + j] = mean_speed + v.re;
                vertical[k * elements + j] = v.im;
            }
        }
        if let Some((i, &s)) = speed
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .filter(|(_, s)| **s <= 0.0)
        {
            return Err(ModelError::WindReversed {
                speed: s,
                element: i % elements + 1,
                time: (i / elements) as f64 * dt,
            });
        }
        let equilibrium = filtered_mean(&speed, elements, dt, tau, mean_speed);
        let captured = [0, 1].map(|c| {
            let sigma = comps[c].1;
            if sigma > 0.0 {
                half_amp[c].iter().map(|a| 2.0 * a * a).sum::<f64>() / (sigma * sigma)
            } else {
                1.0
            }
        });
        Ok(TurbulentField {
            captured,
            mean_speed,
            elements,
            samples,
            dt,
            speed,
            vertical,
            equilibrium,
        })
    }

    /// `U0` \[m/s\].
    pub fn mean_speed(&self) -> f64 {
        self.mean_speed
    }

    /// The number of elements.
    pub fn elements(&self) -> usize {
        self.elements
    }

    /// The samples in one period.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The sample interval \[s\].
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// `U0 + u` \[m/s\] of sample `k` at every element.
    pub fn speed_row(&self, k: usize) -> &[f64] {
        &self.speed[k * self.elements..(k + 1) * self.elements]
    }

    /// `w` \[m/s\] of sample `k` at every element.
    pub fn vertical_row(&self, k: usize) -> &[f64] {
        &self.vertical[k * self.elements..(k + 1) * self.elements]
    }

    /// The sampled series of element `e`: `(U0 + u, w)`, one per sample.
    pub fn series(&self, e: usize) -> (Vec<f64>, Vec<f64>) {
        let pick = |v: &[f64]| v.iter().skip(e).step_by(self.elements).copied().collect();
        (pick(&self.speed), pick(&self.vertical))
    }

    /// The fraction of the target variance `sigma^2` of `u` and of `w` that
    /// the generated frequencies hold, `sum_l S(f_l) df / sigma^2` (the rest
    /// lies below `df / 2` and above the cut-off); 1 for a zero intensity.
    pub fn captured_variance(&self) -> [f64; 2] {
        self.captured
    }

    /// A warning when a component holds less than 90 % of its target
    /// variance (a run too short for the length scale, or a low cut-off);
    /// `None` otherwise.
    pub fn variance_note(&self) -> Option<String> {
        let [u, w] = self.captured;
        (u < 0.9 || w < 0.9).then(|| {
            format!(
                "the turbulent field holds {:.0} % of the target variance of u and {:.0} % of w's (the rest lies below df/2 = 1/(2 T) and above the cut-off): the realised intensities are {:.0} % and {:.0} % of those asked for; a longer run (or a smaller turbulence.frequency_resolution_hz) holds more",
                100.0 * u,
                100.0 * w,
                100.0 * u.sqrt(),
                100.0 * w.sqrt()
            )
        })
    }

    /// The equilibrium speed of sample `k` \[m/s\].
    pub fn equilibrium_sample(&self, k: usize) -> f64 {
        self.equilibrium[k]
    }

    /// The smallest and largest equilibrium speed \[m/s\].
    pub fn equilibrium_range(&self) -> (f64, f64) {
        self.equilibrium
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }

    /// The standard deviation \[m/s\] over the period of `u` and of `w`,
    /// averaged over the elements: what the record realises (against the
    /// targets `I_u U0`, `I_w U0` and their captured share).
    pub fn realised_std(&self) -> [f64; 2] {
        let ne = self.elements as f64;
        let sd = |x: &[f64]| {
            let m = x.iter().sum::<f64>() / x.len() as f64;
            (x.iter().map(|v| (v - m).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
        };
        (0..self.elements).fold([0.0, 0.0], |[su, sw], e| {
            let (u, w) = self.series(e);
            [su + sd(&u) / ne, sw + sd(&w) / ne]
        })
    }

    /// The sample at or before time `t` (periodic: in `[0, samples)`) and
    /// the fraction of the interval to the next one.
    #[inline]
    fn locate(&self, t: f64) -> (i64, f64) {
        let s = t / self.dt;
        let k = s.floor();
        ((k as i64).rem_euclid(self.samples as i64), s - k)
    }

    /// The four sample indices and Catmull-Rom weights around time `t`.
    #[inline]
    fn stencil(&self, t: f64) -> ([usize; 4], [f64; 4]) {
        let (k, f) = self.locate(t);
        let n = self.samples as i64;
        let at = |d: i64| (k + d).rem_euclid(n) as usize;
        let (f2, f3) = (f * f, f * f * f);
        (
            [at(-1), at(0), at(1), at(2)],
            [
                0.5 * (-f3 + 2.0 * f2 - f),
                0.5 * (3.0 * f3 - 5.0 * f2 + 2.0),
                0.5 * (-3.0 * f3 + 4.0 * f2 + f),
                0.5 * (f3 - f2),
            ],
        )
    }

    /// Every element's Catmull-Rom blend of the rows `k` of `data` with the
    /// weights `w`, into `out`: the sample rows are contiguous, so this loop
    /// vectorises.
    #[inline]
    fn blend(&self, data: &[f64], k: &[usize; 4], w: &[f64; 4], out: &mut [f64]) {
        let ne = self.elements;
        let row = |i: usize| &data[k[i] * ne..(k[i] + 1) * ne];
        let (r0, r1, r2, r3) = (row(0), row(1), row(2), row(3));
        for e in 0..ne {
            out[e] = w[0] * r0[e] + w[1] * r1[e] + w[2] * r2[e] + w[3] * r3[e];
        }
    }

    #[inline]
    fn interpolate(&self, data: &[f64], t: f64, e: usize) -> f64 {
        let (k, w) = self.stencil(t);
        let ne = self.elements;
        (0..4).map(|i| w[i] * data[k[i] * ne + e]).sum()
    }
}

/// The cable-mean of `speed` (`[sample][element]`) low-pass filtered with
/// time constant `tau` (exact for a signal held over each sample), in its
/// periodic steady state: one period run to warm up, the second kept.
fn filtered_mean(speed: &[f64], elements: usize, dt: f64, tau: f64, mean: f64) -> Vec<f64> {
    let means: Vec<f64> = speed
        .chunks_exact(elements)
        .map(|row| row.iter().sum::<f64>() / elements as f64)
        .collect();
    if tau.is_infinite() {
        return vec![mean; means.len()];
    }
    if tau == 0.0 {
        return means;
    }
    let a = -(-dt / tau).exp_m1();
    // The periodic steady state: from 0, one period ends at `c`; from `y0`
    // it ends at `(1 - a)^n y0 + c`, which is `y0` for `y0 = c / (1 -
    // (1 - a)^n)`.
    let mut c = 0.0;
    for &m in &means {
        c += a * (m - c);
    }
    let decay = (1.0 - a).powi(means.len() as i32);
    let mut y = if decay < 1.0 { c / (1.0 - decay) } else { mean };
    means
        .iter()
        .map(|&m| {
            let out = y;
            y += a * (m - y);
            out
        })
        .collect()
}

impl WindField for TurbulentField {
    fn note(&self) -> Option<String> {
        self.variance_note()
    }

    fn speed(&self, t: f64, element: usize) -> f64 {
        self.interpolate(&self.speed, t, element)
    }

    fn vertical(&self, t: f64, element: usize) -> f64 {
        self.interpolate(&self.vertical, t, element)
    }

    fn equilibrium_speed(&self, t: f64) -> f64 {
        let (k, f) = self.locate(t);
        let next = (k + 1).rem_euclid(self.samples as i64) as usize;
        let k = k as usize;
        (1.0 - f) * self.equilibrium[k] + f * self.equilibrium[next]
    }

    fn sample(&self, t: f64, speed: &mut [f64], vertical: &mut [f64]) {
        let (k, w) = self.stencil(t);
        self.blend(&self.speed, &k, &w, speed);
        self.blend(&self.vertical, &k, &w, vertical);
    }
}

/// The warning of a linear tool (poles, stability, the damper curve, a
/// design) given a turbulent wind: they linearise at the mean `U0`, where
/// turbulence has no part. `None` when turbulence is off.
pub fn linear_tools_note(params: &crate::params::TurbulenceParams) -> Option<String> {
    params.is_on().then(|| {
        format!(
            "turbulence.intensity_u = {} is not used here: the linear tools linearise at the mean wind U0 (simulate and sweep run the turbulent wind)",
            Num(params.intensity_u)
        )
    })
}
