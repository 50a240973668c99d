//! The `isolator` command's library: scenarios, backends, CSV and plots.
pub mod backend;
pub mod plot;
pub mod scenario;
pub mod trajectory;
