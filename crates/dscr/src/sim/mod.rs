//! Simulation of the paper's Section V: anchors installed with an error ([`AnchorError`]), the
//! end effector driven along a path ([`spiral_path`]), and every estimator's ([`Estimator`])
//! estimation error (m) along it, for one drawn installation ([`simulate`]) or for many
//! ([`simulate_trials`], the paper's Table I), and whether the paper's [`Claim`] holds.

mod anchor_error;
mod config;
mod estimator;
mod experiment;
mod path;
mod summary;
mod trials;

pub use anchor_error::AnchorError;
pub use config::SimConfig;
pub use estimator::{Claim, Estimator};
pub use experiment::{ErrorStats, MethodRun, SIMULATION_CENTROID_TOLERANCE, SimRun, simulate};
pub use path::spiral_path;
pub use summary::{SimSummary, TrialsTable};
pub use trials::{TrialStats, TrialsSummary, simulate_trials};
