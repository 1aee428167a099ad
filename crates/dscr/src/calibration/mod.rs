//! Self-calibration: the true anchors (m, and optionally the encoders' length offsets, the
//! pulley radii and the spool radii, m) of a robot from the cable-length readings (m) or motor
//! angles (degrees) of many poses (THEORY.md, "What the paper leaves
//! open"): [`plan_calibration`] chooses the poses and reference marks, [`calibrate`] fits the
//! anchors to their readings and reports how far to trust them ([`Calibration`]).

mod alternation;
mod calibrate;
mod chi_square;
mod frame;
mod model_fit;
mod observability;
mod options;
mod parameters;
mod plan;
mod problem;
mod report;
mod schur;

pub use calibrate::calibrate;
pub use options::{CalibrationOptions, Loss, Measurement};
pub use parameters::{Parameter, describe};
pub use plan::{
    CalibrationPlan, plan_calibration, plan_calibration_for, plan_poses, predicted_fk_ratio,
};
pub use report::{
    AngleSpan, Calibration, FitVerdict, FrameMotion, FramePrior, ModelFit, WeakDirection,
};

#[cfg(test)]
mod tests;
