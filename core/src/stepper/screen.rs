//! The quiet-step screen: can a whole internal step be taken by one matrix–vector product?
//! Yes when, from the product's state and event quantity at both ends, it provably crosses no
//! transition and passes no running peak. Most steps are quiet.

use super::Simulator;
use crate::params::FrictionLaw;
use crate::scalar::Real;
use crate::step_matrix::{MOVING, QDOT_END, QDOT_START, Q_END, Q_START};
use crate::system::{Mode, HS, N, V1, V2, Z1, Z2};

/// What [`Simulator::try_quiet_step`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Quiet {
    /// Not one whole internal step that the quiet path may take (no attempt made).
    NotApplicable,
    /// Attempted: a transition or a new peak may fall inside; nothing changed.
    Refused,
    Taken,
}

/// The Hermite cubic through a step's ends rises at most this far above its larger end per
/// τ·(|d0| + |d1|) (4/27 = 0.148 rounded up), and its value is within [`CUBIC_MARGIN`] of
/// the sampled function.
const HERMITE_SLOPE_BOUND: f64 = 0.15;
const _: () = assert!(HERMITE_SLOPE_BOUND >= 4.0 / 27.0);
/// The cubic's interpolation-error margin per τ·(|d0| + |d1|): tau is at most half a radian
/// of the fastest mode, so the quartic remainder is far smaller.
const CUBIC_MARGIN: f64 = 0.02;
/// [`clear_of_zero`]'s factor: at least [`HERMITE_SLOPE_BOUND`] + [`CUBIC_MARGIN`].
const CLEAR_FACTOR: f64 = 0.17;
const _: () = assert!(HERMITE_SLOPE_BOUND + CUBIC_MARGIN <= CLEAR_FACTOR);
/// The bulge of [`Simulator::peaks_in_reach`]'s screen per τ·(|v0| + |v1|).
const BULGE: f64 = 0.25;

/// The smaller and the larger of two values: one instruction each (`f64::min` and `max` also
/// sort out NaN, which the hot path never sees: every input is validated finite).
#[inline(always)]
pub(crate) fn lesser<T: Real>(a: T, b: T) -> T {
    if b < a {
        b
    } else {
        a
    }
}

#[inline(always)]
pub(crate) fn greater<T: Real>(a: T, b: T) -> T {
    if b > a {
        b
    } else {
        a
    }
}

/// Could a function with values g0, g1 and slopes d0, d1 at the ends of [0, tau] reach zero
/// inside? Checks the Hermite cubic with a margin for its interpolation error.
#[inline(always)]
pub(crate) fn may_reach_zero<T: Real>(g0: T, d0: T, g1: T, d1: T, tau: T) -> bool {
    if clear_of_zero(g0, d0, g1, d1, tau) {
        return false;
    }
    g1 <= T::zero() || g0 < T::zero() || cubic_reaches_margin(g0, d0 * tau, g1, d1 * tau)
}

/// [`may_reach_zero`]'s fast test, the common case: no sampling needed. The Hermite basis
/// functions of the slopes are at most 4/27 in magnitude, so the cubic stays above
/// min(g0, g1) − [`HERMITE_SLOPE_BOUND`]·(|m0| + |m1|), and its margin is
/// [`CUBIC_MARGIN`]·(|m0| + |m1|). (An end at or below zero fails this test.)
#[inline(always)]
pub(crate) fn clear_of_zero<T: Real>(g0: T, d0: T, g1: T, d1: T, tau: T) -> bool {
    lesser(g0, g1) > (d0.abs() + d1.abs()) * tau * T::of(CLEAR_FACTOR)
}

/// [`Simulator::peaks_in_reach`]'s test for a quantity whose rate turns within `tau` (s): do
/// its larger end |q| and the bulge 0.25·τ·(|d0| + |d1|) reach `peak`?
#[inline(always)]
pub(crate) fn bulge_reaches<T: Real>(q0: T, d0: T, q1: T, d1: T, tau: T, peak: T) -> bool {
    greater(q0.abs(), q1.abs()) + tau * (d0.abs() + d1.abs()) * T::of(BULGE) >= peak
}

/// Samples the Hermite cubic with end values g0, g1 and scaled slopes m0, m1 for a value within
/// its error margin [`CUBIC_MARGIN`]·(|m0| + |m1|) of zero.
#[cold]
#[inline(never)]
fn cubic_reaches_margin<T: Real>(g0: T, m0: T, g1: T, m1: T) -> bool {
    let margin = (m0.abs() + m1.abs()) * T::of(CUBIC_MARGIN);
    let c2 = T::of(3.0) * (g1 - g0) - T::of(2.0) * m0 - m1;
    let c3 = T::of(2.0) * (g0 - g1) + m0 + m1;
    [0.125, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875].iter().any(|&th| {
        let th = T::of(th);
        g0 + th * (m0 + th * (c2 + th * c3)) <= margin
    })
}

impl<T: Real> Simulator<T> {
    /// The common case: a call of exactly one internal step `dt` (s) that provably crosses
    /// nothing, taken by one matrix–vector product. Says whether it was tried and taken.
    #[inline(always)]
    pub(crate) fn try_quiet_step(&mut self, dt: T) -> Quiet {
        if !(dt == self.tables.h && dt > T::zero() && self.quiet_applies(dt)) {
            return Quiet::NotApplicable;
        }
        if !self.quiet_step(self.system.has_modes()) {
            return Quiet::Refused;
        }
        // One whole internal step: its event window opened and closed with no events.
        self.s.window_events = 0;
        self.add_time(dt);
        Quiet::Taken
    }

    /// The pulse, or an external input held since the last step (no ramp to follow).
    #[inline]
    pub(crate) fn input_held(&self) -> bool {
        self.system.pulse() || self.s.x[HS] == T::zero()
    }

    /// May a stretch of `span` (s) from now be taken as one product? Not right after a
    /// transition, nor inside an event window, nor for a smoothed law, nor across the pulse end.
    #[inline]
    fn quiet_applies(&self, span: T) -> bool {
        self.quiet_mode() && self.before_pulse_end(span)
    }

    /// [`Self::quiet_applies`] but for the pulse end.
    #[inline(always)]
    pub(crate) fn quiet_mode(&self) -> bool {
        let s = &self.s;
        !s.just_switched && s.window_left <= T::zero() && self.system.params.friction_law == FrictionLaw::Coulomb
    }

    /// Does `span` (s) from now end before the pulse does (or is the pulse over)?
    #[inline(always)]
    pub(crate) fn before_pulse_end(&self, span: T) -> bool {
        let s = &self.s;
        !(s.pulse_active && self.ends_within((self.system.tp - s.t) + s.t_lost, span))
    }

    /// Takes a whole internal step by the step product if it provably crosses no transition
    /// (judged from the event quantity and its rate at both ends, when `watch`) and no new peak.
    #[inline]
    pub(crate) fn quiet_step(&mut self, watch: bool) -> bool {
        let (x0, h, mode) = (&self.s.x, self.tables.h, self.s.mode);
        let y = self.tables.steps.product(mode, x0);
        let x1: [T; N] = core::array::from_fn(|i| if i < MOVING { x0[i] + y[i] } else { x0[i] });
        let ends = ((x0, [y[Q_START], y[QDOT_START]]), (&x1, [y[Q_END], y[QDOT_END]]));
        if watch && self.may_transition(ends.0, ends.1, h) {
            return false;
        }
        self.accept_quiet(y[self.system.fz], &x1);
        true
    }

    /// Could the mode's event quantity reach zero within `tau` (s) from state `x0` to `x1`,
    /// given its values and rates [q, q'] at both ends (a product's event rows)? Sliding: the
    /// slip velocity σ·v_j (the states' own, as the step takes them); stuck: Fs ∓ f_req.
    #[inline(always)]
    pub(crate) fn may_transition(
        &self,
        (x0, [q0, d0]): (&[T; N], [T; 2]),
        (x1, [q1, d1]): (&[T; N], [T; 2]),
        tau: T,
    ) -> bool {
        match self.s.mode {
            Mode::SlipPos | Mode::SlipNeg => {
                let (sg, fv) = (self.s.mode.sigma::<T>(), self.system.fv);
                may_reach_zero(sg * x0[fv], sg * d0, sg * x1[fv], sg * d1, tau)
            }
            Mode::Stick => {
                let fs = self.system.f_static;
                may_reach_zero(fs - q0, -d0, fs - q1, -d1, tau) || may_reach_zero(fs + q0, d0, fs + q1, d1, tau)
            }
            Mode::Free => false,
        }
    }

    /// Which of |x1|, |x2| and |x1 − x2| could reach beyond its running peak inside the step?
    /// Only one whose velocity changes sign, and only if the larger end value plus a bulge
    /// of [`BULGE`]·τ·(|v0| + |v1|) reaches the peak. The Hermite cubic through the ends rises
    /// at most 4/27·τ·(|v0| + |v1|) above its larger end (its slope basis functions), 0.148; a
    /// motion of rates up to ω over τ ≤ 0.5/ω, at most tan(ωτ/4)/(2ωτ) ≤ 0.128 (the top
    /// frequency's extremum mid-step, the worst case found by search over sums of modes).
    #[inline(always)]
    pub(crate) fn peaks_in_reach(&self, x0: &[T; N], x1: &[T; N], tau: T, base: [(T, T); 2]) -> [bool; 3] {
        let [(u0, vb0), (u1, vb1)] = base;
        let beyond = |q0: T, d0: T, q1: T, d1: T, peak: T| {
            ((d0 < T::zero()) != (d1 < T::zero())) && bulge_reaches(q0, d0, q1, d1, tau, peak)
        };
        let p = &self.s.peak;
        let two = self.system.two_dof();
        [
            beyond(x0[Z1] + u0, x0[V1] + vb0, x1[Z1] + u1, x1[V1] + vb1, p[0]),
            two && beyond(x0[Z2] + u0, x0[V2] + vb0, x1[Z2] + u1, x1[V2] + vb1, p[1]),
            two && beyond(x0[Z1] - x0[Z2], x0[V1] - x0[V2], x1[Z1] - x1[Z2], x1[V1] - x1[V2], p[2]),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A cubic's dip below its ends, which the fast test must leave to the sampling.
    #[test]
    fn the_fast_test_covers_the_cubics_dip_and_its_margin() {
        // A cubic from 1 to 1 whose slopes both dip by m: its minimum is 1 − m/4, and the
        // test may only clear it while that minimum stays above the margin.
        for m in [0.1, 1.0, 4.0, 5.0, 6.0, 100.0] {
            let (g, d, tau) = (1.0_f64, m, 1.0);
            let min = g - m / 4.0;
            if clear_of_zero(g, -d, g, d, tau) {
                assert!(
                    min > CUBIC_MARGIN * 2.0 * m,
                    "m = {m}: cleared, but the cubic dips to {min}"
                );
            }
        }
        // The bound itself: cleared just above 0.17·(|d0| + |d1|)·τ, not at it.
        let (d, tau) = (1.0_f64, 0.5);
        let edge = CLEAR_FACTOR * 2.0 * d * tau;
        assert!(clear_of_zero(edge * 1.000001, d, edge * 2.0, d, tau));
        assert!(!clear_of_zero(edge, d, edge * 2.0, d, tau));
    }

    #[test]
    fn a_zero_is_found_where_the_function_crosses_and_not_where_it_stays_clear() {
        // sin on [0.1, π − 0.1]: positive throughout, but its ends come close to zero.
        let (a, b) = (0.1_f64, core::f64::consts::PI - 0.1);
        let tau = b - a;
        assert!(!may_reach_zero(
            libm::sin(a) + 0.5,
            libm::cos(a),
            libm::sin(b) + 0.5,
            libm::cos(b),
            tau
        ));
        // Crossing: an end below zero, or both ends positive with a dip between.
        assert!(may_reach_zero(1.0_f64, -1.0, -0.1, -1.0, 1.0));
        assert!(may_reach_zero(0.05_f64, -1.0, 0.05, 1.0, 1.0));
        // An end exactly at zero always counts.
        assert!(may_reach_zero(1.0_f64, -1.0, 0.0, 0.0, 1.0));
        // f32 agrees.
        assert!(may_reach_zero(0.05_f32, -1.0, 0.05, 1.0, 1.0));
    }

    #[test]
    fn the_bulge_reaches_a_peak_only_within_a_quarter_of_the_step_times_the_rates() {
        let (q, d, tau) = (1.0_f64, 2.0, 0.1);
        let bulge = BULGE * tau * (2.0 * d);
        assert!(bulge_reaches(q, d, -q, -d, tau, q + bulge));
        assert!(!bulge_reaches(q, d, -q, -d, tau, q + bulge * 1.001));
        // The larger end counts, whatever its sign.
        assert!(bulge_reaches(0.5_f64, 0.0, -3.0, 0.0, tau, 3.0));
        // The screen's claim: an extremum of a sinusoid of rate ω within a step τ ≤ 0.5/ω rises
        // at most 0.128·τ·(|v0| + |v1|) above its larger end.
        let w = 1.0_f64;
        let tau = 0.5 / w;
        for k in 0..=100 {
            let t0 = -tau * k as f64 / 100.0;
            let (q0, q1) = (libm::cos(w * t0), libm::cos(w * (t0 + tau)));
            let (v0, v1) = (-w * libm::sin(w * t0), -w * libm::sin(w * (t0 + tau)));
            if (v0 < 0.0) != (v1 < 0.0) {
                assert!(bulge_reaches(q0, v0, q1, v1, tau, 1.0), "t0 = {t0}");
            }
        }
    }
}
