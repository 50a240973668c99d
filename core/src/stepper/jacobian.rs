//! Model Exchange's exact Jacobian: the partial derivatives of the state derivatives and the
//! outputs with respect to the continuous states and the inputs, in the current mode.
//!
//! Within a mode the rates and outputs are linear in the states and the base acceleration
//! (the mode matrices), and affine in the kinetic friction force; only a smoothed law's force
//! F·g(a·v) and the friction work's rate −f·v are not, and their slopes are analytic. So the
//! Jacobian is exact, and it is the derivative of [`Simulator::derivatives`] and
//! [`Simulator::outputs`] as they compute, with the mode held: what an importer's Newton
//! iteration or sensitivity analysis needs between events.

use super::continuous::{BASE_V, BASE_X, FRICTION_WORK, RELATIVE, STATE_COUNT};
use super::Simulator;
use crate::outputs::OUTPUTS;
use crate::params::FrictionLaw;
use crate::scalar::Real;
use crate::system::{Mode, HC, V1, V2, Z1, Z2};
use nalgebra::{RowSVector, SMatrix};

/// The knowns, in the order of the Jacobian's columns: the continuous states, the base
/// acceleration input a_in (m/s², only with the external excitation) and the kinetic friction
/// force F (N) the simulator runs with.
pub const KNOWNS: [&str; KNOWN_COUNT] = ["z1", "z2", "w1", "w2", "base_x", "base_v", "friction_work", "a_in", "F"];

/// Number of knowns ([`KNOWNS`]).
pub const KNOWN_COUNT: usize = STATE_COUNT + 2;

/// Column of the base acceleration input a_in.
pub const KNOWN_A_IN: usize = STATE_COUNT;

/// Column of the kinetic friction force F.
pub const KNOWN_FRICTION: usize = STATE_COUNT + 1;

/// One row: the partial derivatives of one unknown with respect to the knowns.
type Row<T> = RowSVector<T, KNOWN_COUNT>;

/// ∂(unknown)/∂(known) in the current mode, the columns in the order of [`KNOWNS`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Jacobian<T: Real> {
    /// Of the state derivatives ([`Simulator::derivatives`]), in the order of the states.
    pub rates: SMatrix<T, STATE_COUNT, KNOWN_COUNT>,
    /// Of the outputs ([`Simulator::outputs`]), in the order of [`OUTPUTS`]. The peaks, the
    /// stuck flag and the event count change only at accepted points and events: rows of 0.
    pub outputs: SMatrix<T, { OUTPUTS.len() }, KNOWN_COUNT>,
}

impl<T: Real> Simulator<T> {
    /// The exact Jacobian of the rates and outputs now, with the mode held ([`Jacobian`]).
    pub fn jacobian(&self) -> Jacobian<T> {
        let m = &self.system;
        let e = |c: usize| {
            let mut row = Row::<T>::zeros();
            row[c] = T::one();
            row
        };
        let zero = Row::<T>::zeros();
        let external = !m.pulse();
        let coulomb = m.params.friction_law == FrictionLaw::Coulomb;
        let mode = self.s.mode;
        let a = m.matrix(mode.family());
        let friction = self.friction_force();
        let d_friction = self.friction_slope();

        // The relative motion: the mode matrix's rows (and a smoothed law's force).
        let motion = |i: usize| {
            let mut row = zero;
            for (c, &j) in RELATIVE.iter().enumerate() {
                row[c] = a[(i, j)];
            }
            if external {
                row[KNOWN_A_IN] = a[(i, HC)];
            }
            if coulomb {
                row[KNOWN_FRICTION] = m.a_slip_col[i] * mode.sigma::<T>();
            } else if i == m.fv {
                row += d_friction / m.fm;
            }
            row
        };
        let (base_x, base_v, base_a) = if external {
            (e(BASE_X), e(BASE_V), e(KNOWN_A_IN))
        } else {
            // The pulse is a function of time.
            (zero, zero, zero)
        };
        // The first four states are the stepper's Z1, Z2, V1, V2 in place ([`RELATIVE`]).
        let rates: [Row<T>; STATE_COUNT] = [
            motion(RELATIVE[0]),
            motion(RELATIVE[1]),
            motion(RELATIVE[2]),
            motion(RELATIVE[3]),
            base_v,
            base_a,
            // −f·v of the friction mass's relative velocity.
            -(d_friction * self.s.x[m.fv]) - e(m.fv) * friction,
        ];

        let (k1, c1) = (T::of(m.params.k1), T::of(m.params.c1));
        let mass2 = |row: Row<T>| if m.two_dof() { row } else { zero };
        let outputs: [Row<T>; OUTPUTS.len()] = [
            base_x,
            base_v,
            base_a,
            e(Z1) + base_x,
            e(V1) + base_v,
            rates[V1] + base_a,
            mass2(e(Z2) + base_x),
            mass2(e(V2) + base_v),
            mass2(rates[V2] + base_a),
            d_friction,
            zero,
            zero,
            zero,
            e(FRICTION_WORK),
            zero,
            e(Z1) * k1 + e(V1) * c1 - d_friction,
        ];
        Jacobian {
            rates: SMatrix::from_rows(&rates),
            outputs: SMatrix::from_rows(&outputs),
        }
    }

    /// ∂(friction force on the friction mass)/∂(knowns), N per unit of each.
    fn friction_slope(&self) -> Row<T> {
        let (m, mut row) = (&self.system, Row::<T>::zeros());
        match self.s.mode {
            Mode::SlipPos | Mode::SlipNeg => row[KNOWN_FRICTION] = -self.s.mode.sigma::<T>(),
            // f = −f_req = −r·x (r holds no friction, and the held velocity's entry is 0).
            Mode::Stick => {
                for (c, &j) in RELATIVE.iter().enumerate() {
                    row[c] = -m.r_stick[j];
                }
                if !m.pulse() {
                    row[KNOWN_A_IN] = -m.r_stick[HC];
                }
            }
            // f = −F·g(a·v): g = tanh, g' = 1 − tanh²; g = erf, g' = 2/√π·exp(−(a·v)²).
            Mode::Free if m.params.friction_law != FrictionLaw::Coulomb => {
                let a = T::of(m.params.smoothing);
                let arg = a * self.s.x[m.fv];
                let (g, slope) = if m.params.friction_law == FrictionLaw::Tanh {
                    let g = arg.tanh();
                    (g, T::one() - g * g)
                } else {
                    (
                        arg.erf(),
                        T::of(core::f64::consts::FRAC_2_SQRT_PI) * (-(arg * arg)).exp(),
                    )
                };
                row[m.fv] = -m.f_kin * a * slope;
                row[KNOWN_FRICTION] = -g;
            }
            Mode::Free => {}
        }
        row
    }
}
