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

/// Where the line through (lo, v_lo) and (hi, v_hi) crosses zero, if inside (lo, hi), else
/// the midpoint: the start of a root search.
fn secant<T: Real>(lo: T, v_lo: T, hi: T, v_hi: T) -> T {
    let t = lo + (hi - lo) * (v_lo / (v_lo - v_hi));
    if t > lo && t < hi {
        t
    } else {
        (lo + hi) * T::of(0.5)
    }
}

/// c[0] + c[1] t + … + c[n] tⁿ as E(t²) + t·O(t²) over the even and the odd terms: two
/// Horner chains of half the length (a root search evaluates one point after another, so its
/// time is the chain's latency). Coefficients past the slice count as zero. Out of line on the
/// firmware (its flash), inlined on a host.
#[cfg_attr(target_os = "none", inline(never))]
#[cfg_attr(not(target_os = "none"), inline)]
fn horner<T: Real>(c: &[T], n: usize, t: T) -> T {
    let t2 = t * t;
    // n even: c[n] tops the even chain alone; then the pairs (c[2j], c[2j+1]) from the top.
    let pairs = n.div_ceil(2);
    let top = if n.is_multiple_of(2) {
        c.get(n).copied().unwrap_or(T::zero())
    } else {
        T::zero()
    };
    let (mut even, mut odd) = (top, T::zero());
    for pair in c.get(..2 * pairs).unwrap_or(&[]).chunks_exact(2).rev() {
        even = even * t2 + pair[0];
        odd = odd * t2 + pair[1];
    }
    even + t * odd
}

impl<T: Real> Poly<T> {
    pub fn zero(n: usize) -> Self {
        Poly {
            c: [T::zero(); MAX_TAYLOR_TERMS + 1],
            mag: [T::zero(); MAX_TAYLOR_TERMS + 1],
            n: n.min(MAX_TAYLOR_TERMS),
        }
    }

    /// Σ a(k)·t^k, k = 0..=n, split like [`horner`], for terms made on the fly (the bounds).
    #[inline(always)]
    fn sum(&self, t: T, a: impl Fn(usize) -> T) -> T {
        let (n, t2) = (self.n.min(MAX_TAYLOR_TERMS), t * t);
        let (mut even, mut odd) = (T::zero(), T::zero());
        for j in (0..=n / 2).rev() {
            even = even * t2 + a(2 * j);
            if 2 * j < n {
                odd = odd * t2 + a(2 * j + 1);
            }
        }
        even + t * odd
    }

    /// The coefficient `k` (0 past the end).
    #[inline(always)]
    fn coef(&self, k: usize) -> T {
        self.c.get(k).copied().unwrap_or(T::zero())
    }

    /// The sum of the terms' magnitudes at `t` (the scale of the value's rounding error).
    #[inline]
    fn scale(&self, t: T) -> T {
        let term = |k: usize| {
            let (c, m) = (self.coef(k).abs(), self.mag.get(k).copied().unwrap_or(T::zero()));
            if c > m {
                c
            } else {
                m
            }
        };
        self.sum(t.abs(), term)
    }

    #[inline]
    pub fn eval(&self, t: T) -> T {
        horner(&self.c, self.n, t)
    }

    /// Σ|c_k|·t^k: a bound on |p| over [0, t].
    #[inline]
    pub fn bound(&self, t: T) -> T {
        self.sum(t, |k| self.coef(k).abs())
    }

    /// Writes the derivative into `d`.
    pub fn derivative_into(&self, d: &mut Self) {
        d.n = self.n.saturating_sub(1);
        let terms = self.c.iter().zip(&self.mag).enumerate().take(self.n + 1).skip(1);
        for ((k, (&c, &m)), (dc, dm)) in terms.zip(d.c.iter_mut().zip(d.mag.iter_mut())) {
            (*dc, *dm) = (c * T::of(k as f64), m * T::of(k as f64));
        }
    }

    /// A value `v` at `t` is "below zero" only beyond its own rounding error, so that a touch
    /// of zero (a double root) does not invent a crossing.
    fn below(&self, t: T, v: T) -> bool {
        // The scale only matters for a negative value (the rare case).
        v < T::zero() && v < -(T::EPS * T::of(32.0) * self.scale(t))
    }

    /// The values at the sample points 0, tau/8, …, tau: one Horner pass for all of them
    /// (independent chains, so they run side by side).
    #[inline]
    fn samples(&self, tau: T) -> ([T; SAMPLES + 1], [T; SAMPLES + 1]) {
        let step = tau / T::of(SAMPLES as f64);
        let t: [T; SAMPLES + 1] = core::array::from_fn(|i| if i == SAMPLES { tau } else { step * T::of(i as f64) });
        let mut v = [T::zero(); SAMPLES + 1];
        for &c in self.c.iter().take(self.n + 1).rev() {
            for (v, &t) in v.iter_mut().zip(&t) {
                *v = *v * t + c;
            }
        }
        (t, v)
    }

    /// The first τ in (0, tau] where the polynomial, non-negative at 0, falls below zero.
    pub fn first_descent(&self, tau: T) -> Option<T> {
        let (t, v) = self.samples(tau);
        (1..=SAMPLES)
            .find(|&i| self.below(t[i], v[i]))
            .map(|i| self.boundary(t[i - 1], v[i - 1], t[i], v[i], |v| v < T::zero()))
    }

    /// The sign change of the polynomial between its ends 0 and `tau`, if their signs differ,
    /// located to about √ε·tau: enough for the extremum of its antiderivative, which is flat
    /// there (an error δ in τ changes the extreme value by O(δ²)). One change at most: `tau` is
    /// at most half a radian of the fastest mode, and the caller has screened for it.
    pub fn sign_change_within(&self, tau: T) -> Option<T> {
        let (v0, v1) = (self.c[0], self.eval(tau));
        ((v0 < T::zero()) != (v1 < T::zero())).then(|| self.sign_change(T::zero(), v0, tau, v1, tau * T::SQRT_EPS))
    }

    /// The sign change between `lo` and `hi` (values `v_lo`, `v_hi` of opposite signs) to
    /// within `tol`.
    fn sign_change(&self, mut lo: T, v_lo: T, mut hi: T, v_hi: T, tol: T) -> T {
        let neg_at_lo = v_lo < T::zero();
        let slope = self.slope();
        let mut t = secant(lo, v_lo, hi, v_hi);
        for _ in 0..NEWTON_STEPS + BISECTIONS {
            let (next, _) = self.narrow(&slope, t, &mut lo, &mut hi, |v| (v < T::zero()) != neg_at_lo);
            let moved = (next - t).abs();
            t = next;
            if moved <= tol || hi - lo <= tol {
                break;
            }
        }
        t
    }

    /// One Newton step from `t` kept inside the bracket [lo, hi], which `t` first narrows:
    /// the next point (the bracket's midpoint when Newton leaves it), and the slope at `t`.
    #[inline]
    fn narrow(&self, slope: &[T], t: T, lo: &mut T, hi: &mut T, crossed: impl Fn(T) -> bool) -> (T, T) {
        let (v, d) = (self.eval(t), horner(slope, self.n.saturating_sub(1), t));
        if crossed(v) {
            *hi = t;
        } else {
            *lo = t;
        }
        // Inclusive: a converged step lands on `t`, which is now an end of the bracket.
        let next = t - v / d;
        if next >= *lo && next <= *hi {
            (next, d)
        } else {
            ((*lo + *hi) * T::of(0.5), d)
        }
    }

    /// The coefficients of the derivative (degree n − 1, zeros after): computed once per root
    /// search, so that each Newton step is two plain Horner sums. Out of line: once per search.
    #[inline(never)]
    fn slope(&self) -> [T; MAX_TAYLOR_TERMS + 1] {
        core::array::from_fn(|k| {
            if k < self.n {
                self.coef(k + 1) * T::of((k + 1) as f64)
            } else {
                T::zero()
            }
        })
    }

    /// The boundary between `!crossed(p(lo))` and `crossed(p(hi))` (values `v_lo`, `v_hi`), to
    /// an ulp, or to the band where rounding decides the sign where that is wider: the
    /// smallest point found on the crossed side. Newton steps from the secant point, kept
    /// inside the bracket, find the root in a few evaluations; two probes a few ulps either
    /// side then tighten the bracket, and bisection (from wherever the bracket is) finishes it.
    fn boundary(&self, mut lo: T, v_lo: T, mut hi: T, v_hi: T, crossed: impl Fn(T) -> bool) -> T {
        let slope = self.slope();
        let mut t = secant(lo, v_lo, hi, v_hi);
        // Width of the rounding band about the root, 2ε·scale / |p'| (from the second
        // step on): where terms cancel (Fs − f_req near a touch) it spans many ulps of τ, and
        // Newton's steps and bisection inside it only chase rounding.
        let mut band = T::zero();
        for i in 0..NEWTON_STEPS {
            let (next, rate) = self.narrow(&slope, t, &mut lo, &mut hi, &crossed);
            if i == 1 {
                band = T::EPS * T::of(2.0) * self.scale(t) / rate.abs();
            }
            let step = (next - t).abs();
            t = next;
            if step <= T::EPS * T::of(4.0) * t.abs() || step <= band {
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
            if mid <= lo || mid >= hi || hi - lo <= band {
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
    fn sign_change_between_the_ends() {
        // (τ − 0.3)(τ + 0.7) = τ² + 0.4τ − 0.21: one change in (0, 1), none in (0, 0.2).
        let p = poly(&[-0.21, 0.4, 1.0]);
        let r = p.sign_change_within(1.0).unwrap();
        assert!((r - 0.3).abs() < 1e-12, "{r}");
        assert_eq!(p.sign_change_within(0.2), None);
    }
}
