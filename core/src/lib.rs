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
//! for _ in 0..1000 { sim.step(); }
//! let peak = sim.outputs().peak_x1 / 10.0;
//! assert!((peak - 0.9936).abs() < 1e-3);
//! ```
#![no_std]
// Unsafe only in `step_matrix`: the run-time AVX dispatch (XGETBV and the AVX call).
#![deny(unsafe_code)]
// `!(x <= limit)` is deliberate: it also rejects NaN. Coefficient loops index parallel arrays.
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::needless_range_loop)]

mod expm;
pub mod model;
pub mod outputs;
pub mod params;
mod poly;
pub mod scalar;
mod series;
#[allow(unsafe_code)]
pub mod step_matrix;
pub mod stepper;
// Sweeps' stepping: host only (the firmware's flash holds no copy of its tables).
#[cfg(not(target_os = "none"))]
mod run;

pub use expm::expm;
pub use model::Mode;
pub use outputs::{output_index, OutputInfo, Outputs, OUTPUTS};
pub use params::{
    param_index, Configuration, Excitation, FrictionLaw, ParamError, ParamInfo, ParamKind, Params, PARAMETERS,
};
pub use scalar::Real;
pub use stepper::{Advance, Event, Simulator, State, StepError, MAX_EVENTS_PER_STEP, MAX_INTERNAL_STEPS_PER_CALL};
