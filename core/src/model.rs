//! The linear system of each friction mode and its exact transition matrices.
//!
//! State x = [z1, z2, v1, v2, c, s, 1]: base-relative displacements (m) and velocities (m/s),
//! two harmonic states that generate the base acceleration a_b = amp·c exactly, and a constant
//! 1 that carries the friction force. Between transitions x' = A_mode x, so one step is
//! x(t+h) = Φ_mode x(t) with Φ_mode = exp(A_mode h), computed once per parameter set.

use crate::expm::expm_minus_identity_in_place;
use crate::params::{Configuration, Excitation, FrictionLaw, ParamError, Params};
use crate::scalar::Real;
#[cfg(not(target_os = "none"))]
use crate::scalar::MAX_TAYLOR_TERMS;
use crate::series::{self, Series};
use crate::step_matrix::StepMatrices;
use nalgebra::{ArrayStorage, SMatrix, SVector};
use serde::{Deserialize, Serialize};

pub const N: usize = 7;
pub const Z1: usize = 0;
pub const Z2: usize = 1;
pub const V1: usize = 2;
pub const V2: usize = 3;
/// Harmonic state c: a_b = amp·c (pulse: cos Ωt; external: the held/ramped a_in).
pub const HC: usize = 4;
/// Harmonic state s (pulse: sin Ωt; external: slope of a_in, m/s³).
pub const HS: usize = 5;
pub const ONE: usize = 6;

pub type Vector<T> = SVector<T, N>;
pub type Matrix<T> = SMatrix<T, N, N>;

/// What the friction interface is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    /// No Coulomb friction acts as a mode (F = 0, or a smoothed law).
    Free,
    /// Sliding with positive relative velocity (friction force on the mass −F).
    SlipPos,
    /// Sliding with negative relative velocity (friction force on the mass +F).
    SlipNeg,
    /// Stuck to the base: the friction force holds the mass, |f| ≤ Fs.
    Stick,
}

impl Mode {
    /// Direction of sliding, +1 / −1, or 0.
    pub fn sigma<T: Real>(self) -> T {
        match self {
            Mode::SlipPos => T::one(),
            Mode::SlipNeg => -T::one(),
            _ => T::zero(),
        }
    }
}

/// Everything the stepper needs, precomputed from [`Params`] and the internal step.
#[derive(Clone, Debug)]
pub struct Model<T: Real> {
    pub params: Params,
    /// Index of the friction DOF's displacement (Z1 or Z2); its velocity is `fv`.
    pub fz: usize,
    pub fv: usize,
    /// Mass of the friction DOF, kg.
    pub fm: T,
    /// Kinetic and static friction, N.
    pub f_kin: T,
    pub f_static: T,
    /// Pulse length, s, and half its displacement amplitude U/2, m, and Ω = 2π/T_p, rad/s.
    pub tp: T,
    pub half_u: T,
    pub omega: T,
    /// Acceleration amplitude: a_b = amp·c, m/s² (1 for external excitation).
    pub amp: T,
    /// The caller's step (s), and the internal step h that divides it evenly, s, and the bound ρ on
    /// the system's rates used to choose h, 1/s.
    pub step: T,
    pub h: T,
    /// Longest advance accepted in one call, s (see [`crate::MAX_INTERNAL_STEPS_PER_CALL`]).
    pub longest_call: T,
    pub rho: f64,
    /// Continuous-time matrices of the free and the stuck system. Sliding is the free system
    /// plus σ·F·`a_slip_col` in the constant column (so F can change without any exponential).
    pub a_free: Matrix<T>,
    pub a_stick: Matrix<T>,
    /// The Taylor series' norm weights and its growth rates over the moving states for the
    /// free (and sliding) and the stuck system, 1/s (see the `series` module).
    pub taylor_weights: [T; N],
    pub growth_free: T,
    pub growth_stick: T,
    /// Constant column of A per newton of friction resisting positive slip, 1/kg.
    pub a_slip_col: Vector<T>,
    /// The exact flows over `h` with their event quantities, as one product per step.
    pub steps: StepMatrices<T>,
    /// f_req = r·x: the friction force that keeps the friction DOF stuck, N
    /// (the same sign convention as the kinetic force σF).
    pub r_stick: Vector<T>,
    /// d(f_req)/dt = r_dot·x while stuck, N/s.
    pub r_stick_dot: Vector<T>,
    /// Coulomb friction acts as modes (exact law and F > 0).
    pub modes: bool,
    /// The absolute acceleration of mass 1 in each mode (in `Mode`'s order) for the exact law:
    /// a1 = row·x, m/s² (the base acceleration and the friction folded in).
    pub a1_rows: [[T; N]; 4],
    /// The squares of `a_free` and `a_stick`, 1/s² (the Taylor series takes two terms at a
    /// time: half the latency).
    pub a2_free: Matrix<T>,
    pub a2_stick: Matrix<T>,
    /// The Taylor coefficients of the peak quantities x1 and x2 (absolute) and x1 − x2 over
    /// a quiet step, per family (free and sliding, then stuck) and quantity: the k-th term
    /// (k ≥ 1) is Σ_j `peak_rows[family][quantity][j][k − 1]`·x_j, m/s^k, with the state's
    /// constant 1 replaced by σF (the sliding force's term; see [`Model::configure`]). By state
    /// first, so that all terms come from one pass over the state (a column of terms per
    /// state). Host only: the firmware's flash would hold a copy of them in [`Model::BLANK`];
    /// it takes the series.
    #[cfg(not(target_os = "none"))]
    pub peak_rows: [[[[T; MAX_TAYLOR_TERMS]; N]; 3]; 2],
    /// How many of `peak_rows` a quiet step's peak search takes, per family: the fewest whose
    /// omitted rest over a step is below the series' floor (an eighth of an ulp of ‖x‖_D).
    #[cfg(not(target_os = "none"))]
    pub peak_terms: [usize; 2],
}

impl<T: Real> Model<T> {
    /// A model that advances nothing: zero rates, and no call may advance it
    /// (`longest_call` = 0), with [`Params::BLANK`]. Storage to [`Model::configure`] in place; a
    /// constant, so that a static can be initialised from it without a copy on the stack.
    pub const BLANK: Self = Model {
        params: Params::BLANK,
        fz: Z2,
        fv: V2,
        fm: T::ONE,
        f_kin: T::ZERO,
        f_static: T::ZERO,
        tp: T::ZERO,
        half_u: T::ZERO,
        omega: T::ZERO,
        amp: T::ZERO,
        step: T::ZERO,
        h: T::ZERO,
        longest_call: T::ZERO,
        rho: 0.0,
        a_free: Matrix::from_array_storage(ArrayStorage([[T::ZERO; N]; N])),
        a_stick: Matrix::from_array_storage(ArrayStorage([[T::ZERO; N]; N])),
        taylor_weights: [T::ONE; N],
        growth_free: T::ZERO,
        growth_stick: T::ZERO,
        a_slip_col: Vector::from_array_storage(ArrayStorage([[T::ZERO; N]; 1])),
        steps: StepMatrices::ZERO,
        r_stick: Vector::from_array_storage(ArrayStorage([[T::ZERO; N]; 1])),
        r_stick_dot: Vector::from_array_storage(ArrayStorage([[T::ZERO; N]; 1])),
        modes: false,
        a1_rows: [[T::ZERO; N]; 4],
        a2_free: Matrix::from_array_storage(ArrayStorage([[T::ZERO; N]; N])),
        a2_stick: Matrix::from_array_storage(ArrayStorage([[T::ZERO; N]; N])),
        #[cfg(not(target_os = "none"))]
        peak_rows: [[[[T::ZERO; MAX_TAYLOR_TERMS]; N]; 3]; 2],
        #[cfg(not(target_os = "none"))]
        peak_terms: [T::TAYLOR_TERMS; 2],
    };

    /// Validates `params` and precomputes the flows for an internal step no longer than
    /// `h_max` (s) nor the automatic bound, in place (no model-sized temporaries: the firmware's
    /// stack). On error the model is unchanged.
    pub fn configure(&mut self, params: &Params, h_max: f64) -> Result<(), ParamError> {
        params.validate()?;
        if !(h_max.is_finite() && h_max > 0.0) {
            return Err(ParamError::BadStep { value: h_max });
        }
        let p = *params;
        let two = p.configuration == Configuration::TwoDof;
        let (fz, fv, fm) = if two { (Z2, V2, p.m2) } else { (Z1, V1, p.m1) };
        let tp = p.effective_pulse_duration();
        let pulse = p.excitation == Excitation::VersedSine;
        let omega = if pulse && tp > 0.0 {
            2.0 * core::f64::consts::PI / tp
        } else {
            0.0
        };
        let amp = if pulse {
            0.5 * p.pulse_amplitude * omega * omega
        } else {
            1.0
        };

        // Free dynamics (no friction): M z'' + C z' + K z = −M 1 a_b.
        let mut a = SMatrix::<f64, N, N>::zeros();
        a[(Z1, V1)] = 1.0;
        a[(V1, Z1)] = -(p.k1 + if two { p.k2 } else { 0.0 }) / p.m1;
        a[(V1, V1)] = -(p.c1 + if two { p.c2 } else { 0.0 }) / p.m1;
        a[(V1, HC)] = -amp;
        if two {
            a[(Z2, V2)] = 1.0;
            a[(V1, Z2)] = p.k2 / p.m1;
            a[(V1, V2)] = p.c2 / p.m1;
            a[(V2, Z1)] = p.k2 / p.m2;
            a[(V2, Z2)] = -p.k2 / p.m2;
            a[(V2, V1)] = p.c2 / p.m2;
            a[(V2, V2)] = -p.c2 / p.m2;
            a[(V2, HC)] = -amp;
        }
        if pulse {
            // c' = −Ω s, s' = Ω c: (c, s) = (cos Ωt, sin Ωt).
            a[(HC, HS)] = -omega;
            a[(HS, HC)] = omega;
        } else {
            // c' = s, s' = 0: a_in ramps linearly over a step.
            a[(HC, HS)] = 1.0;
        }

        // Stick: the friction DOF's velocity and acceleration are held at zero (the free
        // matrix with rows fz, fv zeroed; built where needed, not kept: the firmware's stack).
        let held = |i: usize| i == fz || i == fv;
        // f_req = m·(free acceleration of the friction DOF): its row of `a` times m.
        let a_fv: [f64; N] = core::array::from_fn(|j| a[(fv, j)]);
        let mut r_stick: [f64; N] = a_fv.map(|v| v * fm);
        r_stick[fv] = 0.0; // v_j = 0 while stuck
        let r_stick_dot: [f64; N] =
            core::array::from_fn(|j| (0..N).map(|i| if held(i) { 0.0 } else { r_stick[i] * a[(i, j)] }).sum());

        // Internal step: half a radian of the fastest rate, so that event checks by Hermite
        // cubics and the Taylor series of the flow are both reliable.
        let (_, w2max) = p.natural_frequencies_squared();
        let damping_rate = (p.c1 + p.c2) / if two { p.m1.min(p.m2) } else { p.m1 };
        let rho = libm::sqrt(w2max.max(0.0)) + 2.0 * damping_rate + omega;
        let h_auto = if rho > 0.0 { 0.5 / rho } else { f64::INFINITY };
        let mut h = h_max.min(h_auto);
        if p.max_internal_step > 0.0 {
            h = h.min(p.max_internal_step);
        }
        let steps = libm::ceil(h_max / h).max(1.0);
        if !(steps <= crate::stepper::MAX_INTERNAL_STEPS_PER_CALL) {
            return Err(ParamError::BadStep { value: h_max });
        }
        let h = h_max / steps;
        let stiffness = smoothed_stiffness(&p);
        let limit = crate::stepper::MAX_RK4_SUBSTEPS;
        if p.friction_law != FrictionLaw::Coulomb && !(h * stiffness <= limit) {
            return Err(ParamError::TooStiff { stiffness, step: h, limit });
        }

        // Unit friction (+1 N resisting positive slip) in the constant column: one exponential
        // gives the free flow (the other columns) and the friction column together.
        let bad = ParamError::BadStep { value: h };
        let mut work = [SMatrix::<f64, N, N>::zeros(); 2];
        let mut e_unit = a;
        e_unit[(fv, ONE)] = -1.0 / fm;
        e_unit *= h;
        let mut e_stick = a;
        for i in (0..N).filter(|&i| held(i)) {
            e_stick.row_mut(i).fill(0.0);
        }
        e_stick *= h;
        if !(expm_minus_identity_in_place(&mut e_unit, &mut work)
            && expm_minus_identity_in_place(&mut e_stick, &mut work))
        {
            return Err(bad);
        }

        // Validated and computed: from here on nothing fails.
        self.steps.set_slip(&e_unit, fv, &a_fv, fm);
        self.steps.set_stick(&e_stick, &r_stick, &r_stick_dot);
        self.params = p;
        (self.fz, self.fv, self.fm) = (fz, fv, T::of(fm));
        self.tp = T::of(tp);
        self.half_u = T::of(0.5 * p.pulse_amplitude);
        self.omega = T::of(omega);
        self.amp = T::of(amp);
        self.step = T::of(h_max);
        self.h = T::of(h);
        self.longest_call = T::of(h * crate::stepper::MAX_INTERNAL_STEPS_PER_CALL);
        self.rho = rho;
        for ((free, stick), &v) in self.a_free.iter_mut().zip(self.a_stick.iter_mut()).zip(a.iter()) {
            (*free, *stick) = (T::of(v), T::of(v));
        }
        for i in (0..N).filter(|&i| held(i)) {
            self.a_stick.row_mut(i).fill(T::zero());
        }
        // Squares in f64, entry by entry (no matrix-sized temporaries: the firmware's stack).
        let a_stick = |i: usize, j: usize| if held(i) { 0.0 } else { a[(i, j)] };
        for i in 0..N {
            for j in 0..N {
                self.a2_free[(i, j)] = T::of((0..N).map(|l| a[(i, l)] * a[(l, j)]).sum());
                self.a2_stick[(i, j)] = T::of((0..N).map(|l| a_stick(i, l) * a_stick(l, j)).sum());
            }
        }
        self.taylor_weights = series::weights(series::velocity_scale(&self.a_free));
        self.growth_free = series::moving_norm(&self.a_free, &self.taylor_weights);
        self.growth_stick = series::moving_norm(&self.a_stick, &self.taylor_weights);
        self.a_slip_col = Vector::zeros();
        self.a_slip_col[fv] = T::of(-1.0 / fm);
        #[cfg(not(target_os = "none"))]
        self.set_peak_rows();
        self.r_stick = Vector::from(r_stick.map(T::of));
        self.r_stick_dot = Vector::from(r_stick_dot.map(T::of));
        self.set_friction(p.F)
    }

    /// Changes the kinetic friction force F (N) without recomputing any exponential:
    /// the slip flows depend on F only through their constant column.
    pub fn set_friction(&mut self, f: f64) -> Result<(), ParamError> {
        let mut p = self.params;
        p.set("F", f)?;
        self.params = p;
        self.f_kin = T::of(f);
        self.f_static = T::of(p.static_friction());
        self.steps.set_friction(self.f_kin);
        self.modes = p.friction_law == FrictionLaw::Coulomb && p.F > 0.0;
        self.set_a1_rows();
        Ok(())
    }

    /// [`Model::peak_rows`] from the mode matrices. A quantity c·x has the terms c·A^k x/k!;
    /// with B the matrix without its constant column (zero but for sliding) and w the sliding
    /// column per σF, A^k x = B^k x + σF·B^(k−1) w, so row k is c·B^k/k! with c·B^(k−1) w/k!
    /// in the constant slot. The base displacement is part of c: −(U/2)·c for the pulse (its
    /// constant U/2 has no later terms); for an external input, which c and s integrate to,
    /// (c/2)·τ² + (s/6)·τ³ (its velocity term comes from the state). In T, like the series.
    #[cfg(not(target_os = "none"))]
    fn set_peak_rows(&mut self) {
        let pulse = self.params.excitation == Excitation::VersedSine;
        for (family, rows) in self.peak_rows.iter_mut().enumerate() {
            let a = if family == 1 { &self.a_stick } else { &self.a_free };
            for (q, rows) in rows.iter_mut().enumerate() {
                let mut c = [T::zero(); N];
                match q {
                    0 => c[Z1] = T::one(),
                    1 => c[Z2] = T::one(),
                    _ => (c[Z1], c[Z2]) = (T::one(), -T::one()),
                }
                if pulse && q < 2 {
                    c[HC] = -self.half_u;
                }
                for k in 0..T::TAYLOR_TERMS {
                    let inv = T::one() / T::of(k as f64 + 1.0);
                    let slip = if family == 0 {
                        self.a_slip_col.dot(&Vector::from(c)) * inv
                    } else {
                        T::zero()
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
            let slip = |i: usize| if family == 0 { self.a_slip_col[i].as_f64() } else { 0.0 };
            self.peak_terms[family] = peak_terms(rows, a, slip, &self.taylor_weights, self.h.as_f64());
        }
    }

    /// [`Model::a1_rows`] from the mode matrices: row V1 of A, plus the base acceleration
    /// amp·c (HC), plus the sliding friction (constant column). The base terms cancel exactly
    /// unless the mass is held.
    fn set_a1_rows(&mut self) {
        for (k, mode) in [Mode::Free, Mode::SlipPos, Mode::SlipNeg, Mode::Stick]
            .into_iter()
            .enumerate()
        {
            let a = if mode == Mode::Stick {
                &self.a_stick
            } else {
                &self.a_free
            };
            let mut row: [T; N] = core::array::from_fn(|j| a[(V1, j)]);
            row[HC] += self.amp;
            row[ONE] += self.a_slip_col[V1] * mode.sigma::<T>() * self.f_kin;
            self.a1_rows[k] = row;
        }
    }

    /// The Taylor series of the mode's flow from `x` for |τ| ≤ `tau` (s), into `series`.
    pub fn expand(&self, series: &mut Series<T>, mode: Mode, x: &[T; N], tau: T) {
        let w = &self.taylor_weights;
        match mode {
            Mode::Stick => series.expand(
                [&self.a_stick, &self.a2_stick],
                &[T::zero(); N],
                self.growth_stick,
                w,
                x,
                tau,
            ),
            _ => {
                let friction = self.a_slip_col.data.0[0].map(|c| c * (mode.sigma::<T>() * self.f_kin));
                series.expand([&self.a_free, &self.a2_free], &friction, self.growth_free, w, x, tau)
            }
        }
    }

    /// Row `i` of the mode's A times x: the rate of state `i`.
    pub fn rate(&self, mode: Mode, i: usize, x: &Vector<T>) -> T {
        match mode {
            Mode::Stick => self.a_stick.row(i).transpose().dot(x),
            _ => self.a_free.row(i).transpose().dot(x) + self.a_slip_col[i] * mode.sigma::<T>() * self.f_kin,
        }
    }

    /// True when Coulomb friction acts as modes (exact law and F > 0).
    pub fn has_modes(&self) -> bool {
        self.modes
    }
}

/// The fewest terms of a family's peak `rows` (see [`Model::peak_rows`]) that leave out less
/// than an eighth of an ulp of ‖x‖_D over a step of `h` (s): with d_j = 1/`weights`_j, term k
/// of a quantity is at most r_k·‖x‖_D, r_k = Σ_j |row_k,j|·d_j·h^k (the largest over the
/// quantities); past the last row, r_(k+1) ≤ r_k·ν/(k+1) with ν = G·h and G the scaled
/// growth max_i Σ_j |B_ij|·w_i/w_j of the rows' recurrence row_(k+1) = row_k·B/(k+1) (B: the
/// mode's `a` with the sliding column `slip` per σF as its constant column), so that rest is
/// below r_K·ν/(K+1−ν).
#[cfg(not(target_os = "none"))]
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

/// Largest rate (1/s) of the smoothed friction law: its slope F·a·(2/√π or 1) over the mass.
pub(crate) fn smoothed_stiffness(p: &Params) -> f64 {
    let m = if p.dofs() == 2 { p.m2 } else { p.m1 };
    let slope = match p.friction_law {
        FrictionLaw::Erf => 2.0 / libm::sqrt(core::f64::consts::PI),
        _ => 1.0,
    };
    p.F * p.smoothing * slope / m
}
