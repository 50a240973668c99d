//! # isolator-core
//!
//! The friction shock-isolation model of Ismail & Ferguson — the single-DOF benchmark with
//! Coulomb friction on the isolated mass (eq. 3.1) and the two-DOF design with friction on a
//! secondary mass (eqs. 4.1–4.2) — under a versed-sine base pulse (eq. 3.2) or an external base
//! acceleration, advanced by an exact fixed-step stick–slip method.
//!
//! `no_std`, no allocation, generic over `f32`/`f64`. The FMU, the firmware and the CLI are
//! thin shells around [`Simulator`].
//!
//! ```
//! use isolator_core::{Params, Simulator};
//! let mut p = Params::default();
//! p.set("configuration", 1.0).unwrap();
//! p.set("F", 4.0).unwrap();
//! let tp = p.effective_pulse_duration();
//! let mut sim = Simulator::<f64>::new(&p, tp / 1000.0).unwrap();
//! for _ in 0..1000 { sim.step().unwrap(); }
//! let peak = sim.outputs().peak_x1 / 10.0;
//! assert!((peak - 0.9936).abs() < 1e-3);
//! ```
#![no_std]
// Unsafe only in `step_matrix`: the run-time AVX dispatch (XGETBV and the AVX call).
#![deny(unsafe_code)]
// `!(x <= limit)` is deliberate: it also rejects NaN. Coefficient loops index parallel arrays.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

// What is public: the parameters, the work model, the simulator and its outputs. The layers
// below, in the order data flows through them: the physics (`system`), what stepping it costs
// (`work`, whose refusal is a `ParamError`), the numerics it is solved with (`expm`, `series`,
// `poly`, `step_matrix`), the stepper, and the sweep's stepper on top.
pub mod frequency;
pub mod outputs;
pub mod params;
mod scalar;
mod system;
pub mod work;

mod expm;
mod poly;
mod series;
#[allow(unsafe_code)]
mod step_matrix;

mod stepper;
#[cfg(feature = "sweep")]
mod sweep;

pub use frequency::{equivalent_viscous, modes, transmissibility, Contact, Hysteretic, Modal, Transmissibility};
pub use outputs::{output_index, OutputInfo, Outputs, OUTPUTS};
pub use params::{
    param_index, Configuration, Excitation, FrictionLaw, ParamError, ParamInfo, ParamKind, Params, TunableNames,
    PARAMETERS,
};
pub use scalar::{Real, MAX_TAYLOR_TERMS};
pub use stepper::{continuous, Advance, Event, Simulator, State, StepError, MAX_EVENTS_PER_STEP, MAX_TIME};
#[cfg(feature = "sweep")]
pub use sweep::SweepStepper;
pub use system::Mode;
pub use work::{RateTerm, StepSetBy, Work, MAX_RK4_SUBSTEPS, MAX_WORK_PER_CALL, UNITS_PER_RK4_SUBSTEP};

/// Where each component sits in [`State::x`].
pub mod state_layout {
    pub use crate::system::{HC, HS, N, ONE, V1, V2, Z1, Z2};
}
