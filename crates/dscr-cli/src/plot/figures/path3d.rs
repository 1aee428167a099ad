//! A path of the end effector through the workspace and each forward-kinematics method's
//! estimates of it (the paper's Fig. 8): a 3-D view beside the top view of the same points.
//!
//! plotters' 3-D chart has y as its vertical axis; the workspace has z up. A point (x, y, z)
//! is drawn at plotters' (x, z, -y), which keeps the view a rotation of the workspace rather
//! than its mirror image, and the y axis is labelled with the values of y.

use std::ops::Range;
use std::path::Path;

use anyhow::{Result, bail};
use plotters::chart::ChartContext;
use plotters::coord::CoordTranslate;
use plotters::coord::cartesian::Cartesian3d;
use plotters::coord::ranged3d::{ProjectionMatrix, ProjectionMatrixBuilder};
use plotters::prelude::{ChartBuilder, Circle, LineSeries};
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{BLACK, Color, RGBColor, TRANSPARENT};

use crate::plot::axis::{Axis, TickedCoord, round_step, span};
use crate::plot::canvas::{self, Canvas, Rect, Supersampled};
use crate::plot::font;
use crate::plot::legend::{self, Legend};
use crate::plot::theme::{
    self, BOTTOM_LABELS, CAPTION, GRID, Grid, LABEL_SIZE, LEFT_LABELS, LINE_WIDTH, MARGIN,
    PANEL_GAP, RIGHT_PAD, TICK_MARK, TICK_SIZE, TITLE_BAND, WIDE, series_colour,
};

/// One set of points of a [`Path3dFigure`]: the true path or one method's estimates of it.
pub struct Path3dSeries {
    /// The legend entry; an empty label gives none.
    pub label: String,
    /// The points (x, y, z) in metres, in order along the path. A point with an infinite or
    /// NaN coordinate is left out (and breaks a line).
    pub points: Vec<[f64; 3]>,
    /// Drawn as a line through the points (`true`), or as small dots (`false`).
    pub line: bool,
}

/// A path through the workspace in 3-D and from above, drawn by [`path3d`].
pub struct Path3dFigure {
    /// Shown above the views, e.g. "Spiral path and forward-kinematics estimates, ARAS-CAM".
    pub title: String,
    /// The sets of points, each in its own colour, drawn in order (later ones on top). The
    /// first is usually the true path.
    pub series: Vec<Path3dSeries>,
    /// Points (x, y, z) in metres, e.g. the anchors, drawn as black triangles in both views
    /// and named "anchor" in the legend.
    pub anchors: Vec<[f64; 3]>,
}

/// Draws `figure` to `path` as a PNG 1600 pixels wide: on the left a 3-D view (x and y to
/// one scale, z to the same scale unless that would make the box flatter than 0.3 or taller
/// than 1.5 of its width), on the right the top view (x-y, to one scale), the legend below.
/// The height, about 800 pixels for a workspace 8 m x 6 m x 3 m, follows from the scales.
///
/// Fails, before writing anything, when there is no series, no point of any series is
/// finite, or an anchor is not; and when `path` cannot be written.
pub fn path3d(path: &Path, figure: &Path3dFigure) -> Result<()> {
    let layout = Layout::of(figure)?;
    canvas::write_png(path, layout.size, |canvas| layout.draw(canvas, figure))
}

/// Width of the 3-D view, its labels included.
const VIEW_WIDTH: i32 = 900;
/// Room left and right of the 3-D box, and above and below it, for ticks and axis titles.
const VIEW_PAD_X: i32 = 110;
const VIEW_PAD_Y: i32 = 70;
/// The tallest 3-D box and top view (pixels).
const MAX_PLOT: i32 = 900;
/// The colour of line series (the true path).
const TRUE_PATH: RGBColor = BLACK;
/// The z ticks of the 3-D view stand at least this far apart (pixels).
const Z_TICK_SPACING: i32 = 45;

/// The view direction: turned about the vertical, then tilted to look down (radians).
const YAW: f64 = 0.5;
const PITCH: f64 = 0.35;
/// The z side of the 3-D box, relative to the longer of x and y, at least and at most.
const Z_SHARE: Range<f64> = 0.3..1.5;

/// Radius of dots (pixels).
const DOT_RADIUS: u32 = 3;

const PANEL: RGBColor = RGBColor(247, 247, 247);
/// The shadows of lines on the floor of the 3-D box, and the lines from anchors down to it.
const SHADOW: RGBColor = RGBColor(195, 195, 195);

/// A point as plotters' 3-D chart takes it: (x, z, -y).
type Plotted = (f64, f64, f64);
type Coord3 = Cartesian3d<TickedCoord, TickedCoord, TickedCoord>;

fn plotted(p: &[f64; 3]) -> Plotted {
    (p[0], p[2], -p[1])
}

/// Where every part of a figure goes, worked out (and the figure checked) before drawing.
#[derive(Debug)]
struct Layout {
    size: (u32, u32),
    /// The ranges of x, y and z (m).
    ranges: [Range<f64>; 3],
    /// The runs of finite points of each series: its lines, or one run of its dots.
    runs: Vec<Vec<Vec<[f64; 3]>>>,
    /// The area of the 3-D view and the pixel lengths of its box along x, z and y.
    view: Rect,
    box_size: (i32, i32, i32),
    /// The tick steps of the 3-D view on x, y and z (m).
    view_steps: [f64; 3],
    /// The plotting area of the top view, and its tick step on both axes (m).
    top: Rect,
    top_step: f64,
    /// The legend band, and the height of its top.
    legend: Legend<Entry>,
    legend_top: i32,
}

#[derive(Clone, Debug, PartialEq)]
enum Entry {
    /// A series in its colour, a line or dots.
    Series(RGBColor, bool, String),
    Anchor,
}

impl Layout {
    fn of(figure: &Path3dFigure) -> Result<Layout> {
        if figure.series.is_empty() {
            bail!("a path figure needs at least one series");
        }
        if let Some(a) = figure
            .anchors
            .iter()
            .find(|a| a.iter().any(|v| !v.is_finite()))
        {
            bail!("the anchor at ({}, {}, {}) is not finite", a[0], a[1], a[2]);
        }
        let runs: Vec<Vec<Vec<[f64; 3]>>> = figure
            .series
            .iter()
            .map(|s| runs(&s.points, s.line))
            .collect();
        if runs.iter().all(Vec::is_empty) {
            bail!("nothing to draw: every point has an infinite or NaN coordinate");
        }
        font::register()?;
        let points = || runs.iter().flatten().flatten().chain(figure.anchors.iter());
        let extent = |k: usize| span(points().map(|p| p[k])).unwrap_or(-0.5..0.5);
        let (mut x, mut y, mut z) = (extent(0), extent(1), extent(2));
        let longer = (x.end - x.start).max(y.end - y.start);
        let pad = 0.04 * longer;
        x = x.start - pad..x.end + pad;
        y = y.start - pad..y.end + pad;
        z = z.start - pad..z.end + pad;
        let (dx, dy, dz) = (x.end - x.start, y.end - y.start, z.end - z.start);
        let longer = dx.max(dy);
        let z_side = dz.clamp(Z_SHARE.start * longer, Z_SHARE.end * longer);

        // The 3-D box, as large as the view's width (and the tallest plot) allow.
        let (unit_w, unit_h) = projected_size((dx, z_side, dy));
        let scale =
            (f64::from(VIEW_WIDTH - 2 * VIEW_PAD_X) / unit_w).min(f64::from(MAX_PLOT) / unit_h);
        let box_size = (
            (scale * dx).round() as i32,
            (scale * z_side).round() as i32,
            (scale * dy).round() as i32,
        );
        let view_h = (scale * unit_h).round() as i32 + 2 * VIEW_PAD_Y;
        // Each axis's ticks as far apart as the projection of its side leaves room for.
        let along = |v: Plotted, range: &Range<f64>, side: f64| {
            let (w, h) = projected_size(v);
            let pixels = (scale * side * w.hypot(h)).round() as i32;
            Axis::fitting_step(range, pixels, TICK_SIZE)
        };
        // The z labels stand one above another: they need only room for their height.
        let (_, z_pixels) = projected_size((0.0, scale * z_side, 0.0));
        let z_step = round_step(dz * f64::from(Z_TICK_SPACING) / z_pixels.max(1.0), 1);
        let view_steps = [
            along((1.0, 0.0, 0.0), &x, dx),
            along((0.0, 0.0, 1.0), &y, dy),
            z_step,
        ];

        let top_room = WIDE - 2 * MARGIN - VIEW_WIDTH - PANEL_GAP - LEFT_LABELS - RIGHT_PAD;
        let aspect = (dy / dx).clamp(0.2, 5.0);
        let mut top_w = top_room;
        let mut top_h = (f64::from(top_w) * aspect).round() as i32;
        if top_h > MAX_PLOT {
            top_h = MAX_PLOT;
            top_w = (f64::from(top_h) / aspect).round() as i32;
        }
        let top_step =
            Axis::fitting_step(&x, top_w, TICK_SIZE).max(Axis::fitting_step(&y, top_h, TICK_SIZE));

        let band = view_h.max(top_h + BOTTOM_LABELS);
        let band_top = TITLE_BAND + CAPTION;
        let view = Rect {
            x: MARGIN,
            y: band_top + (band - view_h) / 2,
            w: VIEW_WIDTH,
            h: view_h,
        };
        let top = Rect {
            x: MARGIN + VIEW_WIDTH + PANEL_GAP + LEFT_LABELS + (top_room - top_w) / 2,
            y: band_top + (band - top_h - BOTTOM_LABELS) / 2,
            w: top_w,
            h: top_h,
        };

        let legend = Legend::wrap(legend_entries(figure, &runs), WIDE - 2 * MARGIN)?;
        let legend_top = band_top + band;
        let height = legend_top + legend.height() + MARGIN;
        Ok(Layout {
            size: (WIDE as u32, height as u32),
            ranges: [x, y, z],
            runs,
            view,
            box_size,
            view_steps,
            top,
            top_step,
            legend,
            legend_top,
        })
    }

    fn draw(&self, canvas: &Canvas, figure: &Path3dFigure) -> Result<()> {
        theme::title(canvas, &figure.title)?;
        for (view, text) in [(self.view, "3-D view"), (self.top, "top view")] {
            let under_caption = Rect {
                y: TITLE_BAND + CAPTION,
                ..view
            };
            theme::caption(canvas, text, under_caption, view.w)?;
        }
        self.draw_view(canvas, figure)?;
        self.draw_top(canvas, figure)?;
        self.legend.draw(canvas, self.legend_top)
    }

    fn draw_view(&self, canvas: &Canvas, figure: &Path3dFigure) -> Result<()> {
        let [x, y, z] = &self.ranges;
        let axes = [
            Axis::linear_with_step(x.clone(), self.view_steps[0]),
            Axis::linear_with_step(z.clone(), self.view_steps[2]),
            // plotters' third axis is -y.
            Axis::linear_with_step(-y.end..-y.start, self.view_steps[1]),
        ];
        let area = self.view.area(canvas, [0; 4]);
        let mut chart = ChartBuilder::on(&area).build_cartesian_3d(
            axes[0].coord(),
            axes[1].coord(),
            axes[2].coord(),
        )?;
        chart.set_3d_pixel_range(self.box_size);
        chart.with_projection(|mut builder| {
            builder.yaw = YAW;
            builder.pitch = PITCH;
            builder.scale = 1.0;
            builder.into_matrix()
        });
        // plotters draws the ticks; the labels are drawn below, centred as the rest of the
        // figure's text is.
        let blank = |_: &f64| String::new();
        chart
            .configure_axes()
            .tick_size(TICK_MARK)
            .axis_panel_style(PANEL.filled())
            .bold_grid_style(GRID.stroke_width(1))
            .light_grid_style(TRANSPARENT)
            .x_formatter(&blank)
            .y_formatter(&blank)
            .z_formatter(&blank)
            .draw()?;

        // Shadows on the floor and lines down to it show how high things are.
        let floor = |p: &[f64; 3]| plotted(&[p[0], p[1], z.start]);
        for (series, runs) in figure.series.iter().zip(&self.runs) {
            for run in runs.iter().filter(|r| series.line && r.len() > 1) {
                chart.draw_series(LineSeries::new(
                    run.iter().map(floor),
                    SHADOW.stroke_width(LINE_WIDTH),
                ))?;
            }
        }
        for anchor in &figure.anchors {
            chart.draw_series(LineSeries::new(
                [plotted(anchor), floor(anchor)],
                SHADOW.stroke_width(1),
            ))?;
        }
        draw_runs(&mut chart, figure, &self.runs, plotted)?;
        for anchor in &figure.anchors {
            let at = chart.plotting_area().map_coordinate(&plotted(anchor));
            theme::anchor(canvas, at)?;
        }

        let coord = chart.as_coord_spec();
        let (columns, rows) = chart.plotting_area().get_pixel_range();
        let middle = (
            (columns.start + columns.end) / 2,
            (rows.start + rows.end) / 2,
        );
        let ranges = [x.clone(), z.clone(), -y.end..-y.start];
        let low = ranges.clone().map(|r| r.start);
        let high = ranges.map(|r| r.end);
        let tick_style = font::text(TICK_SIZE, &BLACK);
        for (idx, name) in ["x (m)", "z (m)", "y (m)"].into_iter().enumerate() {
            let (start, end) = axis_edge(coord, low, high, idx);
            let (begin, finish) = (screen(coord, start), screen(coord, end));
            let dir = tick_direction(begin, finish, middle);
            let anchor = match dir {
                (dx, _) if dx < 0 => (HPos::Right, VPos::Center),
                (dx, _) if dx > 0 => (HPos::Left, VPos::Center),
                (_, dy) if dy < 0 => (HPos::Center, VPos::Bottom),
                _ => (HPos::Center, VPos::Top),
            };
            let mut extent = 0;
            for &tick in axes[idx].ticks() {
                let mut at = start;
                at[idx] = tick;
                let (px, py) = screen(coord, at);
                let shown = if idx == 2 { -tick } else { tick };
                let label = axes[idx].label(&shown);
                let (w, h) = canvas.estimate_text_size(&label, &tick_style)?;
                extent = extent.max(if dir.0 == 0 { h as i32 } else { w as i32 });
                canvas::text(
                    canvas,
                    &label,
                    &tick_style,
                    anchor,
                    (px + 2 * dir.0, py + 2 * dir.1),
                    true,
                )?;
            }
            // The axis title beyond the middle of its tick labels.
            let reach = 2 * TICK_MARK + extent + 12;
            let unit = (dir.0.signum(), dir.1.signum());
            let centre = ((begin.0 + finish.0) / 2, (begin.1 + finish.1) / 2);
            canvas::text(
                canvas,
                name,
                &font::text(LABEL_SIZE, &BLACK),
                anchor,
                (centre.0 + unit.0 * reach, centre.1 + unit.1 * reach),
                true,
            )?;
        }
        Ok(())
    }

    fn draw_top(&self, canvas: &Canvas, figure: &Path3dFigure) -> Result<()> {
        let [x, y, _] = &self.ranges;
        let x_axis = Axis::linear_with_minor_lines(x.clone(), self.top_step);
        let y_axis = Axis::linear_with_minor_lines(y.clone(), self.top_step);
        let mut chart = theme::chart(
            canvas,
            self.top,
            (&x_axis, &y_axis),
            ("x (m)", "y (m)"),
            Grid::Both,
        )?;
        let flat = |p: &[f64; 3]| (p[0], p[1]);
        draw_runs(&mut chart, figure, &self.runs, flat)?;
        for anchor in &figure.anchors {
            theme::anchor(canvas, chart.backend_coord(&flat(anchor)))?;
        }
        theme::frame(&chart)
    }
}

/// The runs of finite points of `points`: split where a point is not finite for a line,
/// one run for dots.
fn runs(points: &[[f64; 3]], line: bool) -> Vec<Vec<[f64; 3]>> {
    let mut runs = Vec::new();
    let mut run = Vec::new();
    for p in points {
        if p.iter().all(|v| v.is_finite()) {
            run.push(*p);
        } else if line && !run.is_empty() {
            runs.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        runs.push(run);
    }
    runs
}

/// The projection of the 3-D view, without its shift to the centre of the view.
fn projection() -> ProjectionMatrix {
    let mut builder = ProjectionMatrixBuilder::new();
    builder.yaw = YAW;
    builder.pitch = PITCH;
    builder.into_matrix()
}

/// The width and height on screen of a box with sides `sides` (plotters' x, y, z) drawn one
/// pixel per unit.
fn projected_size(sides: Plotted) -> (f64, f64) {
    // plotters projects to whole pixels; a thousand times larger keeps the rounding small.
    const FINE: f64 = 1000.0;
    let matrix = projection();
    let (mut u, mut v) = ((i32::MAX, i32::MIN), (i32::MAX, i32::MIN));
    for corner in 0..8 {
        let pick = |bit: i32, side: f64| if corner & bit == 0 { 0.0 } else { side * FINE };
        let (px, py) = matrix * (pick(1, sides.0), pick(2, sides.1), pick(4, sides.2));
        u = (u.0.min(px), u.1.max(px));
        v = (v.0.min(py), v.1.max(py));
    }
    (f64::from(u.1 - u.0) / FINE, f64::from(v.1 - v.0) / FINE)
}

fn screen(coord: &Coord3, p: [f64; 3]) -> (i32, i32) {
    coord.translate(&(p[0], p[1], p[2]))
}

/// The edge of the box from `low` to `high` (plotters' coordinates) along which plotters
/// draws axis `idx`, from its low end to its high end: of the four edges along that axis on
/// the panels plotters draws behind the data, the nearest to the viewer, then the highest.
/// (This follows plotters 0.3.7's `draw_axis`, which does not say where it drew the axis.)
fn axis_edge(coord: &Coord3, low: [f64; 3], high: [f64; 3], idx: usize) -> ([f64; 3], [f64; 3]) {
    let depth = |p: [f64; 3]| coord.projected_depth(&p[0], &p[1], &p[2]);
    // The plane of the panel across each axis: the farther of its two ends.
    let plane: Vec<f64> = (0..3)
        .map(|i| {
            let mut other = low;
            other[i] = high[i];
            if depth(low) >= depth(other) {
                low[i]
            } else {
                high[i]
            }
        })
        .collect();
    let mut candidates = Vec::new();
    for i in (0..3).filter(|&i| i != idx) {
        let j = 3 - i - idx;
        for value in [low[j], high[j]] {
            let mut start = low;
            start[i] = plane[i];
            start[j] = value;
            let mut end = start;
            end[idx] = high[idx];
            candidates.push((start, end));
        }
    }
    candidates
        .into_iter()
        .min_by_key(|&(s, e)| (depth(s) + depth(e), screen(coord, s).1 + screen(coord, e).1))
        .unwrap_or((low, high))
}

/// The direction plotters draws the ticks of the axis from `begin` to `end` in: left or
/// right, up or down, whichever is more across the axis, away from the view's `middle`.
fn tick_direction(begin: (i32, i32), end: (i32, i32), middle: (i32, i32)) -> (i32, i32) {
    let axis = (end.0 - begin.0, end.1 - begin.1);
    let x_dir = if begin.0 < middle.0 {
        (-TICK_MARK, 0)
    } else {
        (TICK_MARK, 0)
    };
    let y_dir = if begin.1 < middle.1 {
        (0, -TICK_MARK)
    } else {
        (0, TICK_MARK)
    };
    let score = |d: (i32, i32)| (d.0 * axis.0 + d.1 * axis.1).abs();
    if score(x_dir) < score(y_dir) {
        x_dir
    } else {
        y_dir
    }
}

/// The colour of series `k` of `figure`: lines (the true path) black, dot series the palette
/// in their order among the dot series, so that the methods keep the colours of the other
/// figures, whose series are the methods alone.
fn colour(figure: &Path3dFigure, k: usize) -> RGBColor {
    match figure.series.get(k) {
        Some(series) if series.line => TRUE_PATH,
        _ => series_colour(figure.series.iter().take(k).filter(|s| !s.line).count()),
    }
}

/// Draws every run of points of every series on `chart`, each point `p` at `at(p)`: the dot
/// series first, the lines on top of them (a thin true path stays visible through the dots
/// of an exact estimate). A run of one point is drawn as a dot.
fn draw_runs<'a, CT>(
    chart: &mut ChartContext<'a, Supersampled<'a>, CT>,
    figure: &Path3dFigure,
    runs: &[Vec<Vec<[f64; 3]>>],
    at: impl Fn(&[f64; 3]) -> CT::From,
) -> Result<()>
where
    CT: CoordTranslate,
    CT::From: Clone + 'static,
{
    for lines in [false, true] {
        for (k, (series, runs)) in figure.series.iter().zip(runs).enumerate() {
            if series.line != lines {
                continue;
            }
            let colour = colour(figure, k);
            for run in runs {
                if series.line && run.len() > 1 {
                    chart.draw_series(LineSeries::new(
                        run.iter().map(&at),
                        colour.stroke_width(LINE_WIDTH),
                    ))?;
                } else {
                    chart.draw_series(
                        run.iter()
                            .map(|p| Circle::new(at(p), DOT_RADIUS, colour.filled())),
                    )?;
                }
            }
        }
    }
    Ok(())
}

/// One entry per labelled series that has a point to draw, and one for the anchors.
fn legend_entries(figure: &Path3dFigure, runs: &[Vec<Vec<[f64; 3]>>]) -> Vec<Entry> {
    let mut entries: Vec<Entry> = figure
        .series
        .iter()
        .zip(runs)
        .enumerate()
        .filter(|(_, (s, runs))| !s.label.is_empty() && !runs.is_empty())
        .map(|(k, (s, _))| Entry::Series(colour(figure, k), s.line, s.label.clone()))
        .collect();
    if !figure.anchors.is_empty() {
        entries.push(Entry::Anchor);
    }
    entries
}

impl legend::Entry for Entry {
    fn text(&self) -> String {
        match self {
            Entry::Series(_, _, label) => label.clone(),
            Entry::Anchor => "anchor".to_owned(),
        }
    }

    fn symbol(&self, canvas: &Canvas, left: i32, y: i32) -> Result<()> {
        let centre = (left + legend::SYMBOL / 2, y);
        match self {
            Entry::Series(colour, true, _) => legend::line_symbol(canvas, left, y, *colour),
            Entry::Series(colour, false, _) => {
                for dx in [-9, 0, 9] {
                    canvas.draw(&Circle::new(
                        (centre.0 + dx, y),
                        DOT_RADIUS,
                        colour.filled(),
                    ))?;
                }
                Ok(())
            }
            Entry::Anchor => theme::anchor(canvas, centre),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::tests::{helix, path_figure, read_png};

    fn rgb(colour: RGBColor) -> [u8; 3] {
        [colour.0, colour.1, colour.2]
    }

    #[test]
    fn a_path_figure_is_a_png_1600_wide_with_every_series_in_its_colour() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("path.png");
        // The estimates a visible distance apart, so that none hides another.
        let figure = path_figure(0.02, 0.12);
        path3d(&path, &figure).unwrap();
        let image = read_png(&path);
        assert_eq!(image.width, 1600);
        assert!((600..=1300).contains(&image.height), "{}", image.height);
        for k in 0..figure.series.len() {
            let pixels = image.count(rgb(colour(&figure, k)));
            assert!(pixels > 400, "series {k}: {pixels} pixels");
        }
        // The true path is black; the methods keep the line plots' colours, in order.
        assert_eq!(colour(&figure, 0), BLACK);
        for k in 1..figure.series.len() {
            assert_eq!(colour(&figure, k), series_colour(k - 1));
        }
        assert!(image.count([0, 0, 0]) > 1000);
        assert!(image.colours() > 100, "the figure is smoothed");
    }

    #[test]
    fn points_that_are_not_finite_are_left_out_and_break_lines() {
        let nan = f64::NAN;
        let points = [
            [0.0, 0.0, 0.0],
            [1.0, nan, 0.0],
            [2.0, 0.0, 0.0],
            [3.0, 0.0, f64::INFINITY],
            [4.0, 0.0, 0.0],
        ];
        assert_eq!(runs(&points, true).len(), 3);
        assert_eq!(
            runs(&points, false),
            [vec![[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [4.0, 0.0, 0.0]]]
        );

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("path.png");
        let mut figure = path_figure(0.02, 0.0);
        figure.series[1].points = vec![[nan, 0.0, 0.0]];
        path3d(&path, &figure).unwrap();
    }

    #[test]
    fn bad_figures_are_errors_and_write_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("path.png");
        let mut figure = path_figure(0.02, 0.0);
        figure.series.clear();
        let message = path3d(&path, &figure).unwrap_err().to_string();
        assert_eq!(message, "a path figure needs at least one series");

        let mut figure = path_figure(0.02, 0.0);
        for series in &mut figure.series {
            for p in &mut series.points {
                p[2] = f64::NAN;
            }
        }
        let message = path3d(&path, &figure).unwrap_err().to_string();
        assert_eq!(
            message,
            "nothing to draw: every point has an infinite or NaN coordinate"
        );

        let mut figure = path_figure(0.02, 0.0);
        figure.anchors[2][1] = f64::INFINITY;
        let message = path3d(&path, &figure).unwrap_err().to_string();
        assert_eq!(message, "the anchor at (4, inf, 0) is not finite");
        assert!(!path.exists());

        let figure = path_figure(0.02, 0.0);
        let missing = dir.path().join("no such directory").join("path.png");
        let message = format!("{:#}", path3d(&missing, &figure).unwrap_err());
        assert!(message.starts_with("cannot create"), "{message}");
    }

    #[test]
    fn a_single_point_and_a_flat_path_are_drawn() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("path.png");
        let one = Path3dFigure {
            title: "one point".to_owned(),
            series: vec![Path3dSeries {
                label: "truth".to_owned(),
                points: vec![[0.5, -0.5, -2.0]],
                line: true,
            }],
            anchors: Vec::new(),
        };
        path3d(&path, &one).unwrap();
        let flat = Path3dFigure {
            title: "flat".to_owned(),
            series: vec![Path3dSeries {
                label: "truth".to_owned(),
                points: helix(50).into_iter().map(|p| [p[0], p[1], -2.0]).collect(),
                line: true,
            }],
            anchors: Vec::new(),
        };
        path3d(&path, &flat).unwrap();
        assert!(read_png(&path).count(rgb(TRUE_PATH)) > 100);
    }

    #[test]
    fn the_view_is_a_rotation_not_a_mirror_image() {
        // Seen from above, turning from x to y is anticlockwise on screen (y up the screen is
        // minus pixel rows), as it is on a map.
        let matrix = projection();
        let at = |p: [f64; 3]| matrix * plotted(&[1000.0 * p[0], 1000.0 * p[1], 1000.0 * p[2]]);
        let (o, x, y, z) = (
            at([0.0; 3]),
            at([1.0, 0.0, 0.0]),
            at([0.0, 1.0, 0.0]),
            at([0.0, 0.0, 1.0]),
        );
        let (ex, ey) = ((x.0 - o.0, o.1 - x.1), (y.0 - o.0, o.1 - y.1));
        assert!(ex.0 * ey.1 - ex.1 * ey.0 > 0);
        assert!(z.1 < o.1, "z points up the screen");
        assert!(ex.0 > 0, "x points to the right");
    }
}
