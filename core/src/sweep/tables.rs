//! Runs of quiet steps. A sweep steps by the internal step h and reads a1 after each step, and
//! most steps cross nothing. One product of a taller matrix takes several of them at once:
//! - [`RUN`] steps in lanes: the state after each, the event quantity and its rate there
//!   (row groups of [`LANES`] values, lane k after k steps; lane 0: the run's start), and a1
//!   after each. The stepper screens all of them together, each as a quiet step.
//! - stuck, up to [`MAX_STUCK_RUN`] steps as one: the fastest motion left (the primary mass
//!   on k1 + k2, and the pulse) is slower than the one that sets h, so the quiet step's
//!   screens hold over the whole run at once; rows as a step's, over the run, then a1 after
//!   each step but the last. Where the stuck motion is not that slow, stuck steps go in lanes.

use crate::params::Configuration;
use crate::scalar::Real;
use crate::step_matrix::{StepMatrices, MOVING, QDOT_END, QDOT_START, Q_END, Q_START, ROWS};
use crate::stepper::tables::Tables;
use crate::system::{Family, Mode, System, N, ONE, V1};
use nalgebra::SMatrix;

/// Values per row group of a run in lanes: its start and the ends of its steps.
pub const LANES: usize = 8;
/// Internal steps in a run in lanes.
pub const RUN: usize = LANES - 1;
/// Row groups of a run in lanes after the moving states' (groups 0..MOVING, in the state's
/// order): the event quantity q and its rate q' (as in a step's product), then a1 (m/s²).
pub const GROUP_Q: usize = MOVING;
pub const GROUP_QDOT: usize = MOVING + 1;
pub const GROUP_A1: usize = MOVING + 2;
/// Rows of a run in lanes.
pub const LANE_ROWS: usize = (GROUP_A1 + 1) * LANES;
/// Internal steps in the longest stuck run.
pub const MAX_STUCK_RUN: usize = 3;
/// Rows of a stuck run's product: a step's, then a1 after each internal step but the last
/// (12: whole 256-bit vectors).
pub const STUCK_ROWS: usize = ROWS + MAX_STUCK_RUN - 1;
/// Row of a1 after the first internal step of a stuck run, m/s².
pub const A1_AFTER_FIRST: usize = ROWS;

/// A row functional ℓ·x + σF·`per_newton`: an event quantity, its rate or a1.
type Functional = ([f64; N], f64);

/// The runs of one simulator's system and internal step.
#[derive(Clone, Debug)]
pub(crate) struct Runs<T> {
    /// Both families' runs in lanes.
    pub lanes: StepMatrices<T, LANE_ROWS>,
    /// Internal steps in a stuck run (1: none; stuck steps go in lanes), and its stuck
    /// columns (the others unused).
    pub stuck_steps: usize,
    pub stuck: StepMatrices<T, STUCK_ROWS>,
    /// The length k·h of k internal steps, k = 0..=[`RUN`], as its value in T and that
    /// value's rounding (s): a run's time is one exact addition, not k of h.
    pub spans: [(T, T); LANES],
}

impl<T: Real> Runs<T> {
    /// Storage to configure in place: takes no run (a stuck run of one step is none, and
    /// every lane's product is zero).
    pub const OFF: Self = Runs {
        lanes: StepMatrices::ZERO,
        stuck_steps: 1,
        stuck: StepMatrices::ZERO,
        spans: [(T::ZERO, T::ZERO); LANES],
    };

    /// Sets the runs of `model` (a simulator's system and tables) at its current F (see
    /// [`Runs::set_friction`] for a new one), in place (the rows are some 11 KB).
    pub fn configure(&mut self, model: &System<T>, tables: &Tables<T>) {
        let row = |v: &[T; N]| -> [f64; N] { v.map(|v| v.as_f64()) };
        let a1 = |mode: Mode| -> [f64; N] { row(&model.a1_rows[mode.index()]) };
        let mut velocity = [0.0; N];
        velocity[model.fv] = 1.0;
        let fv_rate = core::array::from_fn(|j| model.a_free[(model.fv, j)].as_f64());
        let slip = [
            (velocity, 0.0),
            (fv_rate, -1.0 / model.fm.as_f64()),
            (a1(Mode::Free), model.a_slip_col[V1].as_f64()),
        ];
        let stick = [
            (row(&model.r_stick), 0.0),
            (row(&model.r_stick_dot), 0.0),
            (a1(Mode::Stick), 0.0),
        ];
        let runs = self;
        for (family, ls) in [(Family::Slip, &slip), (Family::Stick, &stick)] {
            let powers = powers::<LANES>(&tables.steps.increment(family));
            let column = |j, friction| lane_column(&powers, ls, j, friction, family);
            runs.lanes.set_columns(family, |j| column(j, false));
            if family == Family::Slip {
                runs.lanes.set_unit(&column(ONE, true));
            }
        }
        runs.stuck_steps = stuck_steps(model, tables.h);
        let stuck_powers = powers::<{ MAX_STUCK_RUN + 1 }>(&tables.steps.increment(Family::Stick));
        let stuck_column = |j| stuck_column(&stuck_powers[..=runs.stuck_steps], &stick, j);
        runs.stuck.set_columns(Family::Stick, stuck_column);
        let h = tables.h.as_f64();
        runs.spans = core::array::from_fn(|k| {
            // k·h = hi + lo exactly: fma gives the f64 product's rounding (none for a T = f32
            // step, whose 24 bits times k ≤ 7 fit in an f64).
            let hi = k as f64 * h;
            let lo = libm::fma(k as f64, h, -hi);
            let value = T::of(hi);
            (value, T::of((hi - value.as_f64()) + lo))
        });
        runs.set_friction(model.f_kin);
    }

    /// Sets the sliding modes' constant columns for the kinetic friction `f` (N).
    pub fn set_friction(&mut self, f: T) {
        self.lanes.set_friction(f);
    }
}

/// The steps of a stuck run: as many as fit in half a radian of the stuck motion's fastest
/// rate (the bound the internal step itself keeps to for the free motion).
fn stuck_steps<T: Real>(model: &System<T>, h: T) -> usize {
    let p = &model.params;
    // Stuck, the two-DOF design is the primary mass on k1 + k2; the single-DOF mass is held.
    let (w2, damping_rate) = match p.configuration {
        Configuration::TwoDof => ((p.k1 + p.k2) / p.m1, (p.c1 + p.c2) / p.m1),
        Configuration::SingleDof => (0.0, 0.0),
    };
    let rho = libm::sqrt(w2) + 2.0 * damping_rate + model.omega.as_f64();
    let fit = 0.5 / (rho * h.as_f64());
    if fit >= MAX_STUCK_RUN as f64 {
        MAX_STUCK_RUN
    } else {
        fit.max(1.0) as usize
    }
}

/// Φ(kh) = Φ(h)^k, k = 0..K, from the one-step increment `e` = Φ(h) − I.
fn powers<const K: usize>(e: &SMatrix<f64, N, N>) -> [SMatrix<f64, N, N>; K] {
    let step = e + SMatrix::<f64, N, N>::identity();
    let mut powers = [SMatrix::<f64, N, N>::identity(); K];
    for k in 1..K {
        powers[k] = powers[k - 1] * step;
    }
    powers
}

/// ℓ·x after Φ, column j, over Φ's moving rows (row ONE of Φ is that of I); for the
/// constant column (j = ONE) the friction part alone (`friction`: the sliding family's Φ
/// carries a unit friction force there) or the rest (the stuck mode's whole column; the free
/// mode's ℓ[ONE] alone).
fn through(l: &Functional, phi: &SMatrix<f64, N, N>, j: usize, friction: bool, family: Family) -> f64 {
    let moving = (0..MOVING).map(|i| l.0[i] * phi[(i, j)]).sum::<f64>();
    match (j == ONE, friction, family) {
        (false, ..) => moving,
        (true, true, _) => moving + l.1,
        (true, false, Family::Stick) => moving + l.0[ONE],
        (true, false, Family::Slip) => l.0[ONE],
    }
}

/// Column j of a run in lanes (see [`through`] for the constant column).
fn lane_column(
    powers: &[SMatrix<f64, N, N>; LANES],
    ls: &[Functional; 3],
    j: usize,
    friction: bool,
    family: Family,
) -> [f64; LANE_ROWS] {
    let mut col = [0.0; LANE_ROWS];
    for (k, phi) in powers.iter().enumerate() {
        for i in 0..MOVING {
            col[i * LANES + k] = if j == ONE && !friction && family == Family::Slip {
                0.0
            } else {
                phi[(i, j)]
            };
        }
        for (g, l) in ls.iter().enumerate() {
            col[(GROUP_Q + g) * LANES + k] = through(l, phi, j, friction, family);
        }
    }
    col
}

/// Column j of a stuck run's product over `powers` (Φ(0) to Φ(run)).
fn stuck_column(powers: &[SMatrix<f64, N, N>], ls: &[Functional; 3], j: usize) -> [f64; STUCK_ROWS] {
    let mut col = [0.0; STUCK_ROWS];
    let run = powers.len() - 1;
    let phi = &powers[run];
    for (i, c) in col.iter_mut().enumerate().take(MOVING) {
        *c = phi[(i, j)] - if i == j { 1.0 } else { 0.0 };
    }
    col[Q_END] = through(&ls[0], phi, j, false, Family::Stick);
    col[QDOT_END] = through(&ls[1], phi, j, false, Family::Stick);
    col[Q_START] = ls[0].0[j];
    col[QDOT_START] = ls[1].0[j];
    for (step, phi) in powers.iter().enumerate().take(run).skip(1) {
        col[A1_AFTER_FIRST + step - 1] = through(&ls[2], phi, j, false, Family::Stick);
    }
    col
}
