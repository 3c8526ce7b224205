//! Eigenvalues only of a real square matrix that is upper Hessenberg but for a
//! few entries: a Householder reduction that skips exact zeros, and the
//! Francis double-shift QR iteration.
//!
//! [`tune`](crate::tune)'s worst-case spectral abscissa takes the eigenvalues
//! of `A + B K C` for every plant of its set at every evaluation. A general
//! eigenvalue routine reduces each of those matrices to Hessenberg form first
//! (about `10/3 n^3` flops). Here the plant is reduced once, with its input
//! `b` on the first coordinate ([`reduce`] of `[[0, 0], [b, A]]`), so that
//! the closed loop `H + beta e1 f^T`, bordered by the controller's states, is
//! Hessenberg but for a band as wide as the controller's order. [`reduce`]
//! chases that band out in `O(n_k n^2)`, and [`eigenvalues`] runs the QR
//! iteration on the active window only (no Schur vectors, no full Schur form).
//!
//! The QR iteration is EISPACK's `hqr` (Martin, Peters and Wilkinson, *The QR
//! algorithm for real Hessenberg matrices*, Numer. Math. 14 (1970) 219-231;
//! Wilkinson and Reinsch, *Handbook for Automatic Computation II*, II/14), in
//! the form of Press et al., *Numerical Recipes*, 2nd ed., section 11.6: the
//! double implicit shift from the trailing 2 x 2 block, the exceptional
//! shifts of EISPACK after 10 and 20 iterations, 30 iterations at most per
//! eigenvalue, and the small-subdiagonal test `|h(l, l-1)| <= eps (|h(l-1,
//! l-1)| + |h(l, l)|)`.
//!
//! Matrices are dense, stored row by row (`a[i * n + j]`).

use num_complex::Complex64;

/// Householder similarity of `a` (`n x n`, row by row) to upper Hessenberg
/// form, `Q^T a Q`; `right` (`rows x n`, row by row) is multiplied by `Q`.
///
/// Each column's reflector spans its rows from the subdiagonal to the last
/// nonzero entry (exact zeros are structural and stay exact), so a matrix
/// that is Hessenberg but for a band of width `w` costs `O(w n^2)`; a dense
/// one costs the usual `10/3 n^3`. Below the subdiagonal the result is
/// exactly zero.
pub fn reduce(a: &mut [f64], n: usize, right: &mut [f64], rows: usize) {
    assert_eq!(a.len(), n * n, "reduce: a is not n x n");
    assert_eq!(right.len(), rows * n, "reduce: right is not rows x n");
    let mut v = vec![0.0; n];
    for j in 0..n.saturating_sub(2) {
        let Some(last) = (j + 2..n).rev().find(|&i| a[i * n + j] != 0.0) else {
            continue;
        };
        let len = last - j;
        let x = |k: usize| a[(j + 1 + k) * n + j];
        if (0..len).any(|k| !x(k).is_finite()) {
            // A non-finite entry: left for the QR iteration to refuse.
            continue;
        }
        // The reflector from x / max|x|: no underflow in v^T v.
        let scale: f64 = (0..len).map(|k| x(k).abs()).fold(0.0, f64::max);
        for (k, vk) in v.iter_mut().enumerate().take(len) {
            *vk = x(k) / scale;
        }
        let norm = v[..len].iter().map(|t| t * t).sum::<f64>().sqrt();
        let alpha = if v[0] > 0.0 { -norm } else { norm };
        v[0] -= alpha;
        let vv: f64 = v[..len].iter().map(|t| t * t).sum();
        let tau = 2.0 / vv;
        let alpha = alpha * scale;
        // From the left, rows j+1..=last, columns j+1..n (column j is set).
        for c in j + 1..n {
            let s: f64 = (0..len).map(|k| v[k] * a[(j + 1 + k) * n + c]).sum();
            let ts = tau * s;
            for k in 0..len {
                a[(j + 1 + k) * n + c] -= ts * v[k];
            }
        }
        a[(j + 1) * n + j] = alpha;
        for k in 1..len {
            a[(j + 1 + k) * n + j] = 0.0;
        }
        // From the right, columns j+1..=last, every row.
        let apply = |m: &mut [f64], r: usize| {
            let row = &mut m[r * n + j + 1..r * n + j + 1 + len];
            let s: f64 = row.iter().zip(&v[..len]).map(|(x, y)| x * y).sum();
            let ts = tau * s;
            for (x, y) in row.iter_mut().zip(&v[..len]) {
                *x -= ts * y;
            }
        };
        for r in 0..n {
            apply(a, r);
        }
        for r in 0..rows {
            apply(right, r);
        }
    }
}

/// The eigenvalues of the upper Hessenberg matrix `h` (`n x n`, row by
/// row; destroyed), by the Francis double-shift QR iteration (module docs).
/// Complex eigenvalues come in conjugate pairs, the one with the positive
/// imaginary part first. `None` when an eigenvalue does not converge in 30
/// iterations, or an entry or an eigenvalue is not finite.
pub fn eigenvalues(h: &mut [f64], n: usize) -> Option<Vec<Complex64>> {
    assert_eq!(h.len(), n * n, "eigenvalues: h is not n x n");
    if h.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let mut w = vec![Complex64::new(0.0, 0.0); n];
    if n == 0 {
        return Some(w);
    }
    // 1-based indices, as in the sources.
    let ix = |i: usize, j: usize| (i - 1) * n + (j - 1);
    let eps = f64::EPSILON;
    let mut anorm = 0.0;
    for i in 1..=n {
        for j in i.saturating_sub(1).max(1)..=n {
            anorm += h[ix(i, j)].abs();
        }
    }
    let mut nn = n;
    let mut t = 0.0;
    while nn >= 1 {
        let mut its = 0;
        loop {
            // The small subdiagonal that splits the active window off.
            let mut l = nn;
            while l >= 2 {
                let mut s = h[ix(l - 1, l - 1)].abs() + h[ix(l, l)].abs();
                if s == 0.0 {
                    s = anorm;
                }
                if h[ix(l, l - 1)].abs() <= eps * s {
                    h[ix(l, l - 1)] = 0.0;
                    break;
                }
                l -= 1;
            }
            let mut x = h[ix(nn, nn)];
            if l == nn {
                // One real root.
                w[nn - 1] = Complex64::new(x + t, 0.0);
                nn -= 1;
                break;
            }
            let mut y = h[ix(nn - 1, nn - 1)];
            let mut ww = h[ix(nn, nn - 1)] * h[ix(nn - 1, nn)];
            if l == nn - 1 {
                // Two roots, from the trailing 2 x 2 block.
                let p = 0.5 * (y - x);
                let q = p * p + ww;
                let z = q.abs().sqrt();
                x += t;
                if q >= 0.0 {
                    let z = p + z.copysign(p);
                    let first = x + z;
                    let second = if z == 0.0 { first } else { x - ww / z };
                    w[nn - 2] = Complex64::new(first, 0.0);
                    w[nn - 1] = Complex64::new(second, 0.0);
                } else {
                    w[nn - 2] = Complex64::new(x + p, z);
                    w[nn - 1] = Complex64::new(x + p, -z);
                }
                nn -= 2;
                break;
            }
            if its == 30 {
                return None;
            }
            if its == 10 || its == 20 {
                // EISPACK's exceptional shift.
                t += x;
                for i in 1..=nn {
                    h[ix(i, i)] -= x;
                }
                let s = h[ix(nn, nn - 1)].abs() + h[ix(nn - 1, nn - 2)].abs();
                x = 0.75 * s;
                y = x;
                ww = -0.4375 * s * s;
            }
            its += 1;
            // Two consecutive small subdiagonals: where the bulge starts.
            let (mut p, mut q, mut r): (f64, f64, f64);
            let mut m = nn - 2;
            loop {
                let z = h[ix(m, m)];
                let rr = x - z;
                let s = y - z;
                p = (rr * s - ww) / h[ix(m + 1, m)] + h[ix(m, m + 1)];
                q = h[ix(m + 1, m + 1)] - z - rr - s;
                r = h[ix(m + 2, m + 1)];
                let s = p.abs() + q.abs() + r.abs();
                p /= s;
                q /= s;
                r /= s;
                if m == l {
                    break;
                }
                let u = h[ix(m, m - 1)].abs() * (q.abs() + r.abs());
                let v = p.abs() * (h[ix(m - 1, m - 1)].abs() + z.abs() + h[ix(m + 1, m + 1)].abs());
                if u <= eps * v {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=nn {
                h[ix(i, i - 2)] = 0.0;
                if i != m + 2 {
                    h[ix(i, i - 3)] = 0.0;
                }
            }
            // The double QR step on rows and columns l..=nn, chasing the bulge.
            for k in m..nn {
                let mut xs = 0.0;
                if k != m {
                    p = h[ix(k, k - 1)];
                    q = h[ix(k + 1, k - 1)];
                    r = if k == nn - 1 {
                        0.0
                    } else {
                        h[ix(k + 2, k - 1)]
                    };
                    xs = p.abs() + q.abs() + r.abs();
                    if xs != 0.0 {
                        p /= xs;
                        q /= xs;
                        r /= xs;
                    }
                }
                let s = (p * p + q * q + r * r).sqrt().copysign(p);
                if s == 0.0 {
                    continue;
                }
                if k == m {
                    if l != m {
                        h[ix(k, k - 1)] = -h[ix(k, k - 1)];
                    }
                } else {
                    h[ix(k, k - 1)] = -s * xs;
                }
                p += s;
                let (xk, yk, zk) = (p / s, q / s, r / s);
                let (qk, rk) = (q / p, r / p);
                for j in k..=nn {
                    let mut pp = h[ix(k, j)] + qk * h[ix(k + 1, j)];
                    if k != nn - 1 {
                        pp += rk * h[ix(k + 2, j)];
                        h[ix(k + 2, j)] -= pp * zk;
                    }
                    h[ix(k + 1, j)] -= pp * yk;
                    h[ix(k, j)] -= pp * xk;
                }
                let mmin = nn.min(k + 3);
                for i in l..=mmin {
                    let mut pp = xk * h[ix(i, k)] + yk * h[ix(i, k + 1)];
                    if k != nn - 1 {
                        pp += zk * h[ix(i, k + 2)];
                        h[ix(i, k + 2)] -= pp * rk;
                    }
                    h[ix(i, k + 1)] -= pp * qk;
                    h[ix(i, k)] -= pp;
                }
            }
        }
    }
    w.iter()
        .all(|z| z.re.is_finite() && z.im.is_finite())
        .then_some(w)
}
