//! One feedback for every device: the linear closed loop of the plant with
//! the devices' LTI blocks ([`crate::device::LtiBlock`]), fed back in turn.
//!
//! A block `x' = A_k x + B_k y`, `f = C_k x + D_k y` reads `y = C e + D f`
//! (the plant's whole state, or sensors) and acts through the plant's input
//! columns `B` at its ports. With `F = (I - D_k D)^-1`:
//!
//! ```text
//! [e']   [ A + B F D_k C            B F C_k          ] [e]
//! [x'] = [ B_k (C + D F D_k C)      A_k + B_k D F C_k ] [x]
//! ```
//!
//! The stability diagram, the robustness tables, the sweep's linear
//! prediction and `poles` all take their closed loops from here.

use faer::Mat;

use super::lqg::Kalman;
use crate::device::{Device, LtiBlock, Measurement};
use crate::error::{ControlError, RwivError};
use crate::linearize::{StateSpace, linearize, sensor_matrices};
use crate::system::CableRivuletModel;

/// The closed loop of `device` on `model`'s linear plant: the device's
/// dashpots in the plant's `C`, its blocks fed back. States: the plant's,
/// then each block's.
///
/// # Errors
/// A device without a linear model, or a block that does not fit the plant.
pub fn closed_loop(model: &CableRivuletModel, device: &dyn Device) -> Result<Mat<f64>, RwivError> {
    let lin = device
        .linearization()
        .ok_or_else(|| ControlError::BadMatrix {
            what: "the closed loop".to_owned(),
            reason: format!(
                "cannot be formed: the device has no linear model ({})",
                device.describe()
            ),
        })?;
    let plant = linearize(model, &lin.dashpots)?;
    Ok(feedback(&plant, &lin.blocks)?)
}

/// The state matrix of `plant` with `blocks` fed back, one after another.
///
/// # Errors
/// [`ControlError::BadMatrix`] for a block at a point that is not one of the
/// plant's ports, or whose matrices do not fit its ports and measurement.
pub fn feedback(plant: &StateSpace, blocks: &[LtiBlock]) -> Result<Mat<f64>, ControlError> {
    let mut a = plant.a.clone();
    for block in blocks {
        a = feed_one(plant, &a, block)?;
    }
    Ok(a)
}

fn bad(reason: String) -> ControlError {
    ControlError::BadMatrix {
        what: "the closed loop".to_owned(),
        reason,
    }
}

/// `B` on the current loop (`dim` states): the plant's input column of each
/// port, zero on the states of blocks already fed back.
fn port_columns(
    plant: &StateSpace,
    block: &LtiBlock,
    dim: usize,
) -> Result<Mat<f64>, ControlError> {
    let n = plant.layout.dim();
    let mut bm = Mat::<f64>::zeros(dim, block.ports.len());
    for (j, p) in block.ports.iter().enumerate() {
        let col = plant.input(p).ok_or_else(|| {
            bad(format!(
                "a block acts at {}, which is not a force port of the plant",
                p.describe()
            ))
        })?;
        for i in 0..n {
            bm[(i, j)] = col[i];
        }
    }
    Ok(bm)
}

/// `X C` for the measurement's `C` (`[I 0]` for the plant's state).
fn times_c(x: &Mat<f64>, c: Option<&Mat<f64>>, dim: usize) -> Mat<f64> {
    match c {
        Some(c) => x * c,
        None => Mat::from_fn(
            x.nrows(),
            dim,
            |i, j| {
                if j < x.ncols() { x[(i, j)] } else { 0.0 }
            },
        ),
    }
}

/// Whether the block's matrices fit its `nk` states, `m` ports and `p`
/// inputs.
fn check_fit(block: &LtiBlock, p: usize) -> Result<(), ControlError> {
    let (m, nk) = (block.ports.len(), block.states());
    let (b, c, d) = (&block.b, &block.c, &block.d);
    let fits = (
        b.nrows(),
        b.ncols(),
        c.nrows(),
        c.ncols(),
        d.nrows(),
        d.ncols(),
    ) == (nk, p, m, nk, m, p);
    if fits {
        return Ok(());
    }
    Err(bad(format!(
        "a block with {nk} states, {m} ports and {p} inputs has B {}x{}, C {}x{}, D {}x{}",
        b.nrows(),
        b.ncols(),
        c.nrows(),
        c.ncols(),
        d.nrows(),
        d.ncols()
    )))
}

/// `G = F D_k C` and `H = F C_k`, with `F = (I - D_k D)^-1` formed only when
/// there is feed-through on both sides.
fn loop_gains(
    block: &LtiBlock,
    c: Option<&Mat<f64>>,
    d: Option<&Mat<f64>>,
    dim: usize,
) -> Result<(Mat<f64>, Mat<f64>), ControlError> {
    let m = block.ports.len();
    let dkd = d.map(|d| &block.d * d);
    let f = match &dkd {
        Some(x) if (0..m).any(|i| (0..m).any(|j| x[(i, j)] != 0.0)) => {
            Some(inverse(&(Mat::<f64>::identity(m, m) - x))?)
        }
        _ => None,
    };
    let dkc = times_c(&block.d, c, dim);
    Ok(match &f {
        Some(f) => (f * &dkc, f * &block.c),
        None => (dkc, block.c.clone()),
    })
}

/// The top-left block `A + B G`, row by row as `A - b k` was always built
/// (bit for bit), in a matrix with room for `nk` more states.
fn plant_rows(a: &Mat<f64>, bm: &Mat<f64>, g: &Mat<f64>, nk: usize) -> Mat<f64> {
    let dim = a.nrows();
    let mut out = Mat::<f64>::zeros(dim + nk, dim + nk);
    for i in 0..dim {
        for j in 0..dim {
            out[(i, j)] = a[(i, j)];
        }
        for r in 0..bm.ncols() {
            let bir = bm[(i, r)];
            if bir != 0.0 {
                for j in 0..dim {
                    out[(i, j)] += bir * g[(r, j)];
                }
            }
        }
    }
    out
}

fn feed_one(plant: &StateSpace, a: &Mat<f64>, block: &LtiBlock) -> Result<Mat<f64>, ControlError> {
    let (n, dim, nk) = (plant.layout.dim(), a.nrows(), block.states());
    let bm = port_columns(plant, block, dim)?;
    let (c, d) = match &block.measures {
        Measurement::State => (None, None),
        Measurement::Sensors(s) => {
            // An accelerometer reads the loop's cable accelerations, the
            // forces of blocks already fed back included.
            let (c, d) = sensor_matrices(plant.layout, a, &bm, s);
            (Some(c), Some(d))
        }
    };
    check_fit(block, c.as_ref().map_or(n, |c| c.nrows()))?;
    let (g, h) = loop_gains(block, c.as_ref(), d.as_ref(), dim)?;
    let mut out = plant_rows(a, &bm, &g, nk);
    if nk == 0 {
        return Ok(out);
    }
    // C + D G: what the block reads, in the loop's states.
    let mut cg = match &c {
        Some(c) => c.clone(),
        None => times_c(&Mat::<f64>::identity(n, n), None, dim),
    };
    let mut bottom_right = block.a.clone();
    if let Some(d) = &d {
        cg += d * &g;
        bottom_right += &block.b * (d * &h);
    }
    let (bh, bottom_left) = (&bm * &h, &block.b * &cg);
    for i in 0..dim {
        for j in 0..nk {
            out[(i, dim + j)] = bh[(i, j)];
        }
    }
    for i in 0..nk {
        for j in 0..dim {
            out[(dim + i, j)] = bottom_left[(i, j)];
        }
        for j in 0..nk {
            out[(dim + i, dim + j)] = bottom_right[(i, j)];
        }
    }
    Ok(out)
}

/// `M^-1` of a small square matrix, by Gauss-Jordan with partial pivoting.
fn inverse(m: &Mat<f64>) -> Result<Mat<f64>, ControlError> {
    let k = m.nrows();
    let mut a = m.clone();
    let mut inv = Mat::<f64>::identity(k, k);
    for col in 0..k {
        let p = (col..k)
            .max_by(|&i, &j| a[(i, col)].abs().total_cmp(&a[(j, col)].abs()))
            .unwrap_or(col);
        if a[(p, col)] == 0.0 || !a[(p, col)].is_finite() {
            return Err(bad(
                "I - D_k D is singular: the block's feed-through closes an algebraic loop"
                    .to_owned(),
            ));
        }
        for j in 0..k {
            let (x, y) = (a[(col, j)], a[(p, j)]);
            (a[(col, j)], a[(p, j)]) = (y, x);
            let (x, y) = (inv[(col, j)], inv[(p, j)]);
            (inv[(col, j)], inv[(p, j)]) = (y, x);
        }
        let piv = a[(col, col)];
        for j in 0..k {
            a[(col, j)] /= piv;
            inv[(col, j)] /= piv;
        }
        for r in 0..k {
            if r != col {
                let fr = a[(r, col)];
                for j in 0..k {
                    a[(r, j)] -= fr * a[(col, j)];
                    inv[(r, j)] -= fr * inv[(col, j)];
                }
            }
        }
    }
    Ok(inv)
}

/// The block of an active controller whose force has states of its own (an
/// observer's estimate, an actuator's lag); `None` for a static gain (its
/// feedback row says it all).
///
/// With an observer on the design model (`A_o`, `b_o`), its sensors' output
/// equation (`C_o`, `D_o`) and gain `L`, and `f = -k e_hat`:
/// `e_hat' = (A_o - L C_o) e_hat + (b_o - L D_o) f + L y`. A lag adds
/// `f_a' = (-k e_hat - f_a) / tau` (or `-k e`) and applies `f = f_a`.
pub fn controller_block(
    gain: &[f64],
    own: &StateSpace,
    kalman: Option<&Kalman>,
    time_constant_s: Option<f64>,
    point: crate::cable::CablePoint,
) -> Option<LtiBlock> {
    let n = gain.len();
    let lag = usize::from(time_constant_s.is_some());
    let (measures, no, p) = match kalman {
        Some(k) => (
            Measurement::Sensors(k.sensors.iter().map(|s| (s.quantity, s.point)).collect()),
            n,
            k.sensors.len(),
        ),
        None if lag == 1 => (Measurement::State, 0, n),
        None => return None,
    };
    let nk = no + lag;
    let mut a = Mat::<f64>::zeros(nk, nk);
    let mut b = Mat::<f64>::zeros(nk, p);
    let mut c = Mat::<f64>::zeros(1, nk);
    if let Some(k) = kalman {
        observer_rows(gain, own, k, lag == 1, &mut a, &mut b);
    }
    match time_constant_s {
        Some(tau) => {
            let fa = nk - 1;
            a[(fa, fa)] = -1.0 / tau;
            for j in 0..n {
                // -k e_hat / tau with an observer; -k e / tau without.
                if kalman.is_some() {
                    a[(fa, j)] = -gain[j] / tau;
                } else {
                    b[(fa, j)] = -gain[j] / tau;
                }
            }
            c[(0, fa)] = 1.0;
        }
        None => {
            for j in 0..n {
                c[(0, j)] = -gain[j];
            }
        }
    }
    Some(LtiBlock {
        ports: vec![point],
        measures,
        a,
        b,
        c,
        d: Mat::<f64>::zeros(1, p),
    })
}

/// The observer's rows of the block: `A_o - L C_o` (less `(b_o - L D_o) k`
/// without a lag; the lag's column `b_o - L D_o` with one) and `B = L`.
fn observer_rows(
    gain: &[f64],
    own: &StateSpace,
    k: &Kalman,
    lag: bool,
    a: &mut Mat<f64>,
    b: &mut Mat<f64>,
) {
    let (n, p) = (gain.len(), k.sensors.len());
    let (l, dd) = (&k.gain, &k.output.d);
    let lc = l * &k.output.c;
    // b_o - L D_o: the applied force's coefficient in the estimate.
    let fcoef: Vec<f64> = (0..n)
        .map(|i| own.b[i] - (0..p).map(|r| l[(i, r)] * dd[r]).sum::<f64>())
        .collect();
    for i in 0..n {
        for j in 0..n {
            a[(i, j)] = own.a[(i, j)] - lc[(i, j)];
            if !lag {
                a[(i, j)] -= fcoef[i] * gain[j];
            }
        }
        if lag {
            a[(i, n)] = fcoef[i];
        }
        for r in 0..p {
            b[(i, r)] = l[(i, r)];
        }
    }
}
