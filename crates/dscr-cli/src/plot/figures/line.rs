//! Line plots of one or more series of (x, y) points.

use std::ops::Range;
use std::path::Path;

use anyhow::{Result, bail};
use plotters::prelude::{Circle, LineSeries, PathElement, SeriesLabelPosition};
use plotters::style::Color;

use crate::plot::axis::{Axis, span};
use crate::plot::canvas::{self, Canvas, Rect};
use crate::plot::layout;
use crate::plot::legend;
use crate::plot::theme::{self, Grid, SERIES_WIDTH, SINGLE, TICK_SIZE, series_colour};

/// One line of a [`LineFigure`].
pub struct Series {
    /// The legend entry; an empty label gives none.
    pub label: String,
    /// The points in drawing order. A point with an infinite or NaN coordinate (or y at or
    /// below zero on a log axis) is left out and breaks the line.
    pub points: Vec<(f64, f64)>,
}

/// A line plot, drawn by [`line_plot`].
pub struct LineFigure {
    /// Shown above the plot.
    pub title: String,
    /// The horizontal axis, with its unit, e.g. "z (m)".
    pub x_label: String,
    /// The vertical axis, with its unit, e.g. "sigma (m per m)".
    pub y_label: String,
    /// The lines, each in its own colour.
    pub series: Vec<Series>,
    /// A log10 vertical axis, labelled 0.1, 1, 10, ...
    pub log_y: bool,
}

/// Draws `figure` to `path` as a 1200 x 800 pixel PNG, with a legend in the corner that
/// hides the fewest points.
///
/// Fails, before writing anything, when there is no series or no point can be drawn, and
/// when `path` cannot be written.
pub fn line_plot(path: &Path, figure: &LineFigure) -> Result<()> {
    if figure.series.is_empty() {
        bail!("a line plot needs at least one series");
    }
    let lines: Vec<Vec<Vec<(f64, f64)>>> = figure
        .series
        .iter()
        .map(|s| segments(&s.points, figure.log_y))
        .collect();
    let points = || lines.iter().flatten().flatten();
    let (Some(x), Some(y)) = (span(points().map(|p| p.0)), span(points().map(|p| p.1))) else {
        bail!(
            "nothing to draw: every point has an infinite or NaN coordinate{}",
            if figure.log_y {
                ", or y at or below zero on the log axis"
            } else {
                ""
            }
        );
    };
    let pad = 0.05 * (y.end - y.start);
    let y = y.start - pad..y.end + pad;
    canvas::write_png(path, (SINGLE.0 as u32, SINGLE.1 as u32), |canvas| {
        draw(canvas, figure, &lines, x, y)
    })
}

const PLOT: Rect = layout::single_plot(SINGLE.0, SINGLE.1);

fn draw(
    canvas: &Canvas,
    figure: &LineFigure,
    lines: &[Vec<Vec<(f64, f64)>>],
    x: Range<f64>,
    y: Range<f64>,
) -> Result<()> {
    theme::title(canvas, &figure.title)?;
    let x_axis = Axis::linear_with_step(x.clone(), Axis::fitting_step(&x, PLOT.w, TICK_SIZE));
    let y_axis = if figure.log_y {
        Axis::log10(y.clone(), (PLOT.h / 50) as usize)
    } else {
        Axis::linear(y.clone(), (PLOT.h / 70) as usize)
    };
    let mut chart = theme::chart(
        canvas,
        PLOT,
        (&x_axis, &y_axis),
        (&figure.x_label, &figure.y_label),
        Grid::Both,
    )?;

    for (k, (series, segments)) in figure.series.iter().zip(lines).enumerate() {
        let colour = series_colour(k);
        let style = colour.stroke_width(SERIES_WIDTH);
        if !series.label.is_empty() {
            chart
                .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
                .label(&series.label)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 28, y)], style));
        }
        for segment in segments {
            if let [point] = segment[..] {
                chart.draw_series(std::iter::once(Circle::new(point, 4, colour.filled())))?;
            } else {
                chart.draw_series(LineSeries::new(segment.iter().copied(), style))?;
            }
        }
    }
    theme::frame(&chart)?;
    if figure.series.iter().any(|s| !s.label.is_empty()) {
        legend::corner(&mut chart, emptiest_corner(lines, &x, &y))?;
    }
    Ok(())
}

/// The runs of drawable points of `points`, y as log10 on a log axis.
fn segments(points: &[(f64, f64)], log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for &(x, y) in points {
        let y = if log_y && y > 0.0 {
            y.log10()
        } else if log_y {
            f64::NAN
        } else {
            y
        };
        if x.is_finite() && y.is_finite() {
            run.push((x, y));
        } else if !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// The corner of the plot whose legend-sized region holds the fewest points.
fn emptiest_corner(
    lines: &[Vec<Vec<(f64, f64)>>],
    x: &Range<f64>,
    y: &Range<f64>,
) -> SeriesLabelPosition {
    let corners = [
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    let hidden = |right: bool, upper: bool| {
        lines
            .iter()
            .flatten()
            .flatten()
            .filter(|(px, py)| {
                let fx = (px - x.start) / (x.end - x.start);
                let fy = (py - y.start) / (y.end - y.start);
                (if right { fx > 0.6 } else { fx < 0.4 })
                    && (if upper { fy > 0.6 } else { fy < 0.4 })
            })
            .count()
    };
    corners
        .into_iter()
        .min_by_key(|&(_, right, upper)| hidden(right, upper))
        .map_or(SeriesLabelPosition::UpperRight, |(corner, _, _)| corner)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::tests::read_png;

    fn figure(series: Vec<Series>, log_y: bool) -> LineFigure {
        LineFigure {
            title: "Kinematic sensitivity along the vertical".to_owned(),
            x_label: "z (m)".to_owned(),
            y_label: "sigma (m per m)".to_owned(),
            series,
            log_y,
        }
    }

    fn series(label: &str, points: Vec<(f64, f64)>) -> Series {
        Series {
            label: label.to_owned(),
            points,
        }
    }

    /// `scale / -z` from z = -3 m to just below 0, with a NaN in the middle.
    fn profile(label: &str, scale: f64) -> Series {
        let mut points: Vec<(f64, f64)> = (0..200)
            .map(|k| {
                let z = -3.0 + 2.99 * f64::from(k) / 199.0;
                (z, scale / -z)
            })
            .collect();
        points[100].1 = f64::NAN;
        series(label, points)
    }

    #[test]
    fn a_line_plot_is_a_1200_by_800_png_with_one_colour_per_series() {
        let dir = tempfile::tempdir().unwrap();
        for log_y in [true, false] {
            let path = dir.path().join(format!("profile-{log_y}.png"));
            let lines = figure(
                vec![profile("1", 1.0), profile("2", 2.0), profile("", 4.0)],
                log_y,
            );
            line_plot(&path, &lines).unwrap();
            let image = read_png(&path);
            assert_eq!((image.width, image.height), (1200, 800));
            for k in 0..3 {
                let plotters::style::RGBColor(r, g, b) = series_colour(k);
                let pixels = image.count([r, g, b]);
                assert!(pixels > 500, "series {k}: {pixels} pixels, log {log_y}");
            }
            assert!(image.count([255, 255, 255]) > 500_000);
        }
    }

    #[test]
    fn a_series_that_cannot_be_drawn_is_skipped_but_no_drawable_point_is_an_error() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("profile.png");
        let nothing = series("nothing", vec![(0.0, f64::NAN), (1.0, -1.0)]);
        let lines = figure(vec![nothing, profile("one", 1.0)], true);
        line_plot(&path, &lines).unwrap();

        let nothing = series("nothing", vec![(0.0, f64::NAN), (1.0, -1.0), (2.0, 0.0)]);
        let message = line_plot(&path, &figure(vec![nothing], true))
            .unwrap_err()
            .to_string();
        assert_eq!(
            message,
            "nothing to draw: every point has an infinite or NaN coordinate, or y at or below zero on the log axis"
        );
        let message = line_plot(&path, &figure(Vec::new(), false))
            .unwrap_err()
            .to_string();
        assert_eq!(message, "a line plot needs at least one series");
    }

    #[test]
    fn undrawable_points_break_the_line() {
        let points = [
            (0.0, 1.0),
            (1.0, f64::NAN),
            (2.0, 3.0),
            (3.0, 4.0),
            (f64::INFINITY, 1.0),
        ];
        assert_eq!(
            segments(&points, false),
            [vec![(0.0, 1.0)], vec![(2.0, 3.0), (3.0, 4.0)]]
        );
        let points = [(0.0, 10.0), (1.0, 0.0), (2.0, 100.0)];
        assert_eq!(
            segments(&points, true),
            [vec![(0.0, 1.0)], vec![(2.0, 2.0)]]
        );
    }

    #[test]
    fn the_legend_goes_where_the_lines_are_not() {
        let rising = vec![vec![(0.0, 0.0), (0.5, 0.1), (0.9, 0.5), (1.0, 1.0)]];
        assert_eq!(
            emptiest_corner(&[rising], &(0.0..1.0), &(0.0..1.0)),
            SeriesLabelPosition::UpperLeft
        );
        let falling = vec![vec![(0.0, 1.0), (0.1, 0.5), (0.5, 0.1), (1.0, 0.0)]];
        assert_eq!(
            emptiest_corner(&[falling], &(0.0..1.0), &(0.0..1.0)),
            SeriesLabelPosition::UpperRight
        );
    }
}
