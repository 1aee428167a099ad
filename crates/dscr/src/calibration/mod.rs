//! Self-calibration: the true anchors (and optionally the encoders' length offsets) of a robot
//! from the cable-length readings of many poses (THEORY.md, "What the paper leaves open").

mod alternation;
mod calibrate;
mod frame;
mod options;
mod plan;
mod problem;
mod report;
mod schur;

pub use calibrate::calibrate;
pub use options::{CalibrationOptions, Loss, Measurement};
pub use plan::plan_poses;
pub use report::Calibration;

#[cfg(test)]
mod tests;
