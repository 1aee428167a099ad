//! `dscr geometric-plot`: the paper's Fig. 7, sections of the intersection of the uncertainty
//! shells through its centroid.

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result, bail};
use dscr::fk::{FkOptions, ForwardKinematics, Geometric, SectionPlane, ShellSphere};
use nalgebra::Vector3;

use crate::Outcome;
use crate::args::{self, Rule};
use crate::number;
use crate::plot;
use crate::robot_io;

/// Cells along each axis of a section.
const SECTION_GRID: usize = 241;

/// Axis names, for labels.
const AXES: [&str; 3] = ["x", "y", "z"];

pub fn run(
    robot: &dscr::Robot,
    lengths: &[f64],
    truth: Option<&[f64]>,
    anchor_radius: Option<f64>,
    out: &Path,
) -> Result<Outcome> {
    // PNG is what the drawing makes; PNG data under another name would mislead.
    if !out
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("png"))
    {
        bail!(
            "--out {}: geometric-plot writes PNG pictures; name the file *.png",
            out.display()
        );
    }
    if robot.cable_count() > plot::MAX_CABLES {
        bail!(
            "geometric-plot draws at most {} cables (its legend has one entry per cable); this \
             robot has {}",
            plot::MAX_CABLES,
            robot.cable_count()
        );
    }
    let mut options = FkOptions::for_robot(robot);
    if let Some(r) = anchor_radius {
        let r = args::check("--anchor-radius", r, Rule::NonNegative("radius"))?;
        options = options.with_anchor_radius(r)?;
    }
    super::fk::geometric_radius(options.anchor_radius(), anchor_radius)?;
    let truth = match truth {
        None => None,
        Some(&[x, y, z]) if [x, y, z].iter().all(|c| c.is_finite()) => Some(Vector3::new(x, y, z)),
        Some(v) => bail!("--truth needs three finite values x,y,z (m), got {v:?}"),
    };
    // The picture shows the region itself, so the home correction is left out.
    let geometric = Geometric::with_options(robot, options)?.with_home_correction(false);
    let solution = geometric.solve(lengths).context("--lengths")?;
    let region = solution
        .region
        .context("the geometric method returned no region")?;
    let centroid = region.centroid;
    let mut lo = region.min;
    let mut hi = region.max;
    if let Some(t) = &truth {
        lo = lo.inf(t);
        hi = hi.sup(t);
    }
    let margin = 0.25 * (hi - lo).max();
    let (lo, hi) = (lo.add_scalar(-margin), hi.add_scalar(margin));

    let radius = options.anchor_radius();
    // With pulleys, the straight shells the method integrated.
    let lengths = &geometric.shell_readings(lengths, &centroid)?;
    let sections = SectionPlane::through(&centroid)
        .iter()
        .map(|plane| {
            let window = [plane.coordinates(&lo), plane.coordinates(&hi)];
            geometric.section(lengths, plane, window, SECTION_GRID)
        })
        .collect::<Result<Vec<_>, _>>()?;
    let panels = sections
        .iter()
        .map(|section| {
            let plane = &section.plane;
            let in_plane = |p: &Vector3<f64>| {
                let [u, v] = plane.coordinates(p);
                (u, v)
            };
            let [a, b] = plane.axes();
            let level = plane.level();
            let circles = section
                .circles
                .iter()
                .map(|c| plot::Circle {
                    centre: (c.centre[0], c.centre[1]),
                    radius: c.radius,
                    cable: c.cable,
                    inner: c.sphere == ShellSphere::Inner,
                })
                .collect();
            let mut markers = vec![plot::Marker {
                at: in_plane(&centroid),
                label: "centroid".to_owned(),
            }];
            if let Some(t) = &truth {
                markers.push(plot::Marker {
                    at: in_plane(t),
                    label: "truth".to_owned(),
                });
            }
            let kind = if plane.is_horizontal() {
                "horizontal"
            } else {
                "vertical"
            };
            plot::SectionPanel {
                title: format!("{kind} section {} = {level:.3} m", AXES[plane.normal()]),
                x_label: format!("{} (m)", AXES[a]),
                y_label: format!("{} (m)", AXES[b]),
                xs: &section.us,
                ys: &section.vs,
                inside: &section.inside,
                circles,
                markers,
                rectangle: Some((in_plane(&region.min), in_plane(&region.max))),
                view: (in_plane(&lo), in_plane(&hi)),
            }
        })
        .collect();
    let figure = plot::SectionFigure {
        title: robot_io::titled(
            &format!(
                "Intersection of the uncertainty shells (R = {} m)",
                number::format(radius)
            ),
            robot,
        ),
        panels,
        cable_count: robot.cable_count(),
    };
    plot::sections(out, &figure).with_context(|| format!("cannot draw {}", out.display()))?;

    let mut stdout = std::io::stdout().lock();
    let v = |p: &Vector3<f64>| {
        format!(
            "({}, {}, {})",
            number::format(p.x),
            number::format(p.y),
            number::format(p.z)
        )
    };
    writeln!(stdout, "centroid      {} m", v(&centroid))?;
    writeln!(
        stdout,
        "volume        {} m^3",
        number::format(region.volume)
    )?;
    writeln!(
        stdout,
        "bounding box  {} to {} m",
        v(&region.min),
        v(&region.max)
    )?;
    writeln!(
        stdout,
        "max_error     {} m",
        number::format(region.max_distance)
    )?;
    if region.model_error > 0.0 {
        writeln!(
            stdout,
            "model_error   {} m (straight shells corrected for the pulleys at the estimate)",
            number::format(region.model_error)
        )?;
    }
    if let Some(t) = &truth {
        writeln!(
            stdout,
            "truth error   {} m",
            number::format((centroid - t).norm())
        )?;
    }
    writeln!(stdout, "wrote {}", out.display())?;
    stdout.flush()?;
    Ok(Outcome::Success)
}
