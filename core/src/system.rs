//! The physics: the state vector, the friction modes and the linear system of each.
//!
//! State x = [z1, z2, v1, v2, c, s, 1]: base-relative displacements (m) and velocities (m/s),
//! two harmonic states that generate the base acceleration a_b = amp·c exactly, and a constant
//! 1 that carries the friction force. Between transitions x' = A_mode x (eqs. 3.1, 4.1–4.2).
//! What a solver makes of these matrices (the flows over a step, their caches) is the
//! stepper's; nothing here depends on a step.

use crate::params::{Configuration, Excitation, FrictionLaw, ParamError, Params};
use crate::scalar::Real;
use nalgebra::{ArrayStorage, SMatrix, SVector};
use serde::{Deserialize, Serialize};

/// The state's length and the index of each of its components.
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
    /// Every mode, in the order of its discriminant (tables kept per mode).
    pub const ALL: [Mode; 4] = [Mode::Free, Mode::SlipPos, Mode::SlipNeg, Mode::Stick];

    /// Direction of sliding, +1 / −1, or 0.
    pub fn sigma<T: Real>(self) -> T {
        match self {
            Mode::SlipPos => T::one(),
            Mode::SlipNeg => -T::one(),
            _ => T::zero(),
        }
    }

    /// Position in [`Mode::ALL`] (tables kept per mode).
    #[inline(always)]
    pub(crate) fn index(self) -> usize {
        self as usize
    }

    #[inline(always)]
    pub(crate) fn family(self) -> Family {
        if self == Mode::Stick {
            Family::Stick
        } else {
            Family::Slip
        }
    }
}

/// The modes that share one system matrix: free and sliding (sliding only adds σF to the
/// constant column), and stuck (the friction DOF held).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Family {
    Slip,
    Stick,
}

impl Family {
    pub const ALL: [Family; 2] = [Family::Slip, Family::Stick];

    /// Position in [`Family::ALL`] (tables kept per family).
    #[inline(always)]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The mode whose constant column the family's tables hold (sliding's is derived).
    #[cfg(feature = "sweep")]
    pub fn base_mode(self) -> Mode {
        match self {
            Family::Slip => Mode::Free,
            Family::Stick => Mode::Stick,
        }
    }
}

/// The continuous-time system of validated parameters in f64: what the physics in `T`
/// ([`System`]) and the solver's flows are both built from, once per configuration.
pub(crate) struct ContinuousSystem {
    /// The free system's matrix (no friction).
    pub a: SMatrix<f64, N, N>,
    /// Index of the friction DOF's displacement (Z1 or Z2) and velocity, and its mass, kg.
    pub fz: usize,
    pub fv: usize,
    pub fm: f64,
    /// f_req = r·x, N, and its rate while stuck, N/s (see [`System::r_stick`]).
    pub r_stick: [f64; N],
    pub r_stick_dot: [f64; N],
    /// Pulse length T_p (s), Ω = 2π/T_p (rad/s), and a_b = amp·c (m/s²).
    pub tp: f64,
    pub omega: f64,
    pub amp: f64,
    /// Bound on the system's rates, 1/s: the fastest natural frequency, twice the fastest
    /// damping rate, and the pulse's Ω.
    pub rho: f64,
}

/// The terms of the bound on the system's rates ([`ContinuousSystem::rho`]).
pub(crate) struct Rates {
    /// The fastest undamped natural frequency, rad/s.
    pub natural: f64,
    /// The fastest damping rate (c1 + c2)/m, 1/s.
    pub damping: f64,
    /// The pulse's Ω = 2π/T_p, rad/s (0 for an external input).
    pub pulse: f64,
}

impl Rates {
    pub fn of(p: &Params) -> Self {
        let two = p.configuration == Configuration::TwoDof;
        let (_, w2max) = p.natural_frequencies_squared();
        let tp = p.effective_pulse_duration();
        Rates {
            natural: libm::sqrt(w2max.max(0.0)),
            damping: (p.c1 + p.c2) / if two { p.m1.min(p.m2) } else { p.m1 },
            pulse: if p.excitation == Excitation::VersedSine && tp > 0.0 {
                2.0 * core::f64::consts::PI / tp
            } else {
                0.0
            },
        }
    }

    /// ρ = natural + 2·damping + pulse, 1/s.
    pub fn bound(&self) -> f64 {
        self.natural + 2.0 * self.damping + self.pulse
    }
}

impl ContinuousSystem {
    pub fn of(p: &Params, rates: &Rates) -> Self {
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

        // f_req = m·(free acceleration of the friction DOF): its row of `a` times m.
        let mut r_stick: [f64; N] = core::array::from_fn(|j| a[(fv, j)] * fm);
        r_stick[fv] = 0.0; // v_j = 0 while stuck
        let held = |i: usize| i == fz || i == fv;
        let r_stick_dot: [f64; N] =
            core::array::from_fn(|j| (0..N).map(|i| if held(i) { 0.0 } else { r_stick[i] * a[(i, j)] }).sum());

        let rho = rates.bound();
        ContinuousSystem {
            a,
            fz,
            fv,
            fm,
            r_stick,
            r_stick_dot,
            tp,
            omega,
            amp,
            rho,
        }
    }

    /// Is state `i` held at zero rate while stuck (the friction DOF's displacement and velocity)?
    pub fn held(&self, i: usize) -> bool {
        i == self.fz || i == self.fv
    }

    /// The stuck system's matrix: the free one with the held rows zeroed.
    pub fn a_stick(&self, i: usize, j: usize) -> f64 {
        if self.held(i) {
            0.0
        } else {
            self.a[(i, j)]
        }
    }
}

/// The system of each mode in `T`, and the friction: everything that is physics, nothing that
/// depends on the solver's step.
#[derive(Clone, Debug)]
// The scalars the hot path reads first (see [`crate::Simulator`]'s layout), the matrices last.
#[repr(C)]
pub(crate) struct System<T: Real> {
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
    /// Coulomb friction acts as modes (exact law and F > 0).
    pub modes: bool,
    pub params: Params,
    /// Continuous-time matrices of the free and the stuck system. Sliding is the free system
    /// plus σ·F·`a_slip_col` in the constant column (so F can change without any exponential).
    pub a_free: Matrix<T>,
    pub a_stick: Matrix<T>,
    /// Constant column of A per newton of friction resisting positive slip, 1/kg.
    pub a_slip_col: [T; N],
    /// f_req = r·x: the friction force that keeps the friction DOF stuck, N
    /// (the same sign convention as the kinetic force σF).
    pub r_stick: [T; N],
    /// d(f_req)/dt = r_dot·x while stuck, N/s.
    pub r_stick_dot: [T; N],
    /// The absolute acceleration of mass 1 in each mode (by [`Mode::index`]) for the exact
    /// law: a1 = row·x, m/s² (the base acceleration and the friction folded in).
    pub a1_rows: [[T; N]; 4],
}

impl<T: Real> System<T> {
    /// No motion at all: zero rates, with [`Params::BLANK`] (storage to set in place).
    pub const BLANK: Self = System {
        fz: Z2,
        fv: V2,
        fm: T::ONE,
        f_kin: T::ZERO,
        f_static: T::ZERO,
        tp: T::ZERO,
        half_u: T::ZERO,
        omega: T::ZERO,
        amp: T::ZERO,
        modes: false,
        params: Params::BLANK,
        a_free: Matrix::from_array_storage(ArrayStorage([[T::ZERO; N]; N])),
        a_stick: Matrix::from_array_storage(ArrayStorage([[T::ZERO; N]; N])),
        a_slip_col: [T::ZERO; N],
        r_stick: [T::ZERO; N],
        r_stick_dot: [T::ZERO; N],
        a1_rows: [[T::ZERO; N]; 4],
    };

    /// Sets the system of validated `p`, whose continuous-time form is `c`, in place (no
    /// system-sized temporaries: the firmware's stack).
    pub fn set(&mut self, p: &Params, c: &ContinuousSystem) {
        self.params = *p;
        (self.fz, self.fv, self.fm) = (c.fz, c.fv, T::of(c.fm));
        self.tp = T::of(c.tp);
        self.half_u = T::of(0.5 * p.pulse_amplitude);
        self.omega = T::of(c.omega);
        self.amp = T::of(c.amp);
        for ((free, stick), &v) in self.a_free.iter_mut().zip(self.a_stick.iter_mut()).zip(c.a.iter()) {
            (*free, *stick) = (T::of(v), T::of(v));
        }
        for i in (0..N).filter(|&i| c.held(i)) {
            self.a_stick.row_mut(i).fill(T::zero());
        }
        self.a_slip_col = [T::zero(); N];
        self.a_slip_col[c.fv] = T::of(-1.0 / c.fm);
        self.r_stick = c.r_stick.map(T::of);
        self.r_stick_dot = c.r_stick_dot.map(T::of);
    }

    /// Changes the kinetic friction force F (N); on error nothing changes.
    pub fn set_friction(&mut self, f: f64) -> Result<(), ParamError> {
        let mut p = self.params;
        p.set("F", f)?;
        self.params = p;
        self.f_kin = T::of(f);
        self.f_static = T::of(p.static_friction());
        self.modes = p.friction_law == FrictionLaw::Coulomb && p.F > 0.0;
        self.set_a1_rows();
        Ok(())
    }

    /// [`System::a1_rows`] from the mode matrices: row V1 of A, plus the base acceleration
    /// amp·c (HC), plus the sliding friction (constant column). The base terms cancel exactly
    /// unless the mass is held.
    fn set_a1_rows(&mut self) {
        for mode in Mode::ALL {
            let mut row: [T; N] = core::array::from_fn(|j| self.matrix(mode.family())[(V1, j)]);
            row[HC] += self.amp;
            row[ONE] += self.a_slip_col[V1] * mode.sigma::<T>() * self.f_kin;
            self.a1_rows[mode.index()] = row;
        }
    }

    /// The family's matrix (without the sliding force).
    #[inline(always)]
    pub fn matrix(&self, family: Family) -> &Matrix<T> {
        match family {
            Family::Slip => &self.a_free,
            Family::Stick => &self.a_stick,
        }
    }

    /// The constant column of the mode's A: the sliding friction σF·`a_slip_col`, 1/s².
    #[inline(always)]
    pub fn friction_column(&self, mode: Mode) -> [T; N] {
        self.a_slip_col.map(|c| c * (mode.sigma::<T>() * self.f_kin))
    }

    /// Row `i` of the mode's A times x: the rate of state `i`.
    pub fn rate(&self, mode: Mode, i: usize, x: &Vector<T>) -> T {
        match mode {
            Mode::Stick => self.a_stick.row(i).transpose().dot(x),
            _ => self.a_free.row(i).transpose().dot(x) + self.a_slip_col[i] * mode.sigma::<T>() * self.f_kin,
        }
    }

    /// True when Coulomb friction acts as modes (exact law and F > 0).
    #[inline(always)]
    pub fn has_modes(&self) -> bool {
        self.modes
    }

    /// Is the base moved by the versed-sine pulse (else by the external input)?
    #[inline(always)]
    pub fn pulse(&self) -> bool {
        self.params.excitation == Excitation::VersedSine
    }

    /// Are there two degrees of freedom?
    #[inline(always)]
    pub fn two_dof(&self) -> bool {
        self.params.dofs() == 2
    }
}

/// a·b, as nalgebra's dot product (its order of operations, which every result depends on).
#[inline(always)]
pub(crate) fn dot<T: Real>(a: &[T; N], b: &[T; N]) -> T {
    Vector::from(*a).dot(&Vector::from(*b))
}

/// Largest rate (1/s) of a smoothed friction law: its slope F·a·(2/√π or 1) over the mass.
pub(crate) fn smoothed_stiffness(p: &Params) -> f64 {
    let m = if p.dofs() == 2 { p.m2 } else { p.m1 };
    let slope = match p.friction_law {
        FrictionLaw::Erf => 2.0 / libm::sqrt(core::f64::consts::PI),
        _ => 1.0,
    };
    p.F * p.smoothing * slope / m
}
