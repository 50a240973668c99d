//! The `isolator` command's library: scenarios, backends, CSV and plots.
pub mod backend;
pub mod condition;
pub mod drive;
pub mod explore;
pub mod grid;
pub mod identify;
pub mod mac;
pub mod metrics;
pub mod optimize;
pub mod paper;
pub mod plot;
pub mod scenario;
pub mod sidecar;
pub mod srs;
pub mod sweep;
pub mod trajectory;
pub mod units;
