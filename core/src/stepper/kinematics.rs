//! The motion of the base, and the forces and accelerations of the outputs.

use super::Simulator;
use crate::params::{Excitation, FrictionLaw};
use crate::scalar::Real;
use crate::system::{dot, Mode, Vector, HC, HS, N};

impl<T: Real> Simulator<T> {
    /// Base displacement (m), velocity (m/s) and acceleration (m/s²) now.
    #[inline]
    pub(crate) fn base(&self) -> (T, T, T) {
        let (m, x) = (&self.system, &self.s.x);
        match m.params.excitation {
            Excitation::VersedSine if self.s.pulse_active => {
                (m.half_u * (T::one() - x[HC]), m.half_u * m.omega * x[HS], m.amp * x[HC])
            }
            Excitation::VersedSine => (T::zero(), T::zero(), T::zero()),
            Excitation::External => (self.s.ub, self.s.vb, x[HC]),
        }
    }

    /// Base displacement (m) and velocity (m/s) at the start of a segment and at its end after `tau`.
    #[inline(always)]
    pub(crate) fn base_motion(&self, x0: &[T; N], x1: &[T; N], tau: T) -> [(T, T); 2] {
        if !self.system.pulse() {
            return [(self.s.ub, self.s.vb), self.base_at(x0, (x1[HC], x1[HS]), tau)];
        }
        [
            self.base_at(x0, (x0[HC], x0[HS]), T::zero()),
            self.base_at(x0, (x1[HC], x1[HS]), tau),
        ]
    }

    /// Base displacement (m) and velocity (m/s) `t` (s) into a segment that starts at `x0`,
    /// where the pulse's harmonic states are (c, s): the pulse's from them; an external
    /// input's from its value and ramp at the start (x0's c and s) and the base at the start.
    #[inline(always)]
    pub(crate) fn base_at(&self, x0: &[T; N], (c, s): (T, T), t: T) -> (T, T) {
        match self.system.params.excitation {
            Excitation::VersedSine if self.s.pulse_active => {
                let (hu, w) = (self.system.half_u, self.system.omega);
                (hu * (T::one() - c), hu * w * s)
            }
            Excitation::VersedSine => (T::zero(), T::zero()),
            Excitation::External => {
                let (c, s, half) = (x0[HC], x0[HS], T::of(0.5));
                let (ub, vb) = (self.s.ub, self.s.vb);
                (
                    ub + t * (vb + t * (c * half + s * t / T::of(6.0))),
                    vb + t * (c + s * t * half),
                )
            }
        }
    }

    /// Friction force on the friction mass now, N.
    #[inline]
    pub(crate) fn friction_force(&self) -> T {
        let (m, x) = (&self.system, &self.s.x);
        match self.s.mode {
            Mode::SlipPos => -m.f_kin,
            Mode::SlipNeg => m.f_kin,
            Mode::Stick => -dot(&m.r_stick, x),
            Mode::Free if m.params.friction_law != FrictionLaw::Coulomb => {
                let arg = T::of(m.params.smoothing) * x[m.fv];
                -m.f_kin
                    * if m.params.friction_law == FrictionLaw::Tanh {
                        arg.tanh()
                    } else {
                        arg.erf()
                    }
            }
            Mode::Free => T::zero(),
        }
    }

    /// Absolute acceleration (m/s²) of the DOF whose velocity is state `v`, given the base
    /// acceleration `ab` and the friction force.
    #[inline]
    pub(crate) fn acceleration(&self, v: usize, ab: T, friction: T) -> T {
        let m = &self.system;
        let a = m.rate(self.s.mode, v, &Vector::from(self.s.x)) + ab;
        // The mode matrix holds no friction for the smoothed laws: add it.
        if m.params.friction_law != FrictionLaw::Coulomb && v == m.fv {
            a + friction / m.fm
        } else {
            a
        }
    }
}
