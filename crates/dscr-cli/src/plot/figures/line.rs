//! Line plots of one or more series of (x, y) points.

use std::ops::Range;
use std::path::Path;

use anyhow::{Result, bail};
use plotters::prelude::{ChartBuilder, Circle, LineSeries, PathElement, SeriesLabelPosition};
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{BLACK, Color, RGBColor, WHITE};

use super::axis::Axis;
use super::canvas::{self, Canvas, Rect};
use super::font;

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
    canvas::write_png(path, (WIDTH as u32, HEIGHT as u32), |canvas| {
        draw(canvas, figure, &lines, x, y)
    })
}

const WIDTH: i32 = 1200;
const HEIGHT: i32 = 800;
/// The plotting area, inside the title band, the label areas and a margin.
const PLOT: Rect = Rect {
    x: 20 + LEFT_LABELS,
    y: 76,
    w: WIDTH - 20 - LEFT_LABELS - 40,
    h: HEIGHT - 76 - BOTTOM_LABELS - 16,
};
const LEFT_LABELS: i32 = 96;
const BOTTOM_LABELS: i32 = 70;

const TITLE_SIZE: f64 = 30.0;
const LABEL_SIZE: f64 = 24.0;
const TICK_SIZE: f64 = 20.0;
const LEGEND_SIZE: f64 = 21.0;
const LINE_WIDTH: u32 = 3;

/// Tableau 10: distinct hues that stay apart for most colour-blind readers.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of series `k`.
pub(super) fn series_colour(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

fn draw(
    canvas: &Canvas,
    figure: &LineFigure,
    lines: &[Vec<Vec<(f64, f64)>>],
    x: Range<f64>,
    y: Range<f64>,
) -> Result<()> {
    canvas::text(
        canvas,
        &figure.title,
        &font::bold(TITLE_SIZE, &BLACK),
        (HPos::Center, VPos::Center),
        (PLOT.x + PLOT.w / 2, PLOT.y / 2),
        true,
    )?;
    let x_axis = Axis::linear_with_step(x.clone(), Axis::fitting_step(&x, PLOT.w, TICK_SIZE));
    let y_axis = if figure.log_y {
        Axis::log10(y.clone(), (PLOT.h / 50) as usize)
    } else {
        Axis::linear(y.clone(), (PLOT.h / 70) as usize)
    };
    let area = PLOT.area(canvas, [0, 0, BOTTOM_LABELS, LEFT_LABELS]);
    let mut chart = ChartBuilder::on(&area)
        .x_label_area_size(BOTTOM_LABELS)
        .y_label_area_size(LEFT_LABELS)
        .build_cartesian_2d(x_axis.coord(), y_axis.coord())?;
    let x_label = |v: &f64| x_axis.label(v);
    let y_label = |v: &f64| y_axis.label(v);
    chart
        .configure_mesh()
        .bold_line_style(RGBColor(200, 200, 200).stroke_width(1))
        .light_line_style(RGBColor(232, 232, 232).stroke_width(1))
        .x_desc(&figure.x_label)
        .y_desc(&figure.y_label)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style(font::text(TICK_SIZE, &BLACK))
        .axis_desc_style(font::text(LABEL_SIZE, &BLACK))
        .y_label_offset(canvas::text_drop(TICK_SIZE))
        .set_all_tick_mark_size(6)
        .draw()?;

    for (k, (series, segments)) in figure.series.iter().zip(lines).enumerate() {
        let colour = series_colour(k);
        let style = colour.stroke_width(LINE_WIDTH);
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
    chart
        .plotting_area()
        .draw(&plotters::prelude::Rectangle::new(
            [(x.start, y.start), (x.end, y.end)],
            BLACK.stroke_width(1),
        ))?;
    if figure.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(emptiest_corner(lines, &x, &y))
            .margin(16)
            .legend_area_size(40)
            .label_font(font::text(LEGEND_SIZE, &BLACK))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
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

/// The range of `values`, widened around a single value; `None` for no value.
fn span(values: impl Iterator<Item = f64>) -> Option<Range<f64>> {
    let (low, high) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if low > high {
        None
    } else if low == high {
        let half = if low == 0.0 { 1.0 } else { 0.1 * low.abs() };
        Some(low - half..high + half)
    } else {
        Some(low..high)
    }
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
    use super::super::tests::read_png;
    use super::*;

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
                let RGBColor(r, g, b) = series_colour(k);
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
