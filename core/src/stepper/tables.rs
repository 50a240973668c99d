//! What the stepper precomputes from the system and its internal step: the internal step
//! itself, the exact flows over it as step products, the Taylor series' matrices and bounds,
//! and (feature `peak-rows`) the peak quantities' Taylor rows over a quiet step.

use crate::expm::expm_minus_identity_in_place;
use crate::params::ParamError;
use crate::scalar::Real;
#[cfg(feature = "peak-rows")]
use crate::scalar::MAX_TAYLOR_TERMS;
use crate::series::{self, Series};
use crate::step_matrix::StepMatrices;
use crate::stepper::MAX_TIME;
#[cfg(feature = "peak-rows")]
use crate::system::{dot, HC, HS, Z1, Z2};
use crate::system::{ContinuousSystem, Family, Matrix, Mode, System, N, ONE};
use crate::work::Work;
use nalgebra::{ArrayStorage, SMatrix};

/// The solver's caches for one system and internal step.
#[derive(Clone, Debug)]
// The scalars first (see [`crate::Simulator`]'s layout).
#[repr(C)]
pub(crate) struct Tables<T: Real> {
    /// The caller's step (s), and the internal step h that divides it evenly, s.
    pub step: T,
    pub h: T,
    /// Longest advance accepted in one call, s, within the work limit (units per call) it
    /// was configured with.
    pub longest_call: T,
    /// The latest time a [`crate::Simulator::step`] may start at, s: [`crate::MAX_TIME`] less
    /// the caller's step (the one bound `step` checks).
    pub last_step_start: T,
    pub work_limit: f64,
    /// The Taylor series' growth rates over the moving states for the free (and sliding) and
    /// the stuck system, 1/s, and its norm weights (see the `series` module).
    pub growth: [T; 2],
    pub taylor_weights: [T; N],
    /// The exact flows over `h` with their event quantities, as one product per step.
    pub steps: StepMatrices<T>,
    /// The squares of the free and the stuck matrix, 1/s² (the Taylor series takes two terms
    /// at a time: half the latency).
    pub a2: [Matrix<T>; 2],
    /// The Taylor coefficients of the peak quantities x1 and x2 (absolute) and x1 − x2 over
    /// a quiet step, per family and quantity: the k-th term (k ≥ 1) is
    /// Σ_j `peak_rows[family][quantity][j][k − 1]`·x_j, m/s^k, with the state's constant 1
    /// replaced by σF (the sliding force's term; see [`Tables::set_peak_rows`]). By state
    /// first, so that all terms come from one pass over the state (a column of terms per
    /// state). 6 KB in f64; without the feature a quiet step's peaks come from the series.
    #[cfg(feature = "peak-rows")]
    pub peak_rows: [[[[T; MAX_TAYLOR_TERMS]; N]; 3]; 2],
    /// How many of `peak_rows` a quiet step's peak search takes, per family: the fewest whose
    /// omitted rest over a step is below the series' floor (an eighth of an ulp of ‖x‖_D).
    #[cfg(feature = "peak-rows")]
    pub peak_terms: [usize; 2],
}

/// The exponentials Φ − I over one internal step: of the free system with a unit friction
/// force (resisting positive slip) in its constant column, and of the stuck system.
pub(crate) struct Flows {
    pub h: f64,
    pub slip_unit: SMatrix<f64, N, N>,
    pub stick: SMatrix<f64, N, N>,
}

impl Flows {
    pub const ZERO: Self = Flows {
        h: 0.0,
        slip_unit: SMatrix::from_array_storage(ArrayStorage([[0.0; N]; N])),
        stick: SMatrix::from_array_storage(ArrayStorage([[0.0; N]; N])),
    };

    /// The flows over the internal step `h` (s; [`Work::internal_step`](crate::Work)), in place
    /// (no copies of them: the firmware's stack).
    pub fn compute(&mut self, c: &ContinuousSystem, h: f64) -> Result<(), ParamError> {
        // Unit friction in the constant column: one exponential gives the free flow (the other
        // columns) and the friction column together.
        let mut work = [SMatrix::<f64, N, N>::zeros(); 2];
        let Flows { slip_unit, stick, .. } = self;
        slip_unit.copy_from(&c.a);
        slip_unit[(c.fv, ONE)] = -1.0 / c.fm;
        *slip_unit *= h;
        stick.copy_from(&c.a);
        for i in (0..N).filter(|&i| c.held(i)) {
            stick.row_mut(i).fill(0.0);
        }
        *stick *= h;
        if !(expm_minus_identity_in_place(slip_unit, &mut work) && expm_minus_identity_in_place(stick, &mut work)) {
            return Err(ParamError::BadStep { value: h });
        }
        self.h = h;
        Ok(())
    }
}

impl<T: Real> Tables<T> {
    /// Advances nothing, and no call may (`longest_call` = 0): storage to set in place.
    pub const BLANK: Self = Tables {
        step: T::ZERO,
        h: T::ZERO,
        longest_call: T::ZERO,
        last_step_start: T::ZERO,
        work_limit: 0.0,
        growth: [T::ZERO; 2],
        taylor_weights: [T::ONE; N],
        steps: StepMatrices::ZERO,
        a2: [Matrix::from_array_storage(ArrayStorage([[T::ZERO; N]; N])); 2],
        #[cfg(feature = "peak-rows")]
        peak_rows: [[[[T::ZERO; MAX_TAYLOR_TERMS]; N]; 3]; 2],
        #[cfg(feature = "peak-rows")]
        peak_terms: [T::TAYLOR_TERMS; 2],
    };

    /// Sets the tables of `system` (just set from `c`) for the caller's step (s) of `work` and
    /// the `flows` over its internal step, in place (no table-sized temporaries: the firmware's
    /// stack). The sliding modes' columns follow with [`Tables::set_friction`].
    pub fn set(&mut self, c: &ContinuousSystem, system: &System<T>, work: &Work, flows: &Flows, work_limit: f64) {
        let h_max = work.step;
        let h = flows.h;
        let a_fv: [f64; N] = core::array::from_fn(|j| c.a[(c.fv, j)]);
        self.steps.set_slip(&flows.slip_unit, c.fv, &a_fv, c.fm);
        self.steps.set_stick(&flows.stick, &c.r_stick, &c.r_stick_dot);
        self.step = T::of(h_max);
        self.h = T::of(h);
        self.longest_call = T::of(work.longest_call(work_limit));
        self.last_step_start = T::of(MAX_TIME - h_max);
        self.work_limit = work_limit;
        // Squares in f64, entry by entry (no matrix-sized temporaries: the firmware's stack).
        let [a2_free, a2_stick] = &mut self.a2;
        for i in 0..N {
            for j in 0..N {
                a2_free[(i, j)] = T::of((0..N).map(|l| c.a[(i, l)] * c.a[(l, j)]).sum());
                a2_stick[(i, j)] = T::of((0..N).map(|l| c.a_stick(i, l) * c.a_stick(l, j)).sum());
            }
        }
        self.taylor_weights = series::weights(series::velocity_scale(&system.a_free));
        for family in Family::ALL {
            self.growth[family.index()] = series::moving_norm(system.matrix(family), &self.taylor_weights);
        }
        #[cfg(feature = "peak-rows")]
        self.set_peak_rows(system);
    }

    /// Sets the sliding modes' constant columns for the kinetic friction `f` (N).
    pub fn set_friction(&mut self, f: T) {
        self.steps.set_friction(f);
    }

    /// The Taylor series of the mode's flow from `x` for |τ| ≤ `tau` (s), into `series`.
    pub fn expand(&self, system: &System<T>, series: &mut Series<T>, mode: Mode, x: &[T; N], tau: T) {
        let w = &self.taylor_weights;
        let [g_slip, g_stick] = self.growth;
        let [a2_slip, a2_stick] = &self.a2;
        // A call per family: the stuck one has no friction column to build (the firmware's stack).
        match mode.family() {
            Family::Stick => series.expand([&system.a_stick, a2_stick], &[T::zero(); N], g_stick, w, x, tau),
            Family::Slip => {
                let friction = system.friction_column(mode);
                series.expand([&system.a_free, a2_slip], &friction, g_slip, w, x, tau)
            }
        }
    }

    /// [`Tables::peak_rows`] from the mode matrices. A quantity c·x has the terms c·A^k x/k!;
    /// with B the matrix without its constant column (zero but for sliding) and w the sliding
    /// column per σF, A^k x = B^k x + σF·B^(k−1) w, so row k is c·B^k/k! with c·B^(k−1) w/k!
    /// in the constant slot. The base displacement is part of c: −(U/2)·c for the pulse (its
    /// constant U/2 has no later terms); for an external input, which c and s integrate to,
    /// (c/2)·τ² + (s/6)·τ³ (its velocity term comes from the state). In T, like the series.
    #[cfg(feature = "peak-rows")]
    fn set_peak_rows(&mut self, system: &System<T>) {
        let pulse = system.pulse();
        for family in Family::ALL {
            let a = system.matrix(family);
            let rows = &mut self.peak_rows[family.index()];
            for (q, rows) in rows.iter_mut().enumerate() {
                let mut c = [T::zero(); N];
                match q {
                    0 => c[Z1] = T::one(),
                    1 => c[Z2] = T::one(),
                    _ => (c[Z1], c[Z2]) = (T::one(), -T::one()),
                }
                if pulse && q < 2 {
                    c[HC] = -system.half_u;
                }
                for k in 0..T::TAYLOR_TERMS {
                    let inv = T::one() / T::of(k as f64 + 1.0);
                    let slip = match family {
                        Family::Slip => dot(&system.a_slip_col, &c) * inv,
                        Family::Stick => T::zero(),
                    };
                    c = core::array::from_fn(|j| (0..N).fold(T::zero(), |sum, l| sum + c[l] * a[(l, j)]) * inv);
                    let mut row = c;
                    row[ONE] = slip;
                    // The external base's terms (c/2)·τ² and (s/6)·τ³: in the row, not carried on.
                    match (pulse || q == 2, k + 1) {
                        (false, 2) => row[HC] += T::of(0.5),
                        (false, 3) => row[HS] += T::of(1.0 / 6.0),
                        _ => {}
                    }
                    for (column, r) in rows.iter_mut().zip(row) {
                        column[k] = r;
                    }
                }
            }
            let slip = |i: usize| match family {
                Family::Slip => system.a_slip_col[i].as_f64(),
                Family::Stick => 0.0,
            };
            self.peak_terms[family.index()] = peak_terms(rows, a, slip, &self.taylor_weights, self.h.as_f64());
        }
    }
}

/// The fewest terms of a family's peak `rows` (see [`Tables::peak_rows`]) that leave out less
/// than an eighth of an ulp of ‖x‖_D over a step of `h` (s): with d_j = 1/`weights`_j, term k
/// of a quantity is at most r_k·‖x‖_D, r_k = Σ_j |row_k,j|·d_j·h^k (the largest over the
/// quantities); past the last row, r_(k+1) ≤ r_k·ν/(k+1) with ν = G·h and G the scaled
/// growth max_i Σ_j |B_ij|·w_i/w_j of the rows' recurrence row_(k+1) = row_k·B/(k+1) (B: the
/// mode's `a` with the sliding column `slip` per σF as its constant column), so that rest is
/// below r_K·ν/(K+1−ν).
#[cfg(feature = "peak-rows")]
fn peak_terms<T: Real>(
    rows: &[[[T; MAX_TAYLOR_TERMS]; N]; 3],
    a: &Matrix<T>,
    slip: impl Fn(usize) -> f64,
    weights: &[T; N],
    h: f64,
) -> usize {
    let terms = T::TAYLOR_TERMS;
    let w = |j: usize| weights[j].as_f64();
    let b = |i: usize, j: usize| if j == ONE { slip(i) } else { a[(i, j)].as_f64() };
    let growth = (0..ONE)
        .map(|i| (0..N).map(|j| b(i, j).abs() * w(i) / w(j)).sum::<f64>())
        .fold(0.0, f64::max);
    let r = |k: usize| {
        let size = |q: &[[T; MAX_TAYLOR_TERMS]; N]| (0..N).map(|j| q[j][k - 1].as_f64().abs() / w(j)).sum::<f64>();
        rows.iter().map(size).fold(0.0, f64::max) * libm::pow(h, k as f64)
    };
    let (nu, floor) = (growth * h, T::EPS.as_f64() / 8.0);
    let beyond = terms as f64 + 1.0 - nu;
    if !(beyond > 0.0) {
        return terms;
    }
    let (mut n, mut rest) = (terms, r(terms) * nu / beyond);
    while n > 1 && rest + r(n) <= floor {
        rest += r(n);
        n -= 1;
    }
    if rest <= floor {
        n
    } else {
        terms
    }
}
