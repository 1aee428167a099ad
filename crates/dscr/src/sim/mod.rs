//! Simulation of the paper's Section V: anchors installed with an error ([`AnchorError`]), the
//! end effector driven along a path ([`spiral_path`]), and every forward-kinematics method's
//! estimation error (m) along it, for one drawn installation ([`simulate`]) or for many
//! ([`simulate_trials`], the paper's Table I).

mod anchor_error;
mod experiment;
mod path;
mod trials;

pub use anchor_error::AnchorError;
pub use experiment::{
    CALIBRATION_MARKS, CALIBRATION_POSES, CALIBRATION_POSES_WITH_OFFSETS, ErrorStats, METHODS,
    MethodRun, SIMULATION_CENTROID_TOLERANCE, SimConfig, SimRun, simulate,
};
pub use path::spiral_path;
pub use trials::{TrialStats, TrialsSummary, simulate_trials};
