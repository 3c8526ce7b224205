//! Unit tests of `rwiv_core::hessenberg`: the banded Householder reduction
//! and the eigenvalues-only QR iteration, against faer and known spectra.

use crate::common::same_spectrum;
use rwiv::faer::Mat;
use rwiv::hessenberg::{eigenvalues, reduce};
use rwiv::modal::Complex64;
use rwiv::turbulence::SplitMix64;

/// A deterministic stream in [-1, 1) (the turbulence module's SplitMix64).
fn stream(seed: u64) -> impl FnMut() -> f64 {
    let mut r = SplitMix64::stream(seed, 0);
    move || 2.0 * r.uniform() - 1.0
}

/// faer's eigenvalues of `a` (row by row).
fn reference(a: &[f64], n: usize) -> Vec<Complex64> {
    Mat::<f64>::from_fn(n, n, |i, j| a[i * n + j])
        .eigenvalues()
        .unwrap()
}

#[test]
fn dense_matrices_match_faer() {
    let mut rand = stream(7);
    for n in [1, 2, 3, 4, 5, 8, 13, 30, 54, 80] {
        let a: Vec<f64> = (0..n * n).map(|_| rand()).collect();
        let want = reference(&a, n);
        let mut h = a.clone();
        reduce(&mut h, n, &mut [], 0);
        for i in 0..n {
            for j in 0..i.saturating_sub(1) {
                assert_eq!(h[i * n + j], 0.0, "({i}, {j}) below the subdiagonal");
            }
        }
        let got = eigenvalues(&mut h, n).unwrap();
        // |A| ~ sqrt(n / 3): round-off of a backward-stable method.
        same_spectrum(&got, &want, 1e-11 * (n as f64).max(1.0));
    }
}

#[test]
fn reduction_carries_the_right_factor() {
    // [[0, 0], [b, A]] reduced: b goes to beta e1, and C to C Q, so that
    // the closed loop A + b k C has the same eigenvalues as H + beta e1 k C Q.
    let mut rand = stream(11);
    let (n, p) = (20, 3);
    let a: Vec<f64> = (0..n * n).map(|_| rand()).collect();
    let b: Vec<f64> = (0..n).map(|_| rand()).collect();
    let c: Vec<f64> = (0..p * n).map(|_| rand()).collect();
    let k: Vec<f64> = (0..p).map(|_| rand()).collect();
    let m = n + 1;
    let mut aug = vec![0.0; m * m];
    for i in 0..n {
        aug[(i + 1) * m] = b[i];
        for j in 0..n {
            aug[(i + 1) * m + j + 1] = a[i * n + j];
        }
    }
    let mut cr = vec![0.0; p * m];
    for s in 0..p {
        for j in 0..n {
            cr[s * m + j + 1] = c[s * n + j];
        }
    }
    reduce(&mut aug, m, &mut cr, p);
    assert!((2..m).all(|i| aug[i * m] == 0.0));
    let beta = aug[m];
    let bnorm = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    assert!((beta.abs() - bnorm).abs() <= 1e-14 * bnorm);
    let kc = |j: usize| (0..p).map(|s| k[s] * cr[s * m + j + 1]).sum::<f64>();
    let mut closed: Vec<f64> = (0..n * n)
        .map(|ij| {
            aug[(ij / n + 1) * m + ij % n + 1] + if ij / n == 0 { beta * kc(ij % n) } else { 0.0 }
        })
        .collect();
    let direct: Vec<f64> = (0..n * n)
        .map(|ij| {
            let (i, j) = (ij / n, ij % n);
            a[ij] + b[i] * (0..p).map(|s| k[s] * c[s * n + j]).sum::<f64>()
        })
        .collect();
    let want = reference(&direct, n);
    let got = eigenvalues(&mut closed, n).unwrap();
    same_spectrum(&got, &want, 1e-10);
}

#[test]
fn banded_matrices_and_known_spectra() {
    // Hessenberg with a dense leading 4 x 4 block: the band is chased out.
    let mut rand = stream(3);
    let n = 40;
    let mut a = vec![0.0; n * n];
    for i in 0..n {
        for j in 0..n {
            if i <= j + 1 || (i < 4 && j < 4) {
                a[i * n + j] = rand();
            }
        }
    }
    let want = reference(&a, n);
    let mut h = a.clone();
    reduce(&mut h, n, &mut [], 0);
    same_spectrum(&eigenvalues(&mut h, n).unwrap(), &want, 1e-10);
    // Block diagonal: +-1 i, 2, -3 and 0.5 +- 4 i, exactly split.
    let blocks = [
        [0.0, 1.0, -1.0, 0.0],
        [2.0, 0.0, 0.0, -3.0],
        [0.5, 4.0, -4.0, 0.5],
    ];
    let n = 6;
    let mut h = vec![0.0; n * n];
    for (b, blk) in blocks.iter().enumerate() {
        let o = 2 * b;
        h[o * n + o] = blk[0];
        h[o * n + o + 1] = blk[1];
        h[(o + 1) * n + o] = blk[2];
        h[(o + 1) * n + o + 1] = blk[3];
    }
    let want = [
        Complex64::new(0.0, 1.0),
        Complex64::new(0.0, -1.0),
        Complex64::new(2.0, 0.0),
        Complex64::new(-3.0, 0.0),
        Complex64::new(0.5, 4.0),
        Complex64::new(0.5, -4.0),
    ];
    same_spectrum(&eigenvalues(&mut h, n).unwrap(), &want, 1e-14);
    // Two real roots from one 2 x 2 block: (5 +- sqrt(33)) / 2.
    let r = 33f64.sqrt();
    let want = [
        Complex64::new((5.0 + r) / 2.0, 0.0),
        Complex64::new((5.0 - r) / 2.0, 0.0),
    ];
    same_spectrum(
        &eigenvalues(&mut [1.0, 2.0, 3.0, 4.0], 2).unwrap(),
        &want,
        1e-14,
    );
    // The cyclic shift of 3: the cube roots of unity, on which the plain
    // Francis shift stalls (the exceptional shifts end it).
    let mut cyc = vec![0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0];
    let s3 = 3f64.sqrt() / 2.0;
    let want = [
        Complex64::new(1.0, 0.0),
        Complex64::new(-0.5, s3),
        Complex64::new(-0.5, -s3),
    ];
    same_spectrum(&eigenvalues(&mut cyc, 3).unwrap(), &want, 1e-13);
    // Not finite: refused, not looped on.
    let mut bad = vec![1.0, f64::NAN, 0.5, 2.0];
    assert!(eigenvalues(&mut bad, 2).is_none());
    assert_eq!(eigenvalues(&mut [], 0).unwrap().len(), 0);
}
