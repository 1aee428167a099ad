//! The robot in use: the built-in ARAS-CAM, or a robot file.

use std::path::Path;

use anyhow::{Context, Result};

/// The robot of `--robot FILE`, or the built-in one.
pub fn load(path: Option<&Path>) -> Result<dscr::Robot> {
    let Some(path) = path else {
        return Ok(dscr::robots::aras_cam());
    };
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read robot file {}", path.display()))?;
    dscr::Robot::from_toml_str(&text).with_context(|| format!("robot file {}", path.display()))
}

/// The robot's name, when it has one (a name of only spaces is none).
pub fn name(robot: &dscr::Robot) -> Option<&str> {
    Some(robot.name().trim()).filter(|n| !n.is_empty())
}

/// `title` followed by ", NAME" when the robot has a name: every title and message that
/// names the robot goes through here, so that a robot without a name leaves no ", " behind.
pub fn titled(title: &str, robot: &dscr::Robot) -> String {
    match name(robot) {
        Some(n) => format!("{title}, {n}"),
        None => title.to_owned(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_robot_without_a_name_adds_nothing_to_a_title() {
        let named = dscr::robots::aras_cam();
        assert_eq!(titled("Errors", &named), "Errors, ARAS-CAM");
        let text = named.to_toml_string().replace("name = \"ARAS-CAM\"", "");
        let unnamed = dscr::Robot::from_toml_str(&text).expect("robot");
        assert_eq!(name(&unnamed), None);
        assert_eq!(titled("Errors", &unnamed), "Errors");
    }
}
