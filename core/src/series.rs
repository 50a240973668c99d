//! The Taylor expansion of a mode's exact flow over part of a step, x(τ) = Σ u_k τ^k with
//! u_k = A^k x / k!: the terms, and the state at a time.

use crate::scalar::{Real, MAX_TAYLOR_TERMS};
use crate::system::{Matrix, N, ONE, V1, V2, Z1, Z2};

/// 1/k: the factorials by multiplication (a division per term and state costs more than
/// the whole matrix–vector product).
const INVERSE: [f64; MAX_TAYLOR_TERMS + 1] = {
    let mut inv = [1.0; MAX_TAYLOR_TERMS + 1];
    let mut k = 2;
    while k <= MAX_TAYLOR_TERMS {
        inv[k] = 1.0 / k as f64;
        k += 1;
    }
    inv
};

/// The moving states: all but the constant `ONE` (last), which no mode changes.
const MOVING: usize = ONE;

/// The scale of the velocities against the displacements, √(largest row sum of the
/// stiffness block), 1/s: in the units D = diag(1, 1, s, s, 1, 1, 1) a term's growth rate
/// ‖D⁻¹AD‖∞ is near the fastest natural frequency, where the plain ‖A‖∞ is up to ω² (k̂ = 250:
/// 5000/s against 71/s), far too loose a bound to stop the series early.
pub fn velocity_scale<T: Real>(a: &Matrix<T>) -> T {
    let stiffness = [V1, V2]
        .iter()
        .map(|&i| a[(i, Z1)].abs() + a[(i, Z2)].abs())
        .fold(T::zero(), |acc, v| if v > acc { v } else { acc });
    if stiffness > T::zero() {
        stiffness.sqrt()
    } else {
        T::one()
    }
}

/// The weights 1/d_i of the scaled norm ‖x‖_D = max |x_i|/d_i (velocities by 1/s).
pub fn weights<T: Real>(scale: T) -> [T; N] {
    core::array::from_fn(|i| if i == V1 || i == V2 { T::one() / scale } else { T::one() })
}

/// ‖D⁻¹AD‖∞ over the moving states (rows and columns but `ONE`): the growth rate of every
/// term after the first in the norm of [`weights`], since u_k[ONE] = 0 for k ≥ 1 (1/s).
pub fn moving_norm<T: Real>(a: &Matrix<T>, weights: &[T; N]) -> T {
    (0..MOVING)
        .map(|i| (0..MOVING).fold(T::zero(), |acc, j| acc + a[(i, j)].abs() * weights[i] / weights[j]))
        .fold(T::zero(), |acc, v| if v > acc { v } else { acc })
}

/// The terms of an expansion (a segment's transitions and extrema are found on the
/// polynomials of quantities of the state built from them).
pub struct Series<T: Real> {
    /// u[k] = A^k x / k!, k = 0..=n.
    pub u: [[T; N]; MAX_TAYLOR_TERMS + 1],
    /// Highest term kept.
    pub n: usize,
}

const _: () = assert!(N == 7);

/// ‖v‖_D.
fn norm<T: Real>(v: &[T; N], weights: &[T; N]) -> T {
    let max = |a: T, b: T| if b > a { b } else { a };
    let x: [T; N] = core::array::from_fn(|i| v[i].abs() * weights[i]);
    // A tree, not a chain: three maxima deep instead of seven (N = 7, checked below).
    max(max(max(x[0], x[1]), max(x[2], x[3])), max(max(x[4], x[5]), x[6]))
}

impl<T: Real> Series<T> {
    /// Storage for [`Series::expand`].
    pub const EMPTY: Self = Series {
        u: [[T::ZERO; N]; MAX_TAYLOR_TERMS + 1],
        n: 0,
    };

    /// The expansion from `x` under `a` for |τ| ≤ `tau` (s), with as few terms as a rigorous
    /// tail bound allows: in the norm of `weights`, with ν = `growth`·τ (`growth` =
    /// [`moving_norm`] of `a`), every later term is at most ν/(k+1) times the one before, so
    /// the tail after term k is below s_k·ν/(k+1−ν), s_k = ‖u_k‖_D·τ^k; it stops once that
    /// is below an eighth of an ulp of ‖x‖_D. `a` = [A, A²], A without its constant column:
    /// `constant` (the friction, 1/s² per unit of the constant state) is that column. Terms
    /// come two at a time, u_{k+1} = A u_k/(k+1) and u_{k+2} = A² u_k/((k+1)(k+2)), both from
    /// u_k: independent products, so the chain of dependent ones is half as long. In place, so
    /// that the caller's frame holds the one copy (the firmware's stack); out of line, one copy
    /// of code.
    #[inline(never)]
    pub fn expand(&mut self, a: [&Matrix<T>; 2], constant: &[T; N], growth: T, weights: &[T; N], x: &[T; N], tau: T) {
        let (cols, cols2) = (&a[0].data.0, &a[1].data.0);
        let s = self;
        s.n = T::TAYLOR_TERMS;
        s.u[0] = *x;
        s.u[1] = [T::zero(); N];
        // u_1 = A x, the only term the constant column reaches.
        for j in 0..MOVING {
            for i in 0..MOVING {
                s.u[1][i] += cols[j][i] * x[j];
            }
        }
        for i in 0..MOVING {
            s.u[1][i] += constant[i] * x[ONE];
        }
        let nu = growth * tau;
        let floor = T::EPS / T::of(8.0) * norm(x, weights);
        // Is the tail after term k (u = u_k, tau_k = τ^k) below the floor?
        let converged = |u: &[T; N], k: usize, tau_k: T| {
            let bound = T::of(k as f64 + 1.0) - nu;
            bound > T::zero() && norm(u, weights) * tau_k * nu <= floor * bound
        };
        let (mut k, mut tau_k) = (1, tau);
        while k < T::TAYLOR_TERMS {
            // Two partial sums per product halve its own dependency chain too.
            let prev = s.u[k];
            let mut sums = [[T::zero(); MOVING]; 4];
            for j in 0..MOVING / 2 {
                for i in 0..MOVING {
                    sums[0][i] += cols[2 * j][i] * prev[2 * j];
                    sums[1][i] += cols[2 * j + 1][i] * prev[2 * j + 1];
                    sums[2][i] += cols2[2 * j][i] * prev[2 * j];
                    sums[3][i] += cols2[2 * j + 1][i] * prev[2 * j + 1];
                }
            }
            let inv = T::of(INVERSE[k + 1]);
            for i in 0..MOVING {
                s.u[k + 1][i] = (sums[0][i] + sums[1][i]) * inv;
            }
            tau_k *= tau;
            if converged(&s.u[k + 1], k + 1, tau_k) {
                s.n = k + 1;
                break;
            }
            if k + 2 > T::TAYLOR_TERMS {
                break;
            }
            let inv2 = T::of(INVERSE[k + 1] * INVERSE[k + 2]);
            for i in 0..MOVING {
                s.u[k + 2][i] = (sums[2][i] + sums[3][i]) * inv2;
            }
            tau_k *= tau;
            if converged(&s.u[k + 2], k + 2, tau_k) {
                s.n = k + 2;
                break;
            }
            k += 2;
        }
    }

    /// The state after `t` (s).
    pub fn state_at(&self, t: T) -> [T; N] {
        let mut x = [T::zero(); N];
        for u in self.u.iter().take(self.n + 1).rev() {
            for i in 0..N {
                x[i] = x[i] * t + u[i];
            }
        }
        x
    }
}
