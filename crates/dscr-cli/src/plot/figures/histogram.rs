//! Histograms of one or more samples over shared bins, e.g. each forward-kinematics method's
//! mean error per trial.

use std::ops::Range;
use std::path::Path;

use anyhow::{Result, bail};
use plotters::prelude::{EmptyElement, PathElement, Rectangle, SeriesLabelPosition};
use plotters::style::{BLACK, Color, RGBColor};

use crate::plot::axis::{Axis, round_step, span};
use crate::plot::canvas::{self, Canvas, Rect};
use crate::plot::font;
use crate::plot::layout;
use crate::plot::legend::{self, CORNER_LINE, CORNER_MARGIN, CORNER_SYMBOL};
use crate::plot::theme::{self, Grid, LEGEND_SIZE, SERIES_WIDTH, SINGLE, TICK_SIZE, series_colour};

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
    let Some(bins) = span(finite()) else {
        bail!("nothing to draw: every value is infinite or NaN");
    };
    font::register()?;
    let counts: Vec<Vec<usize>> = figure
        .series
        .iter()
        .map(|s| count(&s.values, &bins, figure.bins))
        .collect();
    let pad = 0.03 * (bins.end - bins.start);
    let x = bins.start - pad..bins.end + pad;
    let legend = legend_size(figure)?;
    let (corner, top) = legend_corner(&counts, &bins, &x, legend);
    canvas::write_png(path, (SINGLE.0 as u32, SINGLE.1 as u32), |canvas| {
        draw(canvas, figure, &counts, &bins, x, top, corner)
    })
}

const PLOT: Rect = layout::single_plot(SINGLE.0, SINGLE.1);
/// Opacity of the bars of up to three samples; more samples' bars are fainter, so that
/// where they overlap they do not turn muddy.
const FILL: f64 = 0.2;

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
    Ok((lines > 0).then_some((CORNER_SYMBOL + widest + 30, lines * CORNER_LINE + 16)))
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
    let covered = f64::from(w + CORNER_MARGIN) * per_pixel;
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
    let free = 1.0 - f64::from(h + CORNER_MARGIN + 6) / f64::from(PLOT.h);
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
    theme::title(canvas, &figure.title)?;
    let y = 0.0..top;
    let x_axis = Axis::linear_with_step(x.clone(), Axis::fitting_step(&x, PLOT.w, TICK_SIZE));
    // Whole numbers of trials.
    let y_axis =
        Axis::linear_with_step(y.clone(), round_step(top, (PLOT.h / 70) as usize).max(1.0));
    let mut chart = theme::chart(
        canvas,
        PLOT,
        (&x_axis, &y_axis),
        (&figure.x_label, "number of trials"),
        Grid::Horizontal,
    )?;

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
                        colour.mix(fill).filled(),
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
    theme::frame(&chart)?;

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
        legend::corner(&mut chart, corner)?;
    }
    Ok(())
}

/// The polyline through `corners` (pixels), whose segments are horizontal or vertical,
/// [`SERIES_WIDTH`] pixels wide as whole pixels, so that it stays sharp; but not along the
/// baseline, the height of the first corner.
fn draw_outline(canvas: &Canvas, corners: &[(i32, i32)], colour: RGBColor) -> Result<()> {
    const OUTLINE: i32 = SERIES_WIDTH as i32;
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
    use super::*;
    use crate::plot::tests::{histogram_figure, read_png};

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
