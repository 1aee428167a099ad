//! Histograms of one or more samples over shared bins, e.g. each forward-kinematics method's
//! mean error per trial.

use std::ops::Range;
use std::path::Path;

use anyhow::{Result, bail};
use plotters::prelude::{ChartBuilder, EmptyElement, PathElement, Rectangle, SeriesLabelPosition};
use plotters::style::{BLACK, Color, RGBColor, WHITE};

use super::axis::{Axis, round_step};
use super::canvas::{self, Canvas, Rect};
use super::font;
use super::heatmap::fitted;
use super::line::series_colour;
use plotters::style::text_anchor::{HPos, VPos};

/// One sample of a [`HistogramFigure`].
pub struct HistogramSeries {
    /// The legend entry; an empty label gives none.
    pub label: String,
    /// The values; infinite and NaN ones are left out.
    pub values: Vec<f64>,
}

/// Histograms of samples over shared bins, drawn by [`histogram`].
pub struct HistogramFigure {
    /// Shown above the plot.
    pub title: String,
    /// The horizontal axis, with its unit, e.g. "mean error per trial (mm)".
    pub x_label: String,
    /// The samples, each in its own colour, drawn over each other in order.
    pub series: Vec<HistogramSeries>,
    /// The number of bins, of equal width, from the smallest finite value of all samples to
    /// the largest.
    pub bins: usize,
}

/// Draws `figure` to `path` as a 1200 x 800 pixel PNG: for each sample, the number of its
/// values in each bin as translucent bars under a step outline in its colour; the legend in
/// the upper corner that the bars leave room for.
///
/// Fails, before writing anything, when there is no series, no bin, or no finite value; and
/// when `path` cannot be written.
pub fn histogram(path: &Path, figure: &HistogramFigure) -> Result<()> {
    if figure.series.is_empty() {
        bail!("a histogram needs at least one series");
    }
    if figure.bins == 0 {
        bail!("a histogram needs at least one bin");
    }
    let finite = || {
        figure
            .series
            .iter()
            .flat_map(|s| s.values.iter().copied())
            .filter(|v| v.is_finite())
    };
    let (low, high) = finite().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
        (l.min(v), h.max(v))
    });
    if low > high {
        bail!("nothing to draw: every value is infinite or NaN");
    }
    font::register()?;
    let bins = if low < high {
        low..high
    } else {
        let half = if low == 0.0 { 0.5 } else { 0.1 * low.abs() };
        low - half..high + half
    };
    let counts: Vec<Vec<usize>> = figure
        .series
        .iter()
        .map(|s| count(&s.values, &bins, figure.bins))
        .collect();
    let pad = 0.03 * (bins.end - bins.start);
    let x = bins.start - pad..bins.end + pad;
    let legend = legend_size(figure)?;
    let (corner, top) = legend_corner(&counts, &bins, &x, legend);
    canvas::write_png(path, (WIDTH as u32, HEIGHT as u32), |canvas| {
        draw(canvas, figure, &counts, &bins, x, top, corner)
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
/// Width of the outlines (pixels).
const OUTLINE: i32 = 3;
/// Opacity of the bars of up to three samples; more samples' bars are fainter, so that
/// where they overlap they do not turn muddy.
const FILL: f64 = 0.2;
/// The legend's distance from the frame, the width of its symbols, the height of a line.
const LEGEND_MARGIN: i32 = 16;
const LEGEND_SYMBOL: i32 = 40;
const LEGEND_LINE: i32 = 32;

/// How many of `values` fall in each of `bins` equal bins over `range`; the largest value
/// counts in the last bin, values outside the range or not finite in none.
fn count(values: &[f64], range: &Range<f64>, bins: usize) -> Vec<usize> {
    let mut counts = vec![0; bins];
    let width = (range.end - range.start) / bins as f64;
    for &v in values {
        if v.is_finite() && (range.start..=range.end).contains(&v) {
            let k = (((v - range.start) / width) as usize).min(bins - 1);
            counts[k] += 1;
        }
    }
    counts
}

/// The legend's width and height (pixels), `None` without a labelled series.
fn legend_size(figure: &HistogramFigure) -> Result<Option<(i32, i32)>> {
    let style = font::text(LEGEND_SIZE, &BLACK);
    let mut widest = 0;
    let mut lines = 0;
    for s in figure.series.iter().filter(|s| !s.label.is_empty()) {
        widest = widest.max(style.font.box_size(&s.label)?.0 as i32);
        lines += 1;
    }
    Ok((lines > 0).then_some((LEGEND_SYMBOL + widest + 30, lines * LEGEND_LINE + 16)))
}

/// The upper corner for the legend and the top of the y axis (a count) that leaves room for
/// it above the bars under it: the corner that needs the lower top, the right one on a tie.
fn legend_corner(
    counts: &[Vec<usize>],
    bins: &Range<f64>,
    x: &Range<f64>,
    legend: Option<(i32, i32)>,
) -> (SeriesLabelPosition, f64) {
    let most = counts.iter().flatten().copied().max().unwrap_or(0).max(1) as f64;
    let lowest = 1.06 * most;
    let Some((w, h)) = legend else {
        return (SeriesLabelPosition::UpperRight, lowest);
    };
    let n = counts.first().map_or(0, Vec::len);
    let bin_width = (bins.end - bins.start) / n.max(1) as f64;
    let per_pixel = (x.end - x.start) / f64::from(PLOT.w);
    let covered = f64::from(w + LEGEND_MARGIN) * per_pixel;
    // The tallest bar reaching into `from..to` (m).
    let tallest = |from: f64, to: f64| {
        (0..n)
            .filter(|&k| {
                let left = bins.start + k as f64 * bin_width;
                left < to && left + bin_width > from
            })
            .flat_map(|k| counts.iter().map(move |c| c[k]))
            .max()
            .unwrap_or(0) as f64
    };
    let free = 1.0 - f64::from(h + LEGEND_MARGIN + 6) / f64::from(PLOT.h);
    let top = |bar: f64| lowest.max(bar / free);
    let right = top(tallest(x.end - covered, x.end));
    let left = top(tallest(x.start, x.start + covered));
    if left < right {
        (SeriesLabelPosition::UpperLeft, left)
    } else {
        (SeriesLabelPosition::UpperRight, right)
    }
}

fn draw(
    canvas: &Canvas,
    figure: &HistogramFigure,
    counts: &[Vec<usize>],
    bins: &Range<f64>,
    x: Range<f64>,
    top: f64,
    corner: SeriesLabelPosition,
) -> Result<()> {
    let title = fitted(
        font::bold(TITLE_SIZE, &BLACK),
        &figure.title,
        WIDTH - 40,
        canvas,
    );
    canvas::text(
        canvas,
        &figure.title,
        &title,
        (HPos::Center, VPos::Center),
        (PLOT.x + PLOT.w / 2, PLOT.y / 2),
        true,
    )?;
    let y = 0.0..top;
    let x_axis = Axis::linear_with_step(x.clone(), Axis::fitting_step(&x, PLOT.w, TICK_SIZE));
    // Whole numbers of trials.
    let y_axis =
        Axis::linear_with_step(y.clone(), round_step(top, (PLOT.h / 70) as usize).max(1.0));
    let area = PLOT.area(canvas, [0, 0, BOTTOM_LABELS, LEFT_LABELS]);
    let mut chart = ChartBuilder::on(&area)
        .x_label_area_size(BOTTOM_LABELS)
        .y_label_area_size(LEFT_LABELS)
        .build_cartesian_2d(x_axis.coord(), y_axis.coord())?;
    let x_label = |v: &f64| x_axis.label(v);
    let y_label = |v: &f64| y_axis.label(v);
    chart
        .configure_mesh()
        .disable_x_mesh()
        .bold_line_style(RGBColor(215, 215, 215).stroke_width(1))
        .x_desc(&figure.x_label)
        .y_desc("number of trials")
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style(font::text(TICK_SIZE, &BLACK))
        .axis_desc_style(font::text(LABEL_SIZE, &BLACK))
        .y_label_offset(canvas::text_drop(TICK_SIZE))
        .set_all_tick_mark_size(6)
        .draw()?;

    let fill = FILL * (3.0 / counts.len() as f64).min(1.0);
    let n = figure.bins;
    let width = (bins.end - bins.start) / n as f64;
    let edge = |k: usize| bins.start + k as f64 * width;
    for (k, counts) in counts.iter().enumerate() {
        let colour = series_colour(k);
        chart.draw_series(
            counts
                .iter()
                .enumerate()
                .filter(|(_, c)| **c > 0)
                .map(|(b, &c)| {
                    Rectangle::new(
                        [(edge(b), 0.0), (edge(b + 1), c as f64)],
                        colour.mix(FILL).filled(),
                    )
                }),
        )?;
    }
    // The outlines over every bar, so that no bar hides another's outline.
    for (k, counts) in counts.iter().enumerate() {
        let colour = series_colour(k);
        let mut corners = vec![(edge(0), 0.0)];
        for (b, &c) in counts.iter().enumerate() {
            corners.push((edge(b), c as f64));
            corners.push((edge(b + 1), c as f64));
        }
        corners.push((edge(n), 0.0));
        let pixels: Vec<(i32, i32)> = corners.iter().map(|p| chart.backend_coord(p)).collect();
        draw_outline(canvas, &pixels, colour)?;
    }
    chart.plotting_area().draw(&Rectangle::new(
        [(x.start, y.start), (x.end, y.end)],
        BLACK.stroke_width(1),
    ))?;

    for (k, series) in figure.series.iter().enumerate() {
        if series.label.is_empty() {
            continue;
        }
        let colour = series_colour(k);
        chart
            .draw_series(std::iter::empty::<PathElement<(f64, f64)>>())?
            .label(&series.label)
            .legend(move |(x, y)| {
                EmptyElement::at((x, y))
                    + Rectangle::new([(0, -9), (28, 9)], colour.mix(fill).filled())
                    + Rectangle::new([(0, -9), (28, 9)], colour.stroke_width(2))
            });
    }
    if figure.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(corner)
            .margin(LEGEND_MARGIN)
            .legend_area_size(LEGEND_SYMBOL)
            .label_font(font::text(LEGEND_SIZE, &BLACK))
            .background_style(WHITE.mix(0.9))
            .border_style(RGBColor(160, 160, 160))
            .draw()?;
    }
    Ok(())
}

/// The polyline through `corners` (pixels), whose segments are horizontal or vertical,
/// [`OUTLINE`] pixels wide as whole pixels, so that it stays sharp; but not along the
/// baseline, the height of the first corner.
fn draw_outline(canvas: &Canvas, corners: &[(i32, i32)], colour: RGBColor) -> Result<()> {
    let before = (OUTLINE - 1) / 2;
    let baseline = corners.first().map_or(i32::MAX, |c| c.1);
    for pair in corners.windows(2) {
        let ((x0, y0), (x1, y1)) = (pair[0], pair[1]);
        if y0 == baseline && y1 == baseline {
            // Empty bins: the frame is the outline there, and the other samples' bars show.
            continue;
        }
        let (left, right) = (x0.min(x1) - before, x0.max(x1) - before + OUTLINE);
        let (upper, lower) = (y0.min(y1) - before, y0.max(y1) - before + OUTLINE);
        canvas.draw(&Rectangle::new(
            [(left, upper), (right, lower)],
            colour.filled(),
        ))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::tests::{histogram_figure, read_png};
    use super::*;

    #[test]
    fn a_histogram_is_a_1200_by_800_png_with_one_colour_per_series() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("histogram.png");
        let figure = histogram_figure(30);
        histogram(&path, &figure).unwrap();
        let image = read_png(&path);
        assert_eq!((image.width, image.height), (1200, 800));
        for k in 0..3 {
            let RGBColor(r, g, b) = series_colour(k);
            let pixels = image.count([r, g, b]);
            assert!(pixels > 1000, "series {k}: {pixels} pixels");
        }
    }

    #[test]
    fn values_are_counted_in_shared_bins() {
        let values = [0.0, 0.5, 0.99, 1.0, 2.5, 3.0, f64::NAN, 4.0, -1.0];
        assert_eq!(count(&values, &(0.0..3.0), 3), [3, 1, 2]);
        assert_eq!(count(&[2.0, 2.0], &(1.8..2.2), 1), [2]);
    }

    #[test]
    fn the_legend_goes_where_the_bars_leave_room() {
        let bins = 0.0..10.0;
        let x = -0.3..10.3;
        let legend = Some((200, 80));
        // Falling to the right: the legend goes right, above the short bars.
        let falling = vec![vec![50, 40, 30, 20, 10, 5, 3, 2, 1, 1]];
        let (corner, top) = legend_corner(&falling, &bins, &x, legend);
        assert_eq!(corner, SeriesLabelPosition::UpperRight);
        assert_eq!(top, 1.06 * 50.0);
        let rising: Vec<Vec<usize>> = falling
            .iter()
            .map(|c| c.iter().rev().copied().collect())
            .collect();
        assert_eq!(
            legend_corner(&rising, &bins, &x, legend).0,
            SeriesLabelPosition::UpperLeft
        );
        // Tall at both ends: the axis is raised to make room.
        let both = vec![vec![50, 10, 10, 10, 10, 10, 10, 10, 10, 50]];
        let (_, top) = legend_corner(&both, &bins, &x, legend);
        assert!(top > 1.1 * 50.0, "{top}");
    }

    #[test]
    fn bad_histograms_are_errors() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("histogram.png");
        let message = |figure: &HistogramFigure| histogram(&path, figure).unwrap_err().to_string();

        assert_eq!(
            message(&histogram_figure(0)),
            "a histogram needs at least one bin"
        );
        let mut figure = histogram_figure(10);
        figure.series.clear();
        assert_eq!(message(&figure), "a histogram needs at least one series");
        let mut figure = histogram_figure(10);
        for series in &mut figure.series {
            series.values = vec![f64::NAN, f64::INFINITY];
        }
        assert_eq!(
            message(&figure),
            "nothing to draw: every value is infinite or NaN"
        );
        assert!(!path.exists());

        let missing = dir.path().join("no such directory").join("histogram.png");
        let error = format!(
            "{:#}",
            histogram(&missing, &histogram_figure(10)).unwrap_err()
        );
        assert!(error.starts_with("cannot create"), "{error}");

        // One value, or all values equal: one bin around them.
        let mut figure = histogram_figure(5);
        figure.series.truncate(1);
        figure.series[0].values = vec![3.0, 3.0];
        histogram(&path, &figure).unwrap();
    }
}
