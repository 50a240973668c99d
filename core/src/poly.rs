//! Polynomials in the local time τ of a step: the Taylor expansion of the exact flow, used to
//! locate transitions and extrema inside a step.

use crate::scalar::{Real, MAX_TAYLOR_TERMS};

/// Coefficients c[0] + c[1] τ + … + c[n] τⁿ, with the magnitudes `mag[k]` of the terms each
/// coefficient was summed from (so that cancellation, e.g. Fs − f_req near a touch, is seen in
/// the rounding bound).
#[derive(Clone, Copy, Debug)]
pub struct Poly<T: Real> {
    pub c: [T; MAX_TAYLOR_TERMS + 1],
    pub mag: [T; MAX_TAYLOR_TERMS + 1],
    pub n: usize,
}

/// Sample points per interval when bracketing roots (the interval is at most half a radian
/// of the fastest mode, so a sign change cannot hide between samples unless it is a touch).
const SAMPLES: usize = 8;
/// Bisection steps: enough to reach one ulp of an f64 interval from any bracket.
const BISECTIONS: usize = 64;
/// Newton steps before bisection takes over (quadratic convergence needs about five).
const NEWTON_STEPS: usize = 12;

impl<T: Real> Poly<T> {
    pub fn zero(n: usize) -> Self {
        Poly {
            c: [T::zero(); MAX_TAYLOR_TERMS + 1],
            mag: [T::zero(); MAX_TAYLOR_TERMS + 1],
            n: n.min(MAX_TAYLOR_TERMS),
        }
    }

    /// The sum of the terms' magnitudes at `t` (the scale of the value's rounding error).
    #[inline]
    fn scale(&self, t: T) -> T {
        let at = t.abs();
        let mut s = T::zero();
        for k in (0..=self.n).rev() {
            let (c, m) = (self.c[k].abs(), self.mag[k]);
            s = s * at + if c > m { c } else { m };
        }
        s
    }

    #[inline]
    pub fn eval(&self, t: T) -> T {
        let mut v = T::zero();
        for k in (0..=self.n).rev() {
            v = v * t + self.c[k];
        }
        v
    }

    /// Writes the derivative into `d`.
    pub fn derivative_into(&self, d: &mut Self) {
        d.n = self.n.saturating_sub(1);
        for k in 1..=self.n {
            d.c[k - 1] = self.c[k] * T::of(k as f64);
            d.mag[k - 1] = self.mag[k] * T::of(k as f64);
        }
    }

    /// A value is "below zero" only beyond its own rounding error, so that a touch of zero
    /// (a double root) does not invent a crossing.
    fn below(&self, t: T) -> bool {
        let v = self.eval(t);
        // The scale only matters for a negative value (the rare case).
        v < T::zero() && v < -(T::EPS * T::of(32.0) * self.scale(t))
    }

    /// The first τ in (0, tau] where the polynomial, non-negative at 0, falls below zero.
    pub fn first_descent(&self, tau: T) -> Option<T> {
        let step = tau / T::of(SAMPLES as f64);
        let mut lo = T::zero();
        for i in 1..=SAMPLES {
            let hi = if i == SAMPLES { tau } else { step * T::of(i as f64) };
            if self.below(hi) {
                return Some(self.boundary(lo, hi, |v| v < T::zero()));
            }
            lo = hi;
        }
        None
    }

    /// Calls `f` with every sign change of the polynomial in (0, tau), in order.
    pub fn for_each_sign_change(&self, tau: T, mut f: impl FnMut(T)) {
        let step = tau / T::of(SAMPLES as f64);
        let mut lo = T::zero();
        let mut v_lo = self.eval(lo);
        for i in 1..=SAMPLES {
            let hi = if i == SAMPLES { tau } else { step * T::of(i as f64) };
            let v_hi = self.eval(hi);
            if (v_lo < T::zero()) != (v_hi < T::zero()) {
                let neg_at_lo = v_lo < T::zero();
                f(self.boundary(lo, hi, |v| (v < T::zero()) != neg_at_lo));
            }
            lo = hi;
            v_lo = v_hi;
        }
    }

    /// Value and first derivative (Horner).
    #[inline]
    fn eval_with_slope(&self, t: T) -> (T, T) {
        let (mut v, mut d) = (T::zero(), T::zero());
        for k in (0..=self.n).rev() {
            d = d * t + v;
            v = v * t + self.c[k];
        }
        (v, d)
    }

    /// The boundary between `!crossed(p(lo))` and `crossed(p(hi))`, to an ulp: the smallest
    /// point found on the crossed side. Newton steps kept inside the bracket find the root in a
    /// few evaluations; two probes a few ulps either side then tighten the bracket, and
    /// bisection (from wherever the bracket is) finishes it, so the answer is as sharp as
    /// plain bisection's in a fraction of its 64 evaluations.
    fn boundary(&self, mut lo: T, mut hi: T, crossed: impl Fn(T) -> bool) -> T {
        let mut t = (lo + hi) * T::of(0.5);
        for _ in 0..NEWTON_STEPS {
            let (v, d) = self.eval_with_slope(t);
            if crossed(v) {
                hi = t;
            } else {
                lo = t;
            }
            let next = t - v / d;
            let next = if next > lo && next < hi {
                next
            } else {
                (lo + hi) * T::of(0.5)
            };
            let converged = (next - t).abs() <= T::EPS * T::of(4.0) * t.abs();
            t = next;
            if converged {
                let delta = T::EPS * T::of(8.0) * t.abs();
                let (a, b) = (t - delta, t + delta);
                if a > lo && !crossed(self.eval(a)) {
                    lo = a;
                }
                if b < hi && crossed(self.eval(b)) {
                    hi = b;
                }
                break;
            }
        }
        for _ in 0..BISECTIONS {
            let mid = (lo + hi) * T::of(0.5);
            if mid <= lo || mid >= hi {
                break;
            }
            if crossed(self.eval(mid)) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn poly(c: &[f64]) -> Poly<f64> {
        let mut p = Poly::zero(c.len() - 1);
        p.c[..c.len()].copy_from_slice(c);
        p
    }

    #[test]
    fn finds_first_root_to_machine_precision() {
        // (τ − 0.3)(τ − 0.7) = τ² − τ + 0.21, positive at 0.
        let r = poly(&[0.21, -1.0, 1.0]).first_descent(1.0).unwrap();
        assert!((r - 0.3).abs() < 1e-15, "{r}");
    }

    #[test]
    fn a_touch_is_not_a_crossing() {
        // (τ − 0.5)², computed with rounding in its coefficients.
        assert_eq!(poly(&[0.25, -1.0, 1.0]).first_descent(1.0), None);
    }

    #[test]
    fn sign_changes_in_order() {
        let mut roots = [0.0; 2];
        let mut n = 0;
        poly(&[0.21, -1.0, 1.0]).for_each_sign_change(1.0, |r| {
            roots[n] = r;
            n += 1
        });
        assert_eq!(n, 2);
        assert!((roots[0] - 0.3).abs() < 1e-15 && (roots[1] - 0.7).abs() < 1e-15);
    }
}
