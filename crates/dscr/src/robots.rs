//! Canonical robots: the built-in ARAS-CAM and a few other layouts shared by the tests, the
//! benchmarks and the examples.

use crate::error::Result;
use crate::robot::{Robot, Workspace};

/// Anchor-uncertainty radius of the built-in ARAS-CAM (m).
pub const ARAS_CAM_ANCHOR_RADIUS: f64 = 0.25;

/// ARAS-CAM as the paper sets it up (THEORY.md, "Robot and frame"): four anchors on the corners
/// of an 8 m x 6 m rectangle at z = 0, `A1 = (-4, -3, 0)`, `A2 = (-4, 3, 0)`, `A3 = (4, 3, 0)`,
/// `A4 = (4, -3, 0)`, the end effector below them, anchors known within 0.25 m, and a workspace
/// from 0.3 m to 3.5 m below the anchors that keeps 0.5 m from the walls.
///
/// This is the robot every command uses when no robot file is given.
///
/// # Example
///
/// ```
/// let robot = dscr::robots::aras_cam();
/// assert_eq!(robot.cable_count(), 4);
/// assert_eq!(robot.anchor_radius(), Some(0.25));
/// ```
pub fn aras_cam() -> Robot {
    Robot::from_valid_constants(
        "ARAS-CAM",
        &rectangle_anchors(8.0, 6.0, 0.0),
        ARAS_CAM_ANCHOR_RADIUS,
        Some(rectangle_workspace(8.0, 6.0, 0.0)),
    )
}

/// The paper's rectangle layout with sides `a` along x and `b` along y (m) at height `h` (m):
/// `A1 = (-a/2, -b/2, h)`, `A2 = (-a/2, b/2, h)`, `A3 = (a/2, b/2, h)`, `A4 = (a/2, -b/2, h)`,
/// with the same radius and workspace margins as [`aras_cam`].
pub fn rectangle(name: &str, a: f64, b: f64, h: f64) -> Result<Robot> {
    let workspace = Workspace::new(
        rectangle_workspace(a, b, h).min.into(),
        rectangle_workspace(a, b, h).max.into(),
    )?;
    Robot::from_anchors(name, &rectangle_anchors(a, b, h))?
        .with_anchor_radius(ARAS_CAM_ANCHOR_RADIUS)?
        .with_workspace(workspace)
}

fn rectangle_anchors(a: f64, b: f64, h: f64) -> [[f64; 3]; 4] {
    [
        [-a / 2.0, -b / 2.0, h],
        [-a / 2.0, b / 2.0, h],
        [a / 2.0, b / 2.0, h],
        [a / 2.0, -b / 2.0, h],
    ]
}

fn rectangle_workspace(a: f64, b: f64, h: f64) -> Workspace {
    Workspace {
        min: [-a / 2.0 + 0.5, -b / 2.0 + 0.5, h - 3.5].into(),
        max: [a / 2.0 - 0.5, b / 2.0 - 0.5, h - 0.3].into(),
    }
}

/// A Spidercam-like stadium robot: four masts around a 100 m x 70 m pitch, anchors at 30 m to
/// 38 m height (not coplanar), the origin at a corner of the pitch rather than its centre.
pub fn stadium() -> Robot {
    Robot::from_valid_constants(
        "stadium",
        &[
            [0.0, 0.0, 30.0],
            [0.0, 70.0, 34.0],
            [100.0, 70.0, 38.0],
            [100.0, 0.0, 32.0],
        ],
        0.5,
        Some(Workspace {
            min: [10.0, 10.0, 2.0].into(),
            max: [90.0, 60.0, 25.0].into(),
        }),
    )
}

/// A small tabletop robot with three cables (the minimum), 2 m across, anchors at 1.5 m.
pub fn tripod() -> Robot {
    Robot::from_valid_constants(
        "tripod",
        &[[0.0, 0.0, 1.5], [2.0, 0.0, 1.5], [1.0, 1.8, 1.5]],
        0.02,
        Some(Workspace {
            min: [0.5, 0.4, 0.2].into(),
            max: [1.5, 1.2, 1.3].into(),
        }),
    )
}

/// A printer-style layout: three anchors low (z = 0) around a 4 m x 3 m footprint and one 3 m
/// above its middle, anchors known within 1 cm, no workspace. The end effector may hang
/// above the low anchors, held by the high one; the root below their plane has the same
/// lengths to them, and only cable 4 tells the two apart.
pub fn printer() -> Robot {
    Robot::from_valid_constants(
        "printer",
        &[
            [-2.0, -1.5, 0.0],
            [-2.0, 1.5, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 0.0, 3.0],
        ],
        0.01,
        None,
    )
}

/// Four anchors in the vertical plane y = 0 (a wall), 4 m wide and 2 m high, known within
/// 5 cm, no workspace: a pose and its mirror image across the wall have the same lengths, and
/// no reading tells them apart.
pub fn wall() -> Robot {
    Robot::from_valid_constants(
        "wall",
        &[
            [-2.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [0.0, 0.0, 1.0],
            [1.0, 0.0, 2.0],
        ],
        0.05,
        None,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The canonical robots skip validation; rebuilding each through the validating
    /// constructors proves they are valid.
    #[test]
    fn canonical_robots_pass_validation() {
        for robot in [aras_cam(), stadium(), tripod(), printer(), wall()] {
            let anchors: Vec<[f64; 3]> = robot.anchors().map(Into::into).collect();
            let rebuilt = Robot::from_anchors(robot.name(), &anchors)
                .and_then(|r| r.with_anchor_radius(robot.anchor_radius().unwrap_or(0.0)));
            let rebuilt = match robot.workspace() {
                Some(ws) => rebuilt
                    .and_then(|r| r.with_workspace(Workspace::new(ws.min.into(), ws.max.into())?)),
                None => rebuilt,
            };
            assert_eq!(rebuilt.as_ref(), Ok(&robot), "{}", robot.name());
        }
    }

    #[test]
    fn rectangle_matches_aras_cam() {
        assert_eq!(rectangle("ARAS-CAM", 8.0, 6.0, 0.0), Ok(aras_cam()));
    }
}
