//! The floating-point types the stepper runs in: `f64` on hosts and the Cortex-M7,
//! `f32` on the single-precision Cortex-M4F.

use nalgebra::RealField;

/// A scalar the stepper can run in. Set-up (matrix exponentials) always runs in `f64`;
/// only the per-step arithmetic uses `Self`.
pub trait Real: RealField + Copy + Default + core::fmt::Debug + 'static {
    /// Number of Taylor terms that bring the truncation error of the flow below this
    /// type's rounding for ρ·τ ≤ 1/2 (0.5^k/k! < ε/8).
    const TAYLOR_TERMS: usize;
    /// Machine epsilon, and about its square root (a power of two).
    const EPS: Self;
    const SQRT_EPS: Self;
    /// 64 ulps: the relative slack of a comparison with a value that carries rounding (a sum
    /// of steps, a bound on a polynomial), far more than that rounding.
    const SLACK: Self;
    /// 0 and 1 for constant expressions (`T::zero()` is not `const`).
    const ZERO: Self;
    const ONE: Self;
    /// k as `Self`, k = 0..=[`MAX_TAYLOR_TERMS`] (a polynomial's derivative: no conversion per
    /// term, which is a software one on the Cortex-M4F).
    const INTEGERS: [Self; MAX_TAYLOR_TERMS + 1];
    /// Largest finite value.
    const MAX: Self;
    /// Fastest rate ρ (1/s) of a system the stepper takes in this type: the Taylor terms of
    /// its flow, about ‖x‖·ρ^k/k!, stay finite up to one product past the last kept term with
    /// the state at the parameters' bound ([`crate::params::MAX_MAGNITUDE`]):
    /// ρ^(TAYLOR_TERMS+1)·MAX_MAGNITUDE/TAYLOR_TERMS! ≤ MAX (checked in the tests below).
    const MAX_RATE: f64;
    /// Name used by the firmware's Hello message and the CLI.
    const NAME: &'static str;
    fn of(x: f64) -> Self;
    fn as_f64(self) -> f64;
    fn erf(self) -> Self;
}

/// [`Real::INTEGERS`] for a float type.
macro_rules! integers {
    ($t:ty) => {{
        let mut k: [$t; MAX_TAYLOR_TERMS + 1] = [0.0; MAX_TAYLOR_TERMS + 1];
        let mut i = 0;
        while i <= MAX_TAYLOR_TERMS {
            k[i] = i as $t;
            i += 1;
        }
        k
    }};
}

impl Real for f64 {
    const TAYLOR_TERMS: usize = 18;
    const EPS: Self = f64::EPSILON;
    const SQRT_EPS: Self = 1.0 / 67_108_864.0; // 2^-26
    const SLACK: Self = 64.0 * f64::EPSILON;
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const INTEGERS: [Self; MAX_TAYLOR_TERMS + 1] = integers!(f64);
    const MAX: Self = f64::MAX;
    const MAX_RATE: f64 = 2e16;
    const NAME: &'static str = "f64";
    #[inline]
    fn of(x: f64) -> Self {
        x
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self
    }
    #[inline]
    fn erf(self) -> Self {
        libm::erf(self)
    }
}

impl Real for f32 {
    const TAYLOR_TERMS: usize = 10;
    const EPS: Self = f32::EPSILON;
    const SQRT_EPS: Self = 1.0 / 4096.0; // 2^-12
    const SLACK: Self = 64.0 * f32::EPSILON;
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const INTEGERS: [Self; MAX_TAYLOR_TERMS + 1] = integers!(f32);
    const MAX: Self = f32::MAX;
    const MAX_RATE: f64 = 1e3;
    const NAME: &'static str = "f32";
    #[inline]
    fn of(x: f64) -> Self {
        x as f32
    }
    #[inline]
    fn as_f64(self) -> f64 {
        self as f64
    }
    #[inline]
    fn erf(self) -> Self {
        libm::erff(self)
    }
}

/// Largest `TAYLOR_TERMS` of any implementation (sizes the stack arrays).
pub const MAX_TAYLOR_TERMS: usize = 18;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::MAX_MAGNITUDE;

    /// [`Real::MAX_RATE`] keeps the worst Taylor term finite, and is within a factor 2 of the
    /// fastest rate that does (not needlessly strict).
    fn check<T: Real>() {
        // In decades, so that no intermediate overflows.
        let log_factorial: f64 = (1..=T::TAYLOR_TERMS).map(|k| libm::log10(k as f64)).sum();
        let worst =
            |rate: f64| (T::TAYLOR_TERMS + 1) as f64 * libm::log10(rate) + libm::log10(MAX_MAGNITUDE) - log_factorial;
        let max = libm::log10(T::MAX.as_f64());
        assert!(worst(T::MAX_RATE) <= max, "{}", T::NAME);
        assert!(worst(2.0 * T::MAX_RATE) > max, "{}", T::NAME);
    }

    #[test]
    fn the_fastest_rate_keeps_the_taylor_terms_finite() {
        check::<f32>();
        check::<f64>();
    }
}
