//! Plane sections of the region where the geometric forward kinematics places the end
//! effector (the paper's Fig. 7): the intersection of the cables' spherical shells, cut through
//! its centroid, with the shells' boundary circles, the centroid, the bounding box and the
//! true position.
//!
//! The circles are the spheres `|P - A_i| = L_i - R` and `L_i + R` cut by the plane of a
//! section; they are metres across where the region is centimetres, so a panel shows only
//! their arcs inside its view.

use std::f64::consts::TAU;
use std::ops::Range;
use std::path::Path;

use anyhow::{Result, bail};
use plotters::element::DashedPathElement;
use plotters::prelude::{Circle as Dot, PathElement, Polygon, Rectangle};
use plotters::style::{BLACK, Color, RGBColor, WHITE};

use crate::number::count;
use crate::plot::axis::Axis;
use crate::plot::canvas::{self, Canvas, Rect};
use crate::plot::cells::{check_grid, edges};
use crate::plot::colour::colour_map;
use crate::plot::font;
use crate::plot::layout;
use crate::plot::legend::{self, Legend};
use crate::plot::theme::{
    self, Grid, HIGHLIGHT, LEFT_LABELS, LINE_WIDTH, MARGIN, MAX_HEIGHT, NEUTRAL, PANEL_GAP,
    RIGHT_PAD, TICK_SIZE, TITLE_BAND, over_white, series_colour_but_highlight,
};

/// Where the inner or outer sphere of one cable's shell meets the plane of a section, in the
/// plane's coordinates (m).
#[derive(Clone, Debug, PartialEq)]
pub struct Circle {
    /// The centre (m): the anchor projected on the plane.
    pub centre: (f64, f64),
    /// The radius (m), at least zero; a circle of radius zero is not drawn.
    pub radius: f64,
    /// The cable, from 1: picks the colour and the legend entry "cable i".
    pub cable: usize,
    /// The inner sphere (`L_i - R`, drawn dashed) rather than the outer one (`L_i + R`).
    pub inner: bool,
}

/// A point marked on a section (m), e.g. the centroid or the true position.
#[derive(Clone, Debug, PartialEq)]
pub struct Marker {
    /// The point in the plane's coordinates (m).
    pub at: (f64, f64),
    /// The legend entry, which also picks the symbol: "centroid" a black cross, "truth" a red
    /// star, anything else a grey dot; an empty label gives a grey dot without a legend entry.
    pub label: String,
}

/// One plane section of the region, drawn with x and y to the same scale.
///
/// The region is a mask on a grid: `inside[iy * xs.len() + ix]` says whether the cell around
/// `(xs[ix], ys[iy])` (m) belongs to it. Each sample fills the cell from halfway to the
/// previous sample to halfway to the next one.
pub struct SectionPanel<'a> {
    /// Shown above the panel, e.g. "horizontal section z = -2.031 m".
    pub title: String,
    /// The horizontal axis, with its unit, e.g. "x (m)".
    pub x_label: String,
    /// The vertical axis, with its unit, e.g. "z (m)".
    pub y_label: String,
    /// The grid cell centres along the horizontal axis (m), finite and increasing.
    pub xs: &'a [f64],
    /// The grid cell centres along the vertical axis (m), finite and increasing.
    pub ys: &'a [f64],
    /// Whether each cell is in the region, row by row (`ys.len()` rows of `xs.len()`).
    pub inside: &'a [bool],
    /// The shells' boundaries in this plane; only their arcs inside `view` are drawn.
    pub circles: Vec<Circle>,
    /// Points to mark; those outside `view` are not drawn.
    pub markers: Vec<Marker>,
    /// The bounding box of the region in this plane (min corner, max corner) (m).
    pub rectangle: Option<((f64, f64), (f64, f64))>,
    /// What the axes show (min corner, max corner) (m). A side much shorter than the others
    /// of the figure is lengthened about its middle, so that its ticks have room.
    pub view: ((f64, f64), (f64, f64)),
}

/// Plane sections of the region, drawn by [`sections`].
pub struct SectionFigure<'a> {
    /// Shown above the panels, e.g. "Geometric forward kinematics, ARAS-CAM".
    pub title: String,
    /// The panels, up to three in a row, all drawn to one scale (pixels per metre).
    pub panels: Vec<SectionPanel<'a>>,
    /// The number of cables: the legend has one entry for each.
    pub cable_count: usize,
}

/// Draws `figure` to `path` as a PNG 1810 pixels wide for three panels in a row (630 for
/// one, 1220 for two), as high as drawing every panel to the same scale (in pixels per metre,
/// equal on both axes) makes it.
///
/// Fails, before writing anything, when there is no panel, more than [`MAX_CABLES`] cables,
/// a panel's grid and mask do not
/// agree, a value is not finite, a view is empty, a circle's radius is negative or its cable
/// not one of the figure's; and when `path` cannot be written.
pub fn sections(path: &Path, figure: &SectionFigure) -> Result<()> {
    let layout = Layout::of(figure)?;
    canvas::write_png(path, layout.size, |canvas| layout.draw(canvas, figure))
}

/// The most cables a section figure draws: the legend has one entry per cable, and beyond
/// about 430 it leaves the panels no room (400 keeps a margin for longer labels).
pub const MAX_CABLES: usize = 400;

/// The width of one panel with its labels, and the space to the next one.
const PANEL_WIDTH: i32 = 590;
/// Panels in a row, at most.
const COLUMNS: usize = 3;
/// The shortest side of a plotting area (pixels): room for two tick labels.
const MIN_PLOT: i32 = 160;
/// Dashes of the inner circles: drawn, left out (pixels).
const DASH: (u32, u32) = (11, 7);
/// Circles are drawn as polylines with points at most this far apart (pixels).
const ARC_SPACING: f64 = 1.5;

/// The colour of the region: viridis' middle, as if drawn at 35 % opacity on white.
fn region_colour() -> RGBColor {
    over_white(colour_map(0.5), 0.35)
}

/// The colour of cable `cable` (from 1): the line plots' palette without its red, which is
/// the true position's.
fn cable_colour(cable: usize) -> RGBColor {
    series_colour_but_highlight(cable.saturating_sub(1))
}

/// The axis ranges of a panel, x then y (m).
type View = (Range<f64>, Range<f64>);

/// A point of a plane (m).
type Point = (f64, f64);

/// The symbols of markers.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Symbol {
    Centroid,
    Truth,
    Other,
}

impl Symbol {
    fn of(label: &str) -> Symbol {
        match label {
            "centroid" => Symbol::Centroid,
            "truth" => Symbol::Truth,
            _ => Symbol::Other,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
enum LegendEntry {
    Region,
    Cable(usize),
    Outer,
    Inner,
    BoundingBox,
    Marker(Symbol, String),
}

/// Where every part of a figure goes, worked out (and the figure checked) before drawing.
#[derive(Debug)]
struct Layout {
    size: (u32, u32),
    /// The axis ranges of each panel: its view, lengthened where it was too short.
    views: Vec<View>,
    /// The plotting area of each panel.
    plots: Vec<Rect>,
    /// Pixels per metre, on both axes of every panel.
    scale: f64,
    /// The tick step of every axis (m).
    step: f64,
    /// The legend band, and the height of its top.
    legend: Legend<LegendEntry>,
    legend_top: i32,
}

impl Layout {
    fn of(figure: &SectionFigure) -> Result<Layout> {
        check(figure)?;
        font::register()?;
        let n = figure.panels.len();
        let cols = n.min(COLUMNS);
        let rows = layout::rows(n, cols);
        let width = 2 * MARGIN + cols as i32 * PANEL_WIDTH;

        let legend = Legend::wrap(legend_entries(figure), width - 2 * MARGIN)?;
        let fixed_h = layout::fixed_height(rows.len(), legend.height());

        let mut views: Vec<View> = figure
            .panels
            .iter()
            .map(|p| (p.view.0.0..p.view.1.0, p.view.0.1..p.view.1.1))
            .collect();
        // Sides too short for their ticks at the scale the others set are lengthened; that
        // shrinks the scale a little, so a few rounds make every side long enough.
        let mut scale = fitting_scale(&views, &rows, width, fixed_h);
        for _ in 0..4 {
            let shortest = 1.02 * f64::from(MIN_PLOT) / scale;
            let mut lengthened = false;
            for (x, y) in &mut views {
                lengthened |= lengthen(x, shortest);
                lengthened |= lengthen(y, shortest);
            }
            if !lengthened {
                break;
            }
            scale = fitting_scale(&views, &rows, width, fixed_h);
        }
        let pixels = |range: &Range<f64>| ((range.end - range.start) * scale).round() as i32;
        if !scale.is_finite()
            || views
                .iter()
                .any(|(x, y)| pixels(x).min(pixels(y)) < MIN_PLOT / 2)
        {
            bail!(
                "{} do not fit in one figure ({} of {cols}); draw fewer at a time",
                count(n, "panel"),
                count(rows.len(), "row")
            );
        }

        let sizes: Vec<(i32, i32)> = views.iter().map(|(x, y)| (pixels(x), pixels(y))).collect();
        let (plots, top) = layout::centred_rows(&sizes, &rows, width, PANEL_GAP, TITLE_BAND);
        let height = top + legend.height() + MARGIN;
        let step = views
            .iter()
            .zip(&plots)
            .flat_map(|((x, y), plot)| {
                [
                    Axis::fitting_step(x, plot.w, TICK_SIZE),
                    Axis::fitting_step(y, plot.h, TICK_SIZE),
                ]
            })
            .fold(0.0, f64::max);
        Ok(Layout {
            size: (width as u32, height as u32),
            views,
            plots,
            scale,
            step,
            legend,
            legend_top: top,
        })
    }

    fn draw(&self, canvas: &Canvas, figure: &SectionFigure) -> Result<()> {
        theme::title(canvas, &figure.title)?;
        for (k, panel) in figure.panels.iter().enumerate() {
            self.draw_panel(canvas, panel, k)?;
        }
        self.legend.draw(canvas, self.legend_top)
    }

    fn draw_panel(&self, canvas: &Canvas, panel: &SectionPanel, k: usize) -> Result<()> {
        let plot = self.plots[k];
        let view = &self.views[k];
        let (x, y) = view;
        let x_axis = Axis::linear_with_minor_lines(x.clone(), self.step);
        let y_axis = Axis::linear_with_minor_lines(y.clone(), self.step);
        let mut chart = theme::chart(
            canvas,
            plot,
            (&x_axis, &y_axis),
            (&panel.x_label, &panel.y_label),
            Grid::Both,
        )?;

        chart.draw_series(
            region_cells(panel, view)
                .into_iter()
                .map(|corners| Rectangle::new(corners, region_colour().filled())),
        )?;
        let area = chart.plotting_area();
        if let Some((low, high)) = panel.rectangle {
            let corners = [low, (high.0, low.1), high, (low.0, high.1), low];
            for run in clipped(&corners, view) {
                area.draw(&PathElement::new(run, BLACK.stroke_width(LINE_WIDTH)))?;
            }
        }
        let spacing = ARC_SPACING / self.scale;
        for circle in &panel.circles {
            let style = cable_colour(circle.cable).stroke_width(LINE_WIDTH);
            for run in clipped(&arc(circle, view, spacing), view) {
                if circle.inner {
                    area.draw(&DashedPathElement::new(run, DASH.0, DASH.1, style))?;
                } else {
                    area.draw(&PathElement::new(run, style))?;
                }
            }
        }
        // The centroid last, on top of a true position it may hide.
        let mut markers: Vec<&Marker> = panel
            .markers
            .iter()
            .filter(|m| (x.start..=x.end).contains(&m.at.0) && (y.start..=y.end).contains(&m.at.1))
            .collect();
        markers.sort_by_key(|m| match Symbol::of(&m.label) {
            Symbol::Other => 0,
            Symbol::Truth => 1,
            Symbol::Centroid => 2,
        });
        for marker in markers {
            draw_marker(
                canvas,
                Symbol::of(&marker.label),
                chart.backend_coord(&marker.at),
            )?;
        }
        theme::frame(&chart)?;
        theme::caption(canvas, &panel.title, plot, plot.w + LEFT_LABELS)
    }
}

/// Checks what drawing relies on, naming the panel and the offending value.
fn check(figure: &SectionFigure) -> Result<()> {
    if figure.panels.is_empty() {
        bail!("a section figure needs at least one panel");
    }
    if figure.cable_count > MAX_CABLES {
        bail!(
            "a section figure draws at most {MAX_CABLES} cables (its legend has one entry per \
             cable); this one has {}",
            figure.cable_count
        );
    }
    let finite = |points: &[f64]| points.iter().all(|v| v.is_finite());
    for (k, panel) in figure.panels.iter().enumerate() {
        let name = format!("panel {} ({:?})", k + 1, panel.title);
        check_grid(&name, panel.xs, panel.ys, panel.inside.len())?;
        let ((x0, y0), (x1, y1)) = panel.view;
        if !finite(&[x0, y0, x1, y1]) {
            bail!("{name}: the view from ({x0}, {y0}) to ({x1}, {y1}) is not finite");
        }
        if x0 >= x1 || y0 >= y1 {
            bail!("{name}: the view from ({x0}, {y0}) to ({x1}, {y1}) is empty");
        }
        for (i, c) in panel.circles.iter().enumerate() {
            let circle = format!("{name}: circle {} (cable {})", i + 1, c.cable);
            if !finite(&[c.centre.0, c.centre.1, c.radius]) {
                bail!(
                    "{circle} is not finite: centre ({}, {}), radius {}",
                    c.centre.0,
                    c.centre.1,
                    c.radius
                );
            }
            if c.radius < 0.0 {
                bail!("{circle} has a negative radius, {}", c.radius);
            }
            if c.cable == 0 || c.cable > figure.cable_count {
                bail!(
                    "{circle} is not one of the figure's cables 1 to {}",
                    figure.cable_count
                );
            }
        }
        for m in &panel.markers {
            if !finite(&[m.at.0, m.at.1]) {
                bail!(
                    "{name}: the marker {:?} at ({}, {}) is not finite",
                    m.label,
                    m.at.0,
                    m.at.1
                );
            }
        }
        if let Some(((x0, y0), (x1, y1))) = panel.rectangle {
            if !finite(&[x0, y0, x1, y1]) {
                bail!("{name}: the bounding box from ({x0}, {y0}) to ({x1}, {y1}) is not finite");
            }
            if x0 > x1 || y0 > y1 {
                bail!("{name}: the bounding box from ({x0}, {y0}) to ({x1}, {y1}) is upside down");
            }
        }
    }
    Ok(())
}

/// The largest scale (pixels per metre) at which every row of `views` fits in `width` and
/// all rows, with `fixed_h` pixels of titles and labels, in [`MAX_HEIGHT`].
fn fitting_scale(views: &[View], rows: &[Range<usize>], width: i32, fixed_h: i32) -> f64 {
    let span = |r: &Range<f64>| r.end - r.start;
    let across = rows
        .iter()
        .map(|row| {
            let count = row.len() as i32;
            let room =
                width - 2 * MARGIN - count * (LEFT_LABELS + RIGHT_PAD) - (count - 1) * PANEL_GAP;
            f64::from(room) / views[row.clone()].iter().map(|v| span(&v.0)).sum::<f64>()
        })
        .fold(f64::INFINITY, f64::min);
    let tall: f64 = rows
        .iter()
        .map(|row| {
            views[row.clone()]
                .iter()
                .map(|v| span(&v.1))
                .fold(0.0, f64::max)
        })
        .sum();
    across.min(f64::from(MAX_HEIGHT - fixed_h) / tall)
}

/// Lengthens `range` about its middle to `shortest` if it is shorter; whether it was.
fn lengthen(range: &mut Range<f64>, shortest: f64) -> bool {
    if range.end - range.start >= shortest {
        return false;
    }
    let middle = 0.5 * (range.start + range.end);
    *range = middle - 0.5 * shortest..middle + 0.5 * shortest;
    true
}

/// The region of `panel` inside `view` as rectangles (corners in m): the runs of cells in
/// the region along each row, cut at the view.
fn region_cells(panel: &SectionPanel, (x, y): &View) -> Vec<[Point; 2]> {
    let xe = edges(panel.xs);
    let ye = edges(panel.ys);
    let nx = panel.xs.len();
    let mut cells = Vec::new();
    for (iy, row) in panel.inside.chunks_exact(nx).enumerate() {
        let (y0, y1) = (ye[iy].max(y.start), ye[iy + 1].min(y.end));
        let mut ix = 0;
        while ix < nx {
            if !row[ix] {
                ix += 1;
                continue;
            }
            let first = ix;
            while ix < nx && row[ix] {
                ix += 1;
            }
            let (x0, x1) = (xe[first].max(x.start), xe[ix].min(x.end));
            if x0 < x1 && y0 < y1 {
                cells.push([(x0, y0), (x1, y1)]);
            }
        }
    }
    cells
}

/// Points along the part of `circle` that can pass through `view`, at most `spacing` (m)
/// apart: the whole circle when its centre is in the view, else the angles the view spans
/// as seen from the centre, so that a circle a thousand times the view is drawn with as
/// many points as a small one. Empty when the circle misses the view.
fn arc(circle: &Circle, (x, y): &View, spacing: f64) -> Vec<Point> {
    let (cx, cy) = circle.centre;
    let r = circle.radius;
    let nearest = (cx.clamp(x.start, x.end) - cx).hypot(cy.clamp(y.start, y.end) - cy);
    let corners = [
        (x.start, y.start),
        (x.end, y.start),
        (x.end, y.end),
        (x.start, y.end),
    ];
    let farthest = corners
        .iter()
        .map(|(px, py)| (px - cx).hypot(py - cy))
        .fold(0.0, f64::max);
    if r == 0.0 || r < nearest || r > farthest {
        return Vec::new();
    }
    let (from, to) = if nearest == 0.0 {
        (0.0, TAU)
    } else {
        // Seen from outside, the view spans less than half a turn around the direction of
        // its middle; its corners bound that span.
        let middle = (0.5 * (y.start + y.end) - cy).atan2(0.5 * (x.start + x.end) - cx);
        let (low, high) = corners
            .iter()
            .map(|(px, py)| {
                let turn = (py - cy).atan2(px - cx) - middle;
                (turn + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI
            })
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), t| {
                (l.min(t), h.max(t))
            });
        (middle + low, middle + high)
    };
    let n = ((to - from) * r / spacing).ceil().clamp(8.0, 1e5) as usize;
    (0..=n)
        .map(|k| {
            let angle = from + (to - from) * k as f64 / n as f64;
            (cx + r * angle.cos(), cy + r * angle.sin())
        })
        .collect()
}

/// The runs of the polyline `points` inside `view`, each segment cut where it crosses the
/// view's edge.
fn clipped(points: &[Point], view: &View) -> Vec<Vec<Point>> {
    let mut runs = Vec::new();
    let mut run: Vec<Point> = Vec::new();
    let end = |run: &mut Vec<Point>, runs: &mut Vec<Vec<Point>>| {
        if run.len() >= 2 {
            runs.push(std::mem::take(run));
        }
        run.clear();
    };
    for pair in points.windows(2) {
        match clip_segment(pair[0], pair[1], view) {
            Some((a, b)) => {
                if run.last() != Some(&a) {
                    end(&mut run, &mut runs);
                    run.push(a);
                }
                run.push(b);
            }
            None => end(&mut run, &mut runs),
        }
    }
    end(&mut run, &mut runs);
    runs
}

/// The part of the segment from `a` to `b` inside `view` (Liang-Barsky); its ends are `a`
/// and `b` themselves where they are inside.
fn clip_segment(a: Point, b: Point, (x, y): &View) -> Option<(Point, Point)> {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let (mut enter, mut leave) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-dx, a.0 - x.start),
        (dx, x.end - a.0),
        (-dy, a.1 - y.start),
        (dy, y.end - a.1),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else if p < 0.0 {
            enter = enter.max(q / p);
        } else {
            leave = leave.min(q / p);
        }
    }
    if enter > leave {
        return None;
    }
    let at = |t: f64| (a.0 + t * dx, a.1 + t * dy);
    let from = if enter > 0.0 { at(enter) } else { a };
    let to = if leave < 1.0 { at(leave) } else { b };
    Some((from, to))
}

/// The legend: the region, one entry per cable, which line is which sphere, the bounding
/// box and one entry per marker label, each only when something in the figure has it.
fn legend_entries(figure: &SectionFigure) -> Vec<LegendEntry> {
    let panels = &figure.panels;
    let any_circle = |inner: bool| {
        panels
            .iter()
            .any(|p| p.circles.iter().any(|c| c.inner == inner))
    };
    let mut entries = Vec::new();
    if panels.iter().any(|p| p.inside.contains(&true)) {
        entries.push(LegendEntry::Region);
    }
    if panels.iter().any(|p| !p.circles.is_empty()) {
        entries.extend((1..=figure.cable_count).map(LegendEntry::Cable));
    }
    if any_circle(false) {
        entries.push(LegendEntry::Outer);
    }
    if any_circle(true) {
        entries.push(LegendEntry::Inner);
    }
    if panels.iter().any(|p| p.rectangle.is_some()) {
        entries.push(LegendEntry::BoundingBox);
    }
    let mut labels: Vec<&str> = panels
        .iter()
        .flat_map(|p| p.markers.iter().map(|m| m.label.as_str()))
        .filter(|label| !label.is_empty())
        .collect();
    labels.sort_by_key(|label| Symbol::of(label) == Symbol::Other);
    let mut seen = Vec::new();
    for label in labels {
        if !seen.contains(&label) {
            seen.push(label);
            entries.push(LegendEntry::Marker(Symbol::of(label), label.to_owned()));
        }
    }
    entries
}

impl legend::Entry for LegendEntry {
    fn text(&self) -> String {
        match self {
            LegendEntry::Region => "feasible region".to_owned(),
            LegendEntry::Cable(cable) => format!("cable {cable}"),
            LegendEntry::Outer => "outer sphere L + R".to_owned(),
            LegendEntry::Inner => "inner sphere L \u{2212} R".to_owned(),
            LegendEntry::BoundingBox => "bounding box".to_owned(),
            LegendEntry::Marker(_, label) => label.clone(),
        }
    }

    fn symbol(&self, canvas: &Canvas, x: i32, y: i32) -> Result<()> {
        let (left, right) = (x + 1, x + legend::SYMBOL - 1);
        match self {
            LegendEntry::Region => {
                let corners = [(left, y - 9), (right, y + 9)];
                canvas.draw(&Rectangle::new(corners, region_colour().filled()))?;
            }
            LegendEntry::Cable(cable) => legend::line_symbol(canvas, x, y, cable_colour(*cable))?,
            LegendEntry::Outer => legend::line_symbol(canvas, x, y, NEUTRAL)?,
            LegendEntry::Inner => canvas.draw(&DashedPathElement::new(
                [(left, y), (right, y)],
                DASH.0,
                DASH.1 * 3 / 5,
                NEUTRAL.stroke_width(LINE_WIDTH),
            ))?,
            LegendEntry::BoundingBox => {
                let corners = [(left + 3, y - 9), (right - 3, y + 9)];
                canvas.draw(&Rectangle::new(corners, BLACK.stroke_width(LINE_WIDTH)))?;
            }
            LegendEntry::Marker(symbol, _) => {
                draw_marker(canvas, *symbol, (x + legend::SYMBOL / 2, y))?;
            }
        }
        Ok(())
    }
}

/// Draws the marker `symbol` centred on the pixel `(x, y)` of the canvas.
fn draw_marker(canvas: &Canvas, symbol: Symbol, (x, y): (i32, i32)) -> Result<()> {
    match symbol {
        Symbol::Centroid => {
            // A white halo keeps the cross visible on lines and on the region.
            for (colour, size, width) in [(WHITE, 10, 7), (BLACK, 9, 3)] {
                for (dx, dy) in [(size, size), (size, -size)] {
                    canvas.draw(&PathElement::new(
                        vec![(x - dx, y - dy), (x + dx, y + dy)],
                        colour.stroke_width(width),
                    ))?;
                }
            }
        }
        Symbol::Truth => {
            let star: Vec<(i32, i32)> = (0..10)
                .map(|k| {
                    let r = if k % 2 == 0 { 13.0 } else { 5.5 };
                    let angle = std::f64::consts::FRAC_PI_2 + TAU * f64::from(k) / 10.0;
                    (
                        x + (r * angle.cos()).round() as i32,
                        y - (r * angle.sin()).round() as i32,
                    )
                })
                .collect();
            canvas.draw(&Polygon::new(star.clone(), HIGHLIGHT.filled()))?;
            let mut outline = star.clone();
            outline.push(star[0]);
            canvas.draw(&PathElement::new(outline, BLACK.stroke_width(1)))?;
        }
        Symbol::Other => {
            canvas.draw(&Dot::new((x, y), 7, WHITE.filled()))?;
            canvas.draw(&Dot::new((x, y), 5, NEUTRAL.filled()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::tests::{read_png, samples};

    /// The pixel where panel `k` of `layout` draws `(x, y)` (m).
    fn pixel(layout: &Layout, k: usize, (x, y): Point) -> (i32, i32) {
        let plot = layout.plots[k];
        let (xr, yr) = &layout.views[k];
        let fx = (x - xr.start) / (xr.end - xr.start);
        let fy = (yr.end - y) / (yr.end - yr.start);
        (
            plot.x + (fx * f64::from(plot.w)).round() as i32,
            plot.y + (fy * f64::from(plot.h)).round() as i32,
        )
    }

    fn rgb(colour: RGBColor) -> [u8; 3] {
        [colour.0, colour.1, colour.2]
    }

    /// The annuli of two cables, 4.85 m to 5.15 m from (-5, 0) and from (0, -5): they meet
    /// around the origin in a region about 0.3 m across.
    const ANNULI: [(Point, usize); 2] = [((-5.0, 0.0), 1), ((0.0, -5.0), 2)];
    const RADII: (f64, f64) = (4.85, 5.15);

    fn in_annuli((x, y): Point) -> bool {
        ANNULI.iter().all(|&((cx, cy), _)| {
            let d = (x - cx).hypot(y - cy);
            (RADII.0..=RADII.1).contains(&d)
        })
    }

    /// The mask of the annuli over a 200 x 200 grid on the 0.6 m view around the origin.
    fn grid() -> (Vec<f64>, Vec<f64>, Vec<bool>) {
        let xs = samples(-0.3, 0.3, 200);
        let ys = samples(-0.3, 0.3, 200);
        let inside = ys
            .iter()
            .flat_map(|&y| xs.iter().map(move |&x| in_annuli((x, y))))
            .collect();
        (xs, ys, inside)
    }

    fn centroid(xs: &[f64], ys: &[f64], inside: &[bool]) -> Point {
        let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
        for (k, _) in inside.iter().enumerate().filter(|(_, i)| **i) {
            sx += xs[k % xs.len()];
            sy += ys[k / xs.len()];
            n += 1.0;
        }
        (sx / n, sy / n)
    }

    fn panel<'a>(
        title: &str,
        xs: &'a [f64],
        ys: &'a [f64],
        inside: &'a [bool],
    ) -> SectionPanel<'a> {
        let circles = ANNULI
            .iter()
            .flat_map(|&(centre, cable)| {
                [(RADII.0, true), (RADII.1, false)].map(|(radius, inner)| Circle {
                    centre,
                    radius,
                    cable,
                    inner,
                })
            })
            .collect();
        SectionPanel {
            title: title.to_owned(),
            x_label: "x (m)".to_owned(),
            y_label: "y (m)".to_owned(),
            xs,
            ys,
            inside,
            circles,
            markers: vec![
                Marker {
                    at: centroid(xs, ys, inside),
                    label: "centroid".to_owned(),
                },
                Marker {
                    at: (0.02, 0.03),
                    label: "truth".to_owned(),
                },
            ],
            rectangle: Some(((-0.16, -0.16), (0.16, 0.16))),
            view: ((-0.3, -0.3), (0.3, 0.3)),
        }
    }

    /// `n` panels of the two annuli.
    fn two_shells<'a>(
        xs: &'a [f64],
        ys: &'a [f64],
        inside: &'a [bool],
        n: usize,
    ) -> SectionFigure<'a> {
        SectionFigure {
            title: "Intersection of two shells".to_owned(),
            panels: (0..n)
                .map(|k| panel(&format!("section {}", k + 1), xs, ys, inside))
                .collect(),
            cable_count: 2,
        }
    }

    #[test]
    fn sections_are_a_png_with_the_region_filled_and_the_centroid_marked() {
        let (xs, ys, inside) = grid();
        let mut figure = two_shells(&xs, &ys, &inside, 3);
        // A taller view in the second panel: drawn to the same scale, so taller.
        figure.panels[1].view = ((-0.3, -0.5), (0.3, 0.5));
        let layout = Layout::of(&figure).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sections.png");
        sections(&path, &figure).unwrap();

        let image = read_png(&path);
        assert_eq!((image.width, image.height), layout.size);
        assert_eq!(image.width, 1810);
        let (first, second) = (layout.plots[0], layout.plots[1]);
        assert!((first.w - second.w).abs() <= 1 && (first.w - first.h).abs() <= 1);
        assert!((second.h * 3 - second.w * 5).abs() <= 5, "{second:?}");

        assert!(in_annuli((0.07, -0.07)) && !in_annuli((-0.25, 0.25)));
        for k in 0..3 {
            let at = |point| {
                let (x, y) = pixel(&layout, k, point);
                image.pixel(x, y)
            };
            assert_eq!(at((0.07, -0.07)), rgb(region_colour()), "panel {k}");
            assert_ne!(at((-0.25, 0.25)), rgb(region_colour()), "panel {k}");
            // The centroid's black cross.
            let (cx, cy) = pixel(&layout, k, centroid(&xs, &ys, &inside));
            let black = (cx - 8..=cx + 8)
                .flat_map(|x| (cy - 8..=cy + 8).map(move |y| (x, y)))
                .filter(|&(x, y)| image.pixel(x, y) == [0, 0, 0])
                .count();
            assert!(
                black > 20,
                "panel {k}: {black} black pixels at the centroid"
            );
            // The truth's red star.
            let (tx, ty) = pixel(&layout, k, (0.02, 0.03));
            assert_eq!(image.pixel(tx, ty), rgb(HIGHLIGHT), "panel {k}");
        }
        for cable in 1..=2 {
            let pixels = image.count(rgb(cable_colour(cable)));
            assert!(pixels > 1500, "cable {cable}: {pixels} pixels");
        }
    }

    #[test]
    fn the_legend_has_one_entry_per_cable_not_per_circle() {
        let (xs, ys, inside) = grid();
        let mut figure = two_shells(&xs, &ys, &inside, 3);
        figure.panels[2].markers.push(Marker {
            at: (0.1, 0.1),
            label: "start".to_owned(),
        });
        let entries = legend_entries(&figure);
        assert_eq!(
            entries,
            [
                LegendEntry::Region,
                LegendEntry::Cable(1),
                LegendEntry::Cable(2),
                LegendEntry::Outer,
                LegendEntry::Inner,
                LegendEntry::BoundingBox,
                LegendEntry::Marker(Symbol::Centroid, "centroid".to_owned()),
                LegendEntry::Marker(Symbol::Truth, "truth".to_owned()),
                LegendEntry::Marker(Symbol::Other, "start".to_owned()),
            ]
        );
        font::register().unwrap();
        // A narrow figure wraps its legend into lines that fit.
        let lines = Legend::wrap(entries, 600).unwrap().lines;
        assert_eq!(lines.len(), 3);
        let used: Vec<i32> = lines
            .iter()
            .map(|line| {
                line.iter().map(|(_, w)| w).sum::<i32>() + legend::SPACING * (line.len() as i32 - 1)
            })
            .collect();
        let (shortest, longest) = (used.iter().min().unwrap(), used.iter().max().unwrap());
        assert!(*longest <= 600 && 2 * shortest > *longest, "{used:?}");
        let single = two_shells(&xs, &ys, &inside, 1);
        let layout = Layout::of(&single).unwrap();
        assert_eq!(layout.size.0, 630);
        assert!(layout.legend.lines.len() >= 2);
    }

    #[test]
    fn a_circle_a_thousand_times_the_view_is_drawn_as_its_arc_through_the_view() {
        let view: View = (-0.3..0.3, -0.3..0.3);
        // Through the origin, upright there, centred 600 m to the left.
        let huge = Circle {
            centre: (-600.0, 0.0),
            radius: 600.0,
            cable: 1,
            inner: false,
        };
        let points = arc(&huge, &view, 0.001);
        assert!(points.len() < 5000, "{} points", points.len());
        let runs = clipped(&points, &view);
        assert_eq!(runs.len(), 1);
        let run = &runs[0];
        let (first, last) = (run[0], run[run.len() - 1]);
        let sag = 600.0 - (600.0f64.powi(2) - 0.09).sqrt();
        for end in [first, last] {
            assert!((end.1.abs() - 0.3).abs() < 1e-9, "{end:?}");
            assert!((end.0 + sag).abs() < 1e-9, "{end:?}");
        }
        assert!(
            run.windows(2)
                .all(|w| (w[1].1 - w[0].1).abs() <= 0.001 + 1e-12)
        );
        let within = |v: f64| (-0.3..=0.3).contains(&v);
        assert!(run.iter().all(|p| within(p.0) && within(p.1)));

        // A circle inside the view is whole; one that misses it is nothing.
        let small = Circle {
            centre: (0.1, 0.0),
            radius: 0.1,
            ..huge.clone()
        };
        let whole = clipped(&arc(&small, &view, 0.001), &view);
        assert_eq!(whole.len(), 1);
        let (a, b) = (whole[0][0], whole[0][whole[0].len() - 1]);
        assert!((a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12);
        for radius in [0.0, 599.0, 601.0] {
            let missing = Circle {
                radius,
                ..huge.clone()
            };
            assert!(
                clipped(&arc(&missing, &view, 0.001), &view).is_empty(),
                "{radius}"
            );
        }
    }

    /// plotters' dashes along the clipped arcs: the inner circles are drawn in pieces, the
    /// outer ones whole.
    #[test]
    fn inner_circles_are_dashed_and_outer_ones_solid() {
        let (xs, ys, inside) = grid();
        let mut figure = two_shells(&xs, &ys, &inside, 1);
        figure.panels[0].markers.clear();
        figure.panels[0].rectangle = None;
        let layout = Layout::of(&figure).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sections.png");
        sections(&path, &figure).unwrap();
        let image = read_png(&path);
        // Along cable 1's circles (about (-5, 0)), through the view from y = -0.25 to 0.25 m:
        // how often each is in the cable's colour.
        let colour = rgb(cable_colour(1));
        let drawn = |radius: f64| {
            let hits: Vec<bool> = (0..400)
                .map(|k| {
                    let angle = -0.05 + 0.1 * f64::from(k) / 399.0;
                    let at = (-5.0 + radius * angle.cos(), radius * angle.sin());
                    let (px, py) = pixel(&layout, 0, at);
                    (px - 2..=px + 2).any(|x| {
                        let p = image.pixel(x, py);
                        p.iter().zip(colour).all(|(a, b)| a.abs_diff(b) <= 40)
                    })
                })
                .collect();
            let changes = hits.windows(2).filter(|w| w[0] != w[1]).count();
            (hits.iter().filter(|h| **h).count(), changes)
        };
        let (outer, outer_changes) = drawn(RADII.1);
        // Solid but where cable 2's circles cross it.
        assert!(
            outer >= 390 && outer_changes <= 4,
            "{outer}, {outer_changes}"
        );
        let (inner, inner_changes) = drawn(RADII.0);
        assert!(
            (150..350).contains(&inner),
            "{inner} of 400 along the inner circle"
        );
        assert!(inner_changes >= 10, "{inner_changes} dashes and gaps");
    }

    #[test]
    fn bad_figures_are_errors_that_name_the_problem_and_write_nothing() {
        let (xs, ys, inside) = grid();
        let short: &'static [bool] = Vec::leak(vec![false; 39_999]);
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("sections.png");
        let error = |change: &dyn Fn(&mut SectionFigure)| {
            let mut figure = two_shells(&xs, &ys, &inside, 2);
            change(&mut figure);
            let message = sections(&path, &figure).unwrap_err().to_string();
            assert!(!path.exists(), "{message}");
            message
        };
        assert_eq!(
            error(&|f| f.panels.clear()),
            "a section figure needs at least one panel"
        );
        assert_eq!(
            error(&|f| f.panels[1].inside = short),
            "panel 2 (\"section 2\") has 39999 values for a grid of 200 x by 200 y (40000 expected)"
        );
        assert_eq!(
            error(&|f| f.panels[0].xs = &[0.0, f64::NAN]),
            "panel 1 (\"section 1\"): x[1] = NaN is not finite"
        );
        assert_eq!(
            error(&|f| f.panels[0].view = ((0.1, -0.3), (0.1, 0.3))),
            "panel 1 (\"section 1\"): the view from (0.1, -0.3) to (0.1, 0.3) is empty"
        );
        assert_eq!(
            error(&|f| f.panels[0].view.1.1 = f64::INFINITY),
            "panel 1 (\"section 1\"): the view from (-0.3, -0.3) to (0.3, inf) is not finite"
        );
        assert_eq!(
            error(&|f| f.panels[0].circles[2].radius = f64::NAN),
            "panel 1 (\"section 1\"): circle 3 (cable 2) is not finite: centre (0, -5), radius NaN"
        );
        assert_eq!(
            error(&|f| f.panels[0].circles[0].radius = -1.0),
            "panel 1 (\"section 1\"): circle 1 (cable 1) has a negative radius, -1"
        );
        assert_eq!(
            error(&|f| f.panels[1].circles[0].cable = 3),
            "panel 2 (\"section 2\"): circle 1 (cable 3) is not one of the figure's cables 1 to 2"
        );
        assert_eq!(
            error(&|f| f.panels[0].markers[1].at.0 = f64::NAN),
            "panel 1 (\"section 1\"): the marker \"truth\" at (NaN, 0.03) is not finite"
        );
        assert_eq!(
            error(&|f| f.panels[0].rectangle = Some(((0.2, 0.0), (0.1, 0.1)))),
            "panel 1 (\"section 1\"): the bounding box from (0.2, 0) to (0.1, 0.1) is upside down"
        );

        let many = two_shells(&xs, &ys, &inside, 60);
        let message = sections(&path, &many).unwrap_err().to_string();
        assert_eq!(
            message,
            "60 panels do not fit in one figure (20 rows of 3); draw fewer at a time"
        );

        let figure = two_shells(&xs, &ys, &inside, 1);
        let missing = dir.path().join("no such folder").join("sections.png");
        let message = format!("{:#}", sections(&missing, &figure).unwrap_err());
        assert!(message.starts_with("cannot create "), "{message}");
    }

    #[test]
    fn a_view_too_thin_for_its_ticks_is_widened_about_its_middle() {
        let (xs, ys, inside) = grid();
        let mut figure = two_shells(&xs, &ys, &inside, 3);
        figure.panels[2].view = ((-0.3, -0.01), (0.3, 0.01));
        let layout = Layout::of(&figure).unwrap();
        let (x, y) = &layout.views[2];
        assert_eq!(*x, -0.3..0.3);
        assert!(y.start < -0.05 && (y.start + y.end).abs() < 1e-12, "{y:?}");
        assert!(layout.plots.iter().all(|p| p.w.min(p.h) >= MIN_PLOT));
        let scales: Vec<f64> = layout
            .plots
            .iter()
            .zip(&layout.views)
            .flat_map(|(p, (x, y))| {
                [
                    f64::from(p.w) / (x.end - x.start),
                    f64::from(p.h) / (y.end - y.start),
                ]
            })
            .collect();
        assert!(
            scales.iter().all(|s| (s / layout.scale - 1.0).abs() < 0.01),
            "{scales:?}"
        );
    }
}
