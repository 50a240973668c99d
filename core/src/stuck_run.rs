//! Runs of stuck steps. While the friction mass is stuck, the fastest motion left (the primary
//! mass on k1 + k2, and the pulse) is slower than the one that sets the internal step h, so the
//! quiet step's screens hold over several internal steps at once: a sweep then takes up to
//! [`MAX_RUN`] of them by one product, which also gives a1 after each of them.

use crate::model::{Mode, Model, N};
use crate::params::Configuration;
use crate::scalar::Real;
use crate::step_matrix::{StepMatrices, MAX_RUN, RUN_ROWS};
use nalgebra::SMatrix;

/// The stuck flow over a run of `multiple` internal steps.
#[derive(Clone, Debug)]
pub struct StuckRun<T> {
    /// Internal steps per run; 1: no runs.
    pub multiple: usize,
    /// The stuck mode's columns: Φ_stick(multiple·h) − I, f_req and its rate at both ends,
    /// then a1 after each internal step but the last.
    pub steps: StepMatrices<T, RUN_ROWS>,
}

impl<T: Real> StuckRun<T> {
    pub const OFF: Self = StuckRun {
        multiple: 1,
        steps: StepMatrices::ZERO,
    };

    /// The runs of `model`: as many internal steps as fit in half a radian of the stuck motion's
    /// fastest rate (the bound the internal step itself keeps to for the free motion).
    pub fn new(model: &Model<T>) -> Self {
        let p = &model.params;
        // Stuck, the two-DOF design is the primary mass on k1 + k2; the single-DOF mass is held.
        let (w2, damping_rate) = match p.configuration {
            Configuration::TwoDof => ((p.k1 + p.k2) / p.m1, (p.c1 + p.c2) / p.m1),
            Configuration::SingleDof => (0.0, 0.0),
        };
        let rho = libm::sqrt(w2) + 2.0 * damping_rate + model.omega.as_f64();
        let fit = 0.5 / (rho * model.h.as_f64());
        let multiple = if fit >= MAX_RUN as f64 {
            MAX_RUN
        } else {
            fit.max(1.0) as usize
        };
        if multiple == 1 {
            return Self::OFF;
        }
        // Φ(jh) = Φ(h)^j from the one-step product's columns.
        let step = model.steps.stick_increment() + SMatrix::<f64, N, N>::identity();
        let mut power = step;
        let mut a1_after = [[0.0; N]; MAX_RUN - 1];
        let a1_row = SMatrix::<f64, 1, N>::from_fn(|_, j| model.a1_rows[Mode::Stick as usize][j].as_f64());
        for row in a1_after.iter_mut().take(multiple - 1) {
            let l = a1_row * power;
            *row = core::array::from_fn(|j| l[j]);
            power *= step;
        }
        // Row ONE of Φ is that of I: the increment's is zero, as the product expects.
        power -= SMatrix::<f64, N, N>::identity();
        let to_f64 = |v: &nalgebra::SVector<T, N>| -> [f64; N] { core::array::from_fn(|j| v[j].as_f64()) };
        let mut run = Self::OFF;
        run.multiple = multiple;
        run.steps.set_stick(
            &power,
            &to_f64(&model.r_stick),
            &to_f64(&model.r_stick_dot),
            &a1_after[..multiple - 1],
        );
        run
    }
}
