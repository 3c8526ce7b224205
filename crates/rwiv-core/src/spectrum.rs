//! The eigenvalues of the linear model (Eq. 11) of a cable on the uniform
//! mesh, with at most one dashpot, mode by mode instead of through the dense
//! `4N - 2` state matrix.
//!
//! On `N` equal elements, with one load and one rivulet for every element
//! (the steady, uniform wind of the linear model), the discrete sines
//! diagonalise the tridiagonal Toeplitz `M0`, `K0` and `C0`: the nodal sine
//! `phi_k(i) = sin(k pi i / N)` (`k = 1..N-1`) is averaged by the element
//! means onto the midpoint sine `psi_k(e) = sin(k pi (e - 1/2) / N)` times
//! `cos(k pi / 2N)`, and the consistent loads map `psi_k` back onto `phi_k`.
//! So `R^T (lambda^2 M + lambda C + K) R`, with `R = diag(Phi, Psi)`, is a
//! set of 2 x 2 blocks, cable mode `k` with rivulet pattern `k`, and the
//! alternating rivulet pattern `psi_N`, which no cable mode drives, alone
//! ([`ModalBlocks::of`] checks that structure entry by entry and declines
//! where it does not hold). Their roots are the bare cable's eigenvalues.
//!
//! A dashpot `c w w^T` at one point adds `lambda c p p^T` with `p = Phi^T w`
//! to the cable rows, a rank-one coupling of every block. Then
//! `det = prod_k det Q_k(lambda) * F(lambda)`, with the secular function
//! `F = 1 + c lambda sum_k p_k^2 [Q_k^-1]_11`, and its `4 (N-1)` roots are
//! found together by the Aberth-Ehrlich iteration (O. Aberth, *Iteration
//! methods for finding all zeros of a polynomial simultaneously*, Math.
//! Comp. 27 (1973) 339-344; L. W. Ehrlich, Comm. ACM 10 (1967) 107-108), in
//! its Gauss-Seidel form, from the bare roots, with `det'/det` evaluated
//! block by block: `O(N^2)` a sweep. (The projection onto the sines is six
//! dense products, `O(N^3)` but a small part of a dense eigenvalue routine's
//! cost: 0.7 ms against 8.4 ms at N = 50, `benches/README.md`.)
//!
//! The roots are certified, not only converged. `g` is a polynomial of
//! degree `n = 4 m` in `lambda` (`m` the coupled blocks), and the disc of
//! radius `n |g / g'|` about any point holds one of its roots (the Newton
//! inclusion disc); when the `n` discs about the `n` iterates are pairwise
//! disjoint, each holds exactly one root, so no root is missing or counted
//! twice, and each iterate is within its radius of its root. Two identities
//! of the roots are checked besides (their sum against the trace, and
//! `sum 1 / z_i` against `-g'(0) / g(0)`). A root that does not converge,
//! discs that overlap or a failed identity decline ([`Declined`]): the
//! caller then takes the dense route.

use faer::Mat;
use num_complex::Complex64;

use crate::cable::Dashpot;
use crate::hessenberg;
use crate::linearize::second_order;
use crate::system::CableRivuletModel;

/// A block whose `|p_k|` is at most this fraction of the largest `|p_k|`
/// is left uncoupled: a mode with a node at the dashpot.
const UNCOUPLED: f64 = 1e-12;

/// Relative size of an entry off the block pattern that still counts as zero.
const OFF_PATTERN: f64 = 1e-11;

/// The golden angle \[rad\]: the starts' offsets turn by it, root by root,
/// so that no two starts coincide.
const GOLDEN_ANGLE: f64 = 2.399_963_229_728_653;

/// The starts' offset from the bare roots, relative to each root.
const START_OFFSET: f64 = 1e-7;

/// Largest number of Aberth-Ehrlich sweeps.
const MAX_SWEEPS: usize = 200;

/// A root has converged when its Newton and Aberth steps are both at most
/// this, relative to the root.
const STEP_TOLERANCE: f64 = 4.0 * f64::EPSILON;

/// Tolerance of the two root identities, relative to their terms' sizes.
const IDENTITY_TOLERANCE: f64 = 1e-9;

/// Why the mode-by-mode route declined; the caller takes the dense one.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Declined {
    /// The mesh is graded (a port inside an element), so the sines do not
    /// decouple it.
    GradedMesh,
    /// An entry off the 2 x 2 pattern, or a singular or non-finite block.
    NotBlockDiagonal,
    /// A device other than one dashpot (feedback, springs, several ports).
    NotOneDashpot,
    /// A root of the coupled blocks did not converge.
    NoConvergence,
    /// The roots' inclusion discs overlap or an identity fails.
    NotCertified,
}

/// One cable mode with its rivulet pattern: `M`, `C`, `K` (2 x 2, row by
/// row: cable, rivulet).
#[derive(Debug, Clone, Copy)]
struct Block {
    m: [f64; 4],
    c: [f64; 4],
    k: [f64; 4],
}

impl Block {
    /// `Q(lambda) = lambda^2 M + lambda C + K` and its derivative, entry by entry.
    fn q(&self, l: Complex64) -> ([Complex64; 4], [Complex64; 4]) {
        let mut q = [Complex64::new(0.0, 0.0); 4];
        let mut dq = q;
        for i in 0..4 {
            q[i] = (l * self.m[i] + self.c[i]) * l + self.k[i];
            dq[i] = l * (2.0 * self.m[i]) + self.c[i];
        }
        (q, dq)
    }

    /// `det Q`, `det Q'`, `Q_22`, `Q_22'` at `l`.
    fn det(&self, l: Complex64) -> (Complex64, Complex64, Complex64, Complex64) {
        let (q, d) = self.q(l);
        let det = q[0] * q[3] - q[1] * q[2];
        let ddet = d[0] * q[3] + q[0] * d[3] - d[1] * q[2] - q[1] * d[2];
        (det, ddet, q[3], d[3])
    }

    /// The four roots of `det Q`: the eigenvalues of its state matrix.
    fn roots(&self) -> Option<Vec<Complex64>> {
        // M^-1 of [[m0, m1], [m2, m3]].
        let [m0, m1, m2, m3] = self.m;
        let dm = m0 * m3 - m1 * m2;
        if dm == 0.0 || dm.is_nan() {
            return None;
        }
        let inv = [m3 / dm, -m1 / dm, -m2 / dm, m0 / dm];
        let mul = |x: &[f64; 4]| {
            [
                inv[0] * x[0] + inv[1] * x[2],
                inv[0] * x[1] + inv[1] * x[3],
                inv[2] * x[0] + inv[3] * x[2],
                inv[2] * x[1] + inv[3] * x[3],
            ]
        };
        let (mk, mc) = (mul(&self.k), mul(&self.c));
        #[rustfmt::skip]
        let mut a = [
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -mk[0], -mk[1], -mc[0], -mc[1],
            -mk[2], -mk[3], -mc[2], -mc[3],
        ];
        hessenberg::reduce(&mut a, 4, &mut [], 0);
        hessenberg::eigenvalues(&mut a, 4)
    }

    /// The sum of the roots of `det Q` (`-E / D` of `det Q = D l^4 + E l^3 + ...`)
    /// and `D`.
    fn root_sum(&self) -> (f64, f64) {
        let (m, c) = (&self.m, &self.c);
        let d = m[0] * m[3] - m[1] * m[2];
        let e = m[0] * c[3] + c[0] * m[3] - m[1] * c[2] - c[1] * m[2];
        (-e / d, d)
    }
}

/// The linear model of a uniform cable in its discrete-sine coordinates.
#[derive(Debug, Clone)]
pub struct ModalBlocks {
    /// Cable mode `k` (index `k - 1`) with rivulet pattern `k`.
    blocks: Vec<Block>,
    /// The alternating rivulet pattern's `m`, `c`, `k`.
    alternating: [f64; 3],
    /// `Phi` (N-1 square, row by row): `phi_k(i)` at row `i - 1`, column `k - 1`.
    phi: Vec<f64>,
}

impl ModalBlocks {
    /// The blocks of `model`'s Eq. 10 `M`, `C`, `K` at its rivulet sigma
    /// (the cable's `N - 1` nodal degrees of freedom first, then the `N`
    /// rivulet angles).
    ///
    /// # Errors
    /// [`Declined::GradedMesh`] or [`Declined::NotBlockDiagonal`] where they
    /// do not decouple.
    ///
    /// # Example
    /// ```
    /// use rwiv_core::spectrum::ModalBlocks;
    /// use rwiv_core::{AeroData, CableRivuletModel, Params};
    /// let mut p = Params::default();
    /// p.cable.elements = 10;
    /// p.damper.position_m = p.cable.length / 10.0; // on a node: a uniform mesh
    /// let model = CableRivuletModel::assemble(&p, &AeroData::default(), 9.0).unwrap();
    /// let roots = ModalBlocks::of(&model).unwrap().eigenvalues(None).unwrap();
    /// assert_eq!(roots.len(), 4 * 10 - 2);
    /// ```
    pub fn of(model: &CableRivuletModel) -> Result<ModalBlocks, Declined> {
        if !model.cable().mesh.is_uniform() {
            return Err(Declined::GradedMesh);
        }
        let (m, c, k) = second_order(model);
        let n = model.cable().mesh.elements();
        let (nu, nw) = (n - 1, 2 * n - 1);
        if m.nrows() != nw {
            return Err(Declined::NotBlockDiagonal);
        }
        let phi: Vec<f64> = (0..nu * nu)
            .map(|x| sine_of_pi((x % nu + 1) * (x / nu + 1), n))
            .collect();
        // psi_k(e) = sin(k pi (2e + 1) / 2N), e = 0..N-1.
        let r = Mat::<f64>::from_fn(nw, nw, |i, j| match (i < nu, j < nu) {
            (true, true) => phi[i * nu + j],
            (false, false) => sine_of_pi((j - nu + 1) * (2 * (i - nu) + 1), 2 * n),
            _ => 0.0,
        });
        let rt = r.transpose();
        let [mt, ct, kt] = [&m, &c, &k].map(|x| rt * x * &r);
        check_pattern(&[&mt, &ct, &kt], nu)?;
        let entry = |t: &Mat<f64>, i: usize| {
            [
                t[(i, i)],
                t[(i, nu + i)],
                t[(nu + i, i)],
                t[(nu + i, nu + i)],
            ]
        };
        let blocks = (0..nu)
            .map(|i| Block {
                m: entry(&mt, i),
                c: entry(&ct, i),
                k: entry(&kt, i),
            })
            .collect();
        let last = nw - 1;
        Ok(ModalBlocks {
            blocks,
            alternating: [mt[(last, last)], ct[(last, last)], kt[(last, last)]],
            phi,
        })
    }

    /// Every eigenvalue of the model with `dashpot` (if any) in `C`: `4N - 2`
    /// of them, in no particular order.
    ///
    /// # Errors
    /// A singular block ([`Declined::NotBlockDiagonal`]), a root that does
    /// not converge or roots that are not certified (module docs).
    pub fn eigenvalues(&self, dashpot: Option<&Dashpot>) -> Result<Vec<Complex64>, Declined> {
        let nu = self.blocks.len();
        let mut out = Vec::with_capacity(4 * nu + 2);
        let [m, c, k] = self.alternating;
        out.extend(quadratic_roots(m, c, k).ok_or(Declined::NotBlockDiagonal)?);
        // p = Phi^T w; the blocks it reaches and their weights c p_k^2.
        let mut weight = vec![0.0; nu];
        if let Some(d) = dashpot.filter(|d| d.coefficient != 0.0) {
            for (node, w) in d.point.weights() {
                let i = node.index();
                if i >= nu {
                    return Err(Declined::NotOneDashpot);
                }
                for (kk, p) in weight.iter_mut().enumerate() {
                    *p += w * self.phi[i * nu + kk];
                }
            }
            let reach = weight.iter().fold(0.0_f64, |a, p| a.max(p.abs()));
            for p in &mut weight {
                *p = if p.abs() <= UNCOUPLED * reach {
                    0.0
                } else {
                    d.coefficient * *p * *p
                };
            }
        }
        let mut coupled = Vec::new();
        for (b, &s) in self.blocks.iter().zip(&weight) {
            let roots = b.roots().ok_or(Declined::NotBlockDiagonal)?;
            if s == 0.0 {
                out.extend(roots);
            } else {
                coupled.push((b, s, roots));
            }
        }
        if !coupled.is_empty() {
            out.extend(secular_roots(&coupled)?);
        }
        if out.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
            Ok(out)
        } else {
            Err(Declined::NoConvergence)
        }
    }
}

/// `sin(pi num / den)`, `num` reduced modulo `2 den` first (so that the
/// sine at a node of a mode is as small as the sine of a multiple of pi can
/// be, whatever `N`).
fn sine_of_pi(num: usize, den: usize) -> f64 {
    ((num % (2 * den)) as f64 * std::f64::consts::PI / den as f64).sin()
}

/// That the projected `M`, `C`, `K` (`2 nu + 1` square) are finite and
/// zero off the pattern `(i, i)`, `(i, nu + i)`, `(nu + i, i)`,
/// `(nu + i, nu + i)`, row by row relative to the row's largest entry.
fn check_pattern(projected: &[&Mat<f64>], nu: usize) -> Result<(), Declined> {
    let nw = 2 * nu + 1;
    let partner = |i: usize| {
        if i < nu {
            Some(nu + i)
        } else if i < 2 * nu {
            Some(i - nu)
        } else {
            None
        }
    };
    for t in projected {
        if !t.as_ref().is_all_finite() {
            return Err(Declined::NotBlockDiagonal);
        }
        for i in 0..nw {
            let scale = (0..nw).map(|j| t[(i, j)].abs()).fold(0.0, f64::max);
            let off = (0..nw)
                .filter(|&j| j != i && Some(j) != partner(i))
                .map(|j| t[(i, j)].abs())
                .fold(0.0, f64::max);
            if off > OFF_PATTERN * scale {
                return Err(Declined::NotBlockDiagonal);
            }
        }
    }
    Ok(())
}

/// The roots of `m l^2 + c l + k` (a real pair without cancellation:
/// `q = -(b/2 + sign(b) sqrt(disc))`, then `q` and `(k/m) / q`).
fn quadratic_roots(m: f64, c: f64, k: f64) -> Option<[Complex64; 2]> {
    if m == 0.0 || m.is_nan() {
        return None;
    }
    let (half, cc) = (0.5 * c / m, k / m);
    let disc = half * half - cc;
    if disc < 0.0 {
        let im = (-disc).sqrt();
        return Some([Complex64::new(-half, im), Complex64::new(-half, -im)]);
    }
    let q = -(half + disc.sqrt().copysign(half));
    let other = if q == 0.0 { 0.0 } else { cc / q };
    Some([Complex64::new(q, 0.0), Complex64::new(other, 0.0)])
}

/// `g'/g` of `g = prod_k det Q_k * F` at `l`, for the coupled blocks
/// `(block, c p_k^2)`.
fn log_derivative(coupled: &[(&Block, f64, Vec<Complex64>)], l: Complex64) -> Complex64 {
    let mut sum_det = Complex64::new(0.0, 0.0);
    let mut t = Complex64::new(0.0, 0.0);
    let mut dt = Complex64::new(0.0, 0.0);
    for (b, s, _) in coupled {
        let (det, ddet, q22, dq22) = b.det(l);
        let ratio = ddet / det;
        sum_det += ratio;
        let x = q22 / det;
        t += *s * x;
        dt += *s * (dq22 / det - x * ratio);
    }
    let f = 1.0 + l * t;
    let df = t + l * dt;
    sum_det + df / f
}

/// The roots of `prod_k det Q_k * F` by the Aberth-Ehrlich iteration from
/// the bare roots, checked (module docs).
fn secular_roots(coupled: &[(&Block, f64, Vec<Complex64>)]) -> Result<Vec<Complex64>, Declined> {
    let bare: Vec<Complex64> = coupled.iter().flat_map(|c| c.2.iter().copied()).collect();
    let n = bare.len();
    let scale = bare.iter().map(|z| z.norm()).fold(0.0, f64::max);
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(Declined::NotBlockDiagonal);
    }
    // Off the poles of F (the bare roots), each by its own small step.
    let mut z: Vec<Complex64> = bare
        .iter()
        .enumerate()
        .map(|(i, &b)| {
            let angle = GOLDEN_ANGLE * i as f64 + 0.3;
            b + Complex64::from_polar(START_OFFSET * b.norm().max(1e-3 * scale), angle)
        })
        .collect();
    let mut done = vec![false; n];
    for _ in 0..MAX_SWEEPS {
        let mut moving = false;
        for i in 0..n {
            if done[i] {
                continue;
            }
            let ld = log_derivative(coupled, z[i]);
            if !(ld.re.is_finite() && ld.im.is_finite()) {
                // On a root to the last bit (g = 0 divides by zero) or on a
                // pole of F; the inclusion discs below tell them apart.
                done[i] = true;
                continue;
            }
            let newton = 1.0 / ld;
            let repulsion: Complex64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| 1.0 / (z[i] - z[j]))
                .sum();
            let w = newton / (1.0 - newton * repulsion);
            if !(w.re.is_finite() && w.im.is_finite()) {
                return Err(Declined::NoConvergence);
            }
            z[i] -= w;
            let size = STEP_TOLERANCE * z[i].norm().max(1e-6 * scale);
            if w.norm() <= size && newton.norm() <= size {
                done[i] = true;
            } else {
                moving = true;
            }
        }
        if !moving {
            break;
        }
    }
    if done.iter().any(|d| !d) {
        return Err(Declined::NoConvergence);
    }
    if certified(coupled, &z, scale) && identities_hold(coupled, &z) {
        Ok(z)
    } else {
        Err(Declined::NotCertified)
    }
}

/// That the Newton inclusion discs of the roots `z` of `g` (degree
/// `z.len()`) are pairwise disjoint (module docs): each then holds exactly
/// one root. Where `g'/g` is not finite at an iterate, the disc is taken
/// about a point a few ulps away and widened by that distance.
fn certified(coupled: &[(&Block, f64, Vec<Complex64>)], z: &[Complex64], scale: f64) -> bool {
    let degree = z.len() as f64;
    let mut radius = Vec::with_capacity(z.len());
    for &zi in z {
        let mut shift = 0.0;
        let mut ld = log_derivative(coupled, zi);
        if !(ld.re.is_finite() && ld.im.is_finite()) {
            shift = STEP_TOLERANCE * zi.norm().max(1e-6 * scale);
            ld = log_derivative(coupled, zi + Complex64::new(shift, shift));
            shift *= std::f64::consts::SQRT_2;
        }
        let r = shift + degree / ld.norm();
        if !r.is_finite() {
            return false;
        }
        radius.push(r);
    }
    // Sorted by real part, only neighbours within reach are compared.
    let mut order: Vec<usize> = (0..z.len()).collect();
    order.sort_by(|&a, &b| (z[a].re - radius[a]).total_cmp(&(z[b].re - radius[b])));
    for (at, &i) in order.iter().enumerate() {
        for &j in &order[at + 1..] {
            if z[j].re - radius[j] > z[i].re + radius[i] {
                break;
            }
            if (z[i] - z[j]).norm() <= radius[i] + radius[j] {
                return false;
            }
        }
    }
    true
}

/// The two identities of the roots `z` of `g` (module docs).
fn identities_hold(coupled: &[(&Block, f64, Vec<Complex64>)], z: &[Complex64]) -> bool {
    // The sum of the roots: sum_k (-E_k / D_k) - sum_k c p_k^2 M22_k / D_k.
    let expected: f64 = coupled
        .iter()
        .map(|(b, s, _)| {
            let (sum, d) = b.root_sum();
            sum - s * b.m[3] / d
        })
        .sum();
    let sum: Complex64 = z.iter().sum();
    let size: f64 = z.iter().map(|x| x.norm()).sum();
    let trace_ok = (sum - expected).norm() <= IDENTITY_TOLERANCE * size
        && sum.im.abs() <= IDENTITY_TOLERANCE * size;
    // sum_i 1 / (0 - z_i) = g'(0) / g(0).
    let at_zero = log_derivative(coupled, Complex64::new(0.0, 0.0));
    let inv: Complex64 = z.iter().map(|x| -1.0 / x).sum();
    let inv_size: f64 = z.iter().map(|x| 1.0 / x.norm()).sum();
    trace_ok && (inv - at_zero).norm() <= IDENTITY_TOLERANCE * inv_size
}
