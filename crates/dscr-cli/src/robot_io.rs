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
