//! The paper's numerical model: the two-DOF isolator with Coulomb friction smoothed as
//! F·erf(a·v) (the paper's a = 1000 s/m is `isolator_cli::paper::published::PAPER_SMOOTHING`),
//! in base-relative coordinates y = [z1, z2, v1, v2] (m, m/s), one versed-sine pulse from
//! rest, for [`Dopri5`] (the paper's ode45).

use crate::dopri5::{Dopri5, Stats, System};
use isolator_core::Params;

#[derive(Clone, Copy, Debug)]
pub struct ErfModel {
    /// Masses (kg), stiffnesses (N/m), friction force F (N), smoothing a (s/m).
    m1: f64,
    m2: f64,
    k1: f64,
    k2: f64,
    f: f64,
    a: f64,
    /// Pulse: amplitude U (m), Ω (rad/s), acceleration amplitude (U/2)Ω² (m/s²), length T_p (s).
    u: f64,
    omega: f64,
    amp: f64,
    tp: f64,
}

impl ErfModel {
    /// The 2-DOF model of `p` (its masses, stiffnesses, F and pulse) with smoothing `a` (s/m).
    pub fn new(p: &Params, a: f64) -> Self {
        let tp = p.effective_pulse_duration();
        let omega = 2.0 * std::f64::consts::PI / tp;
        ErfModel {
            m1: p.m1,
            m2: p.m2,
            k1: p.k1,
            k2: p.k2,
            f: p.F,
            a,
            u: p.pulse_amplitude,
            omega,
            amp: 0.5 * p.pulse_amplitude * omega * omega,
            tp,
        }
    }

    /// The pulse length T_p, s.
    pub fn pulse_duration(&self) -> f64 {
        self.tp
    }

    /// `n` + 1 equally spaced times from 0 to T_p, s.
    pub fn output_times(&self, n: usize) -> Vec<f64> {
        (0..=n).map(|i| self.tp * i as f64 / n as f64).collect()
    }

    /// The base displacement U/2·(1 − cos Ωt) during the pulse, 0 after it, m.
    pub fn base(&self, t: f64) -> f64 {
        if t < self.tp {
            0.5 * self.u * (1.0 - (self.omega * t).cos())
        } else {
            0.0
        }
    }
}

impl System<4> for ErfModel {
    #[inline]
    fn derivative(&self, t: f64, y: &[f64; 4], in_pulse: bool) -> [f64; 4] {
        let ab = if in_pulse {
            self.amp * (self.omega * t).cos()
        } else {
            0.0
        };
        let spring = self.k2 * (y[0] - y[1]);
        let fr = self.f * libm::erf(self.a * y[3]);
        [
            y[2],
            y[3],
            -(self.k1 * y[0] + spring) / self.m1 - ab,
            (spring - fr) / self.m2 - ab,
        ]
    }

    /// The base acceleration jumps at the end of the pulse.
    fn kink(&self) -> Option<f64> {
        Some(self.tp)
    }
}

/// One run of the paper's method.
#[derive(Clone, Debug)]
pub struct ErfRun {
    /// Absolute displacements (x1, x2) at the output times, m.
    pub samples: Vec<(f64, f64)>,
    /// The largest |x1| over the accepted steps and outputs (what an ode45 user sees), m.
    pub peak_x1: f64,
    pub stats: Stats,
}

/// `model` from rest over [0, T_p] by Dormand–Prince 5(4), sampled at `times` (s).
pub fn run(model: &ErfModel, times: &[f64], integrator: Dopri5) -> ErfRun {
    let mut peak_x1: f64 = 0.0;
    let (ys, stats) = integrator.integrate(model, [0.0; 4], times, |t, y| {
        peak_x1 = peak_x1.max((y[0] + model.base(t)).abs());
    });
    let samples = times
        .iter()
        .zip(&ys)
        .map(|(&t, y)| (y[0] + model.base(t), y[1] + model.base(t)))
        .collect();
    ErfRun {
        samples,
        peak_x1,
        stats,
    }
}
