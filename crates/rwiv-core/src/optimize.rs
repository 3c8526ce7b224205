//! Minimisation of nonsmooth, locally Lipschitz objectives (a worst-case
//! spectral abscissa, a maximum of norms): BFGS with the weak Wolfe line
//! search of Lewis and Overton (2013, *Nonsmooth optimization via
//! quasi-Newton methods*, Math. Program. 141:135-163), as in HANSO, then
//! gradient sampling (Burke, Lewis and Overton 2005, SIAM J. Optim.
//! 15(3):751-779) from where BFGS stops.
//!
//! Why not a crate: argmin's line searches (More-Thuente, Hager-Zhang) ask
//! for the strong Wolfe conditions, which a function with kinks at its
//! minimiser cannot meet (the directional derivative jumps there); the weak
//! Wolfe bisection below is what makes BFGS work on such functions, and it
//! must accept an infinite value (a trial point outside the feasible set) as
//! a failed sufficient decrease. Both methods are short; they are written
//! here with their sources.
//!
//! The objective returns its value and a gradient (at a point of
//! nondifferentiability, the gradient of one active piece), or `f = +inf`.

/// The options of [`minimize`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MinimizeOptions {
    /// The most BFGS iterations.
    pub max_iterations: usize,
    /// Stop as soon as `f <= target` (a margin reached).
    pub target: f64,
    /// Stop when a step changes `f` by less than this, relative to `|f|`.
    pub relative_decrease: f64,
    /// The weak Wolfe constants `c1` (sufficient decrease) and `c2`
    /// (curvature), `0 < c1 < c2 < 1` (Lewis-Overton: 1e-4 and 0.5).
    pub c1: f64,
    pub c2: f64,
    /// The most bisections or doublings in one line search.
    pub max_line_search: usize,
    /// Gradient-sampling iterations after BFGS stops (0: none).
    pub sampling_iterations: usize,
    /// The first sampling radius, relative to `1 + |x|`.
    pub sampling_radius: f64,
}

impl Default for MinimizeOptions {
    fn default() -> Self {
        MinimizeOptions {
            max_iterations: 200,
            target: f64::NEG_INFINITY,
            relative_decrease: 1e-10,
            c1: 1e-4,
            c2: 0.5,
            max_line_search: 40,
            sampling_iterations: 20,
            sampling_radius: 1e-3,
        }
    }
}

/// Why [`minimize`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Stop {
    /// `f <= target`.
    Target,
    /// No more decrease (BFGS and then gradient sampling found none).
    Stationary,
    /// The iteration budget.
    Iterations,
    /// The caller asked to stop (an interrupt).
    Interrupted,
    /// The start is infeasible (`f = +inf` or not finite).
    Infeasible,
}

/// One iteration, for a progress report.
#[derive(Debug, Clone, Copy)]
pub struct Iteration<'a> {
    /// The iteration (from 1).
    pub iteration: usize,
    /// The objective there.
    pub f: f64,
    /// The gradient's norm there.
    pub gradient_norm: f64,
    /// The point.
    pub x: &'a [f64],
}

/// The outcome of [`minimize`].
#[derive(Debug, Clone)]
pub struct Minimum {
    /// The best point found.
    pub x: Vec<f64>,
    /// The objective there.
    pub f: f64,
    /// BFGS and sampling iterations.
    pub iterations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Why it stopped.
    pub stop: Stop,
}

/// An objective: its value and gradient at a point (`+inf` outside the
/// feasible set).
pub type Objective<'a> = dyn FnMut(&[f64]) -> (f64, Vec<f64>) + 'a;

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn norm(a: &[f64]) -> f64 {
    dot(a, a).sqrt()
}

/// Minimises `objective` from `x0`: BFGS with the weak Wolfe line search
/// until it stalls, then gradient sampling. `on_iteration` sees each
/// iteration and returns `false` to stop.
pub fn minimize(
    objective: &mut Objective<'_>,
    x0: &[f64],
    opts: &MinimizeOptions,
    on_iteration: &mut dyn FnMut(&Iteration) -> bool,
) -> Minimum {
    let n = x0.len();
    let mut evaluations = 1;
    let (mut f, mut g) = objective(x0);
    let mut x = x0.to_vec();
    if !f.is_finite() {
        return Minimum {
            x,
            f,
            iterations: 0,
            evaluations,
            stop: Stop::Infeasible,
        };
    }
    if f <= opts.target || n == 0 {
        return Minimum {
            x,
            f,
            iterations: 0,
            evaluations,
            stop: if n == 0 {
                Stop::Stationary
            } else {
                Stop::Target
            },
        };
    }
    // The inverse Hessian approximation, row-major; scaled after the first step.
    let mut h = vec![0.0; n * n];
    for i in 0..n {
        h[i * n + i] = 1.0;
    }
    let mut first = true;
    let mut iterations = 0;
    let mut stop = Stop::Iterations;
    while iterations < opts.max_iterations {
        iterations += 1;
        let d: Vec<f64> = (0..n)
            .map(|i| -(0..n).map(|j| h[i * n + j] * g[j]).sum::<f64>())
            .collect();
        let mut d = d;
        if dot(&d, &g) >= 0.0 {
            // Lost descent (round-off in H): restart from the gradient.
            reset(&mut h, n);
            d = g.iter().map(|v| -v).collect();
        }
        if first {
            // A first step of length about 1e-2 (1 + |x|) in the parameters.
            let s = 1e-2 * (1.0 + norm(&x)) / norm(&d).max(f64::MIN_POSITIVE);
            d.iter_mut().for_each(|v| *v *= s);
        }
        let Some((t, fn_, gn, evals)) = weak_wolfe(objective, &x, f, &g, &d, opts) else {
            evaluations += opts.max_line_search;
            stop = Stop::Stationary;
            break;
        };
        evaluations += evals;
        let s: Vec<f64> = d.iter().map(|v| t * v).collect();
        let y: Vec<f64> = gn.iter().zip(&g).map(|(a, b)| a - b).collect();
        let decrease = f - fn_;
        x.iter_mut().zip(&s).for_each(|(xi, si)| *xi += si);
        f = fn_;
        g = gn;
        let sy = dot(&s, &y);
        if sy > 0.0 {
            if first {
                let scale = sy / dot(&y, &y);
                reset(&mut h, n);
                h.iter_mut().for_each(|v| *v *= scale);
            }
            bfgs_update(&mut h, &s, &y, sy, n);
        }
        first = false;
        if let Some(s) = report(on_iteration, iterations, f, norm(&g), &x, opts.target) {
            stop = s;
            break;
        }
        if decrease <= opts.relative_decrease * f.abs().max(1e-300) {
            stop = Stop::Stationary;
            break;
        }
    }
    if stop == Stop::Stationary && opts.sampling_iterations > 0 {
        let out = gradient_sampling(objective, x, f, g, opts, iterations, on_iteration);
        return Minimum {
            evaluations: evaluations + out.evaluations,
            ..out
        };
    }
    Minimum {
        x,
        f,
        iterations,
        evaluations,
        stop,
    }
}

/// Reports an iteration; the stop it calls for (the caller's, or the target
/// reached), if any.
fn report(
    on_iteration: &mut dyn FnMut(&Iteration) -> bool,
    iteration: usize,
    f: f64,
    gradient_norm: f64,
    x: &[f64],
    target: f64,
) -> Option<Stop> {
    if !on_iteration(&Iteration {
        iteration,
        f,
        gradient_norm,
        x,
    }) {
        return Some(Stop::Interrupted);
    }
    (f <= target).then_some(Stop::Target)
}

fn reset(h: &mut [f64], n: usize) {
    h.fill(0.0);
    for i in 0..n {
        h[i * n + i] = 1.0;
    }
}

/// `H <- (I - r s y^T) H (I - r y s^T) + r s s^T`, `r = 1 / (y^T s)`.
fn bfgs_update(h: &mut [f64], s: &[f64], y: &[f64], sy: f64, n: usize) {
    let r = 1.0 / sy;
    let hy: Vec<f64> = (0..n)
        .map(|i| (0..n).map(|j| h[i * n + j] * y[j]).sum())
        .collect();
    let yhy = dot(y, &hy);
    for i in 0..n {
        for j in 0..n {
            h[i * n + j] += -r * (s[i] * hy[j] + hy[i] * s[j]) + (r * r * yhy + r) * s[i] * s[j];
        }
    }
}

/// The weak Wolfe line search (Lewis-Overton's bisection and doubling):
/// `t` with `f(x + t d) < f + c1 t g.d` and `g(x + t d).d > c2 g.d`;
/// `None` when none is found within the budget.
fn weak_wolfe(
    objective: &mut Objective<'_>,
    x: &[f64],
    f0: f64,
    g0: &[f64],
    d: &[f64],
    opts: &MinimizeOptions,
) -> Option<(f64, f64, Vec<f64>, usize)> {
    let slope = dot(g0, d);
    let (mut lo, mut hi) = (0.0f64, f64::INFINITY);
    let mut t = 1.0;
    let mut trial = vec![0.0; x.len()];
    for k in 1..=opts.max_line_search {
        trial
            .iter_mut()
            .zip(x.iter().zip(d))
            .for_each(|(xt, (xi, di))| *xt = xi + t * di);
        let (ft, gt) = objective(&trial);
        // A non-finite gradient is no point to stand on: a failed decrease.
        let finite = ft.is_finite() && gt.iter().all(|v| v.is_finite());
        if !(finite && ft < f0 + opts.c1 * t * slope) {
            hi = t;
        } else if dot(&gt, d) < opts.c2 * slope {
            lo = t;
        } else {
            return Some((t, ft, gt, k));
        }
        t = if hi.is_finite() {
            0.5 * (lo + hi)
        } else {
            2.0 * lo
        };
        if hi.is_finite() && hi - lo < 1e-14 * hi {
            break;
        }
    }
    None
}

/// Gradient sampling: at each iteration, gradients at `x` and at `k`
/// points of a ball of radius `eps` around it; the least-norm element `d`
/// of their convex hull; an Armijo step along `-d`. A small `|d|` shrinks
/// the radius (an `eps`-stationary point); the radius below 1e-8 stops.
fn gradient_sampling(
    objective: &mut Objective<'_>,
    mut x: Vec<f64>,
    mut f: f64,
    mut g: Vec<f64>,
    opts: &MinimizeOptions,
    done: usize,
    on_iteration: &mut dyn FnMut(&Iteration) -> bool,
) -> Minimum {
    let n = x.len();
    let k = (n + 1).min(2 * n).clamp(2, 24);
    let mut eps = opts.sampling_radius * (1.0 + norm(&x));
    let mut rng = crate::turbulence::SplitMix64::stream(0x5eed, done as u64);
    let mut evaluations = 0;
    let mut iterations = done;
    let mut stop = Stop::Stationary;
    for _ in 0..opts.sampling_iterations {
        iterations += 1;
        let mut grads = vec![g.clone()];
        for _ in 0..k {
            let dir: Vec<f64> = (0..n).map(|_| 2.0 * rng.uniform() - 1.0).collect();
            let r = eps * rng.uniform().powf(1.0 / n as f64) / norm(&dir).max(1e-300);
            let p: Vec<f64> = x.iter().zip(&dir).map(|(xi, di)| xi + r * di).collect();
            let (fp, gp) = objective(&p);
            evaluations += 1;
            if fp.is_finite() {
                grads.push(gp);
            }
        }
        let d = min_norm_hull(&grads);
        let dn = norm(&d);
        if dn < 1e-10 * (1.0 + f.abs()) {
            eps *= 0.1;
            if eps < 1e-8 * (1.0 + norm(&x)) {
                break;
            }
            continue;
        }
        // Armijo backtracking along -d.
        let mut t = eps / dn;
        let mut moved = false;
        for _ in 0..30 {
            let p: Vec<f64> = x.iter().zip(&d).map(|(xi, di)| xi - t * di).collect();
            let (fp, gp) = objective(&p);
            evaluations += 1;
            if fp.is_finite() && fp < f - 1e-6 * t * dn * dn {
                x = p;
                f = fp;
                g = gp;
                moved = true;
                break;
            }
            t *= 0.5;
        }
        if !moved {
            eps *= 0.1;
            if eps < 1e-8 * (1.0 + norm(&x)) {
                break;
            }
        }
        if let Some(s) = report(on_iteration, iterations, f, dn, &x, opts.target) {
            stop = s;
            break;
        }
    }
    Minimum {
        x,
        f,
        iterations,
        evaluations,
        stop,
    }
}

/// The least-norm point of the convex hull of `grads`: `min |G lambda|` on
/// the simplex, by projected gradient on the small Gram matrix.
pub fn min_norm_hull(grads: &[Vec<f64>]) -> Vec<f64> {
    let m = grads.len();
    let gram: Vec<f64> = (0..m * m)
        .map(|ij| dot(&grads[ij / m], &grads[ij % m]))
        .collect();
    let lmax = (0..m)
        .map(|i| gram[i * m + i])
        .fold(0.0, f64::max)
        .max(1e-300)
        * m as f64;
    let mut lam = vec![1.0 / m as f64; m];
    for _ in 0..2000 {
        let grad: Vec<f64> = (0..m)
            .map(|i| (0..m).map(|j| gram[i * m + j] * lam[j]).sum())
            .collect();
        let step: Vec<f64> = lam.iter().zip(&grad).map(|(l, g)| l - g / lmax).collect();
        let next = project_simplex(&step);
        let change: f64 = next.iter().zip(&lam).map(|(a, b)| (a - b).abs()).sum();
        lam = next;
        if change < 1e-14 {
            break;
        }
    }
    let n = grads[0].len();
    (0..n)
        .map(|c| grads.iter().zip(&lam).map(|(g, l)| l * g[c]).sum())
        .collect()
}

/// The Euclidean projection onto the probability simplex (Duchi et al. 2008).
fn project_simplex(v: &[f64]) -> Vec<f64> {
    let mut u = v.to_vec();
    u.sort_by(|a, b| b.total_cmp(a));
    let mut cum = 0.0;
    let mut theta = 0.0;
    for (i, ui) in u.iter().enumerate() {
        cum += ui;
        let t = (cum - 1.0) / (i + 1) as f64;
        if ui - t > 0.0 {
            theta = t;
        }
    }
    v.iter().map(|x| (x - theta).max(0.0)).collect()
}
