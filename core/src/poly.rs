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

/// The sample points of a root search and a polynomial's sums there (see [`Poly::samples`]).
pub struct Samples<T: Real> {
    t: [T; SAMPLES + 1],
    tail: [T; SAMPLES + 1],
}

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
/// time is the chain's latency). Coefficients past the slice count as zero. Inlined with the
/// feature `inline-hot`; else out of line (the firmware's flash).
#[cfg_attr(not(feature = "inline-hot"), inline(never))]
#[cfg_attr(feature = "inline-hot", inline)]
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

    /// Writes the derivative's coefficients into `d` (not their magnitudes: its root search,
    /// [`Self::sign_change_within`], needs none).
    pub fn derivative_into(&self, d: &mut Self) {
        d.n = self.n.saturating_sub(1);
        self.slope_into(&mut d.c);
    }

    /// A value `v` at `t` is "below zero" only beyond its own rounding error, so that a touch
    /// of zero (a double root) does not invent a crossing.
    fn below(&self, t: T, v: T) -> bool {
        // The scale only matters for a negative value (the rare case).
        v < T::zero() && v < -(T::EPS * T::of(32.0) * self.scale(t))
    }

    /// The sample points 0, tau/8, …, tau and there the sums c[2] + c[3] t + … + c[n] t^(n−2)
    /// (one Horner pass for all of them: independent chains, side by side). A polynomial's
    /// values follow as (tail·t + c[1])·t + c[0], bit for bit its own Horner sum; so does
    /// that of the polynomial with the same c[2..] negated (the stuck margins), from −tail.
    #[inline]
    pub fn samples(&self, tau: T) -> Samples<T> {
        let step = tau / T::of(SAMPLES as f64);
        let t: [T; SAMPLES + 1] = core::array::from_fn(|i| if i == SAMPLES { tau } else { step * T::of(i as f64) });
        let mut tail = [T::zero(); SAMPLES + 1];
        for &c in self.c.iter().take(self.n + 1).skip(2).rev() {
            for (v, &t) in tail.iter_mut().zip(&t) {
                *v = *v * t + c;
            }
        }
        Samples { t, tail }
    }

    /// The first τ in (0, tau] where the polynomial, non-negative at 0, falls below zero.
    pub fn first_descent(&self, tau: T) -> Option<T> {
        self.first_descent_in(&self.samples(tau), T::one())
    }

    /// [`Self::first_descent`] from shared `samples`, of this polynomial whose terms from c[2]
    /// on are `sign` (±1) times those the samples were taken of.
    // Out of line: one copy for the three call sites, and its frame off the caller's.
    #[inline(never)]
    pub fn first_descent_in(&self, samples: &Samples<T>, sign: T) -> Option<T> {
        let (t, tail) = (&samples.t, &samples.tail);
        let c1 = if self.n >= 1 { self.c[1] } else { T::zero() };
        let v: [T; SAMPLES + 1] = core::array::from_fn(|i| (sign * tail[i] * t[i] + c1) * t[i] + self.c[0]);
        (1..=SAMPLES)
            .find(|&i| self.below(t[i], v[i]))
            .map(|i| self.boundary(t[i - 1], v[i - 1], t[i], v[i], |v| v < T::zero()))
    }

    /// The sign change of the polynomial between its ends 0 and `tau`, if their signs differ,
    /// located to about √ε·tau: enough for the extremum of its antiderivative, which is flat
    /// there (an error δ in τ changes the extreme value by O(δ²)). One change at most: `tau` is
    /// at most half a radian of the fastest mode, and the caller has screened for it.
    ///
    /// Exact zeros at 0 (a run's first step from rest) are divided out, p(t)/t^m: the same
    /// roots inside, and Newton's steps no longer crawl towards the multiple root at 0.
    pub fn sign_change_within(&self, tau: T) -> Option<T> {
        let n = self.n.min(MAX_TAYLOR_TERMS);
        let zeros = self.c.iter().take(n).take_while(|&&c| c == T::zero()).count();
        // p(t)/t^m at 0 and at tau: the signs of p just after 0 and at tau.
        let v0 = self.c.get(zeros).copied().unwrap_or(T::zero());
        let v1 = (0..zeros).fold(self.eval(tau), |v, _| v / tau);
        ((v0 < T::zero()) != (v1 < T::zero()))
            .then(|| self.sign_change(T::zero(), v0, tau, v1, tau * T::SQRT_EPS, T::of(zeros as f64)))
    }

    /// The sign change between `lo` and `hi` (values `v_lo`, `v_hi` of opposite signs) to
    /// within `tol`, of p(t)/t^`zeros` (whose sign for t > 0 is p's).
    fn sign_change(&self, mut lo: T, v_lo: T, mut hi: T, v_hi: T, tol: T, zeros: T) -> T {
        let neg_at_lo = v_lo < T::zero();
        let slope = self.slope();
        let mut t = secant(lo, v_lo, hi, v_hi);
        for _ in 0..NEWTON_STEPS + BISECTIONS {
            let crossed = |v: T| (v < T::zero()) != neg_at_lo;
            let (next, _) = self.narrow(&slope, t, &mut lo, &mut hi, zeros, crossed);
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
    /// The step is that of p(t)/t^`zeros`: p/(p' − zeros·p/t).
    #[inline]
    fn narrow(&self, slope: &[T], t: T, lo: &mut T, hi: &mut T, zeros: T, crossed: impl Fn(T) -> bool) -> (T, T) {
        let (v, mut d) = (self.eval(t), horner(slope, self.n.saturating_sub(1), t));
        if zeros > T::zero() {
            d -= zeros * v / t;
        }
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

    /// Writes the coefficients of the derivative into `d` (degree n − 1; zeros after, as the
    /// coefficients past n are): a fixed length per type, which vectorises. Out of line: once
    /// per root search.
    #[inline(never)]
    fn slope_into(&self, d: &mut [T; MAX_TAYLOR_TERMS + 1]) {
        for k in 0..T::TAYLOR_TERMS {
            d[k] = self.c[k + 1] * T::INTEGERS[k + 1];
        }
    }

    /// The derivative's coefficients (zeros past degree n − 1).
    #[inline(always)]
    fn slope(&self) -> [T; MAX_TAYLOR_TERMS + 1] {
        let mut d = [T::zero(); MAX_TAYLOR_TERMS + 1];
        self.slope_into(&mut d);
        d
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
            let (next, rate) = self.narrow(&slope, t, &mut lo, &mut hi, T::zero(), &crossed);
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

    #[test]
    fn zeros_at_the_start_are_divided_out() {
        // t²(t − 0.3) = t³ − 0.3t²: the double root at 0 is not a change; the one at 0.3 is,
        // found in a few Newton steps as for a simple root.
        let p = poly(&[0.0, 0.0, -0.3, 1.0]);
        let r = p.sign_change_within(1.0).unwrap();
        assert!((r - 0.3).abs() < 1e-12, "{r}");
        assert_eq!(p.sign_change_within(0.25), None);
    }
}
