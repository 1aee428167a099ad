//! The pictures of `dscr sensitivity --map`: a heat map per parameter set, and the index
//! along the vertical through the workspace centre.

use anyhow::{Context, Result};
use dscr::sensitivity::{self, SensitivityMap};
use nalgebra::Vector3;

use super::Settings;
use crate::number;
use crate::plot;
use crate::robot_io;

/// Samples of the height profile.
const PROFILE_SAMPLES: usize = 200;

/// The heat maps of `map`, one panel per height, the anchors marked at `anchors` (m).
pub fn heatmap_figure<'a>(
    robot: &dscr::Robot,
    map: &'a SensitivityMap,
    anchors: &[(f64, f64)],
) -> plot::HeatmapFigure<'a> {
    let panels = map
        .heights
        .iter()
        .enumerate()
        .map(|(h, z)| plot::HeatmapPanel {
            title: format!("z = {} m", height_title(*z)),
            xs: &map.xs,
            ys: &map.ys,
            values: map.at_height(h),
        })
        .collect();
    plot::HeatmapFigure {
        title: robot_io::titled(
            &format!(
                "Kinematic sensitivity to {} ({})",
                map.set.description(),
                map.norm.description()
            ),
            robot,
        ),
        colour_bar_label: "sigma (m of position per m of parameter error)".to_owned(),
        x_label: "x (m)".to_owned(),
        y_label: "y (m)".to_owned(),
        panels,
        markers: anchors.to_vec(),
        scale: plot::ColourScale::Log,
        shared_scale: true,
        not_finite_label: plot::NOT_FINITE_LABEL.to_owned(),
    }
}

/// A height (m) for a panel title: to the centimetre, as the default heights are, unless
/// that would hide digits (-1e-13 m would read -0.00 m).
pub(crate) fn height_title(z: f64) -> String {
    let centimetres = format!("{z:.2}");
    if centimetres.parse::<f64>() == Ok(z) {
        centimetres
    } else {
        number::format(z)
    }
}

/// The index along the vertical through the workspace centre, from just below the anchors to
/// the bottom of the workspace, one line per set.
pub fn height_profile(
    robot: &dscr::Robot,
    settings: &Settings,
    workspace: &dscr::Workspace,
) -> Result<plot::LineFigure> {
    let centre = workspace.centre();
    let lowest_anchor = robot.anchors().map(|a| a.z).fold(f64::INFINITY, f64::min);
    let top = lowest_anchor - 0.005 * robot.span();
    let bottom = workspace.min.z.min(top - 0.01 * robot.span());
    let mut series = Vec::with_capacity(settings.sets.len());
    for &set in &settings.sets {
        let mut points = Vec::with_capacity(PROFILE_SAMPLES);
        for k in 0..PROFILE_SAMPLES {
            let z = top + (bottom - top) * k as f64 / (PROFILE_SAMPLES - 1) as f64;
            let p = Vector3::new(centre.x, centre.y, z);
            let sigma = sensitivity::sensitivity(robot, &p, set, settings.norm)
                .with_context(|| format!("height profile at z = {z} m"))?;
            points.push((z, sigma));
        }
        series.push(plot::Series {
            label: set.name().to_owned(),
            points,
        });
    }
    Ok(plot::LineFigure {
        title: robot_io::titled(
            &format!(
                "Kinematic sensitivity ({}) along x = {} m, y = {} m",
                settings.norm.description(),
                number::format(centre.x),
                number::format(centre.y)
            ),
            robot,
        ),
        x_label: "z (m)".to_owned(),
        y_label: "sigma (m per m)".to_owned(),
        series,
        log_y: true,
    })
}
