//! The smoothed friction laws F·erf(a·v) and F·tanh(a·v), for comparison with the exact law:
//! classical RK4 on the free system plus the smooth friction force, with sub-steps short
//! enough for the law's stiffness (at most [`MAX_RK4_SUBSTEPS`] per internal step).

use super::Simulator;
use crate::params::FrictionLaw;
use crate::scalar::Real;
use crate::system::{smoothed_stiffness, Vector, ONE};
use crate::work::MAX_RK4_SUBSTEPS;

impl<T: Real> Simulator<T> {
    /// Smoothed friction laws: classical RK4 with sub-steps short enough for their stiffness.
    // Out of line: its stages stay off the stack of the exact law's segments.
    #[inline(never)]
    pub(crate) fn rk4(&mut self, tau: T) {
        let m = &self.system;
        let stiff = smoothed_stiffness(&m.params);
        let n = libm::ceil(tau.as_f64() * stiff).clamp(1.0, MAX_RK4_SUBSTEPS);
        let hs = tau / T::of(n);
        let (fv, fm, fk) = (m.fv, m.fm, m.f_kin);
        let a_s = T::of(m.params.smoothing);
        let law = m.params.friction_law;
        let friction = move |v: T| -> T {
            let arg = a_s * v;
            fk * match law {
                FrictionLaw::Tanh => arg.tanh(),
                _ => arg.erf(),
            }
        };
        let a = m.a_free;
        // Derivative of the state and of the friction work.
        let f = |x: &Vector<T>| -> (Vector<T>, T) {
            let fr = friction(x[fv]);
            let mut d = a * x;
            d[fv] -= fr / fm;
            (d, fr * x[fv])
        };
        let two = T::of(2.0);
        let sixth = T::one() / T::of(6.0);
        for _ in 0..(n as u32) {
            let x0 = Vector::from(self.s.x);
            let (k1, w1) = f(&x0);
            let (k2, w2) = f(&(x0 + k1 * (hs / two)));
            let (k3, w3) = f(&(x0 + k2 * (hs / two)));
            let (k4, w4) = f(&(x0 + k3 * hs));
            let mut x1 = x0 + (k1 + k2 * two + k3 * two + k4) * (hs * sixth);
            x1[ONE] = T::one();
            self.s.dissipated += (w1 + w2 * two + w3 * two + w4) * (hs * sixth);
            self.accept(&x0.into(), &x1.into(), hs);
        }
    }
}
