//! Colour maps of a value over the x-y plane, one panel per slice (the paper's Figs. 3-5:
//! the kinematic sensitivity over the workspace at four heights).

use std::ops::Range;
use std::path::Path;

use anyhow::{Result, bail};
use plotters::prelude::{ChartBuilder, PathElement, Rectangle};
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{BLACK, Color};

use crate::number::count;
use crate::plot::axis::Axis;
use crate::plot::canvas::{self, Canvas, Rect};
use crate::plot::cells::{check_grid, edges};
use crate::plot::colour::{ColourRange, ColourScale, NOT_FINITE};
use crate::plot::font;
use crate::plot::layout;
use crate::plot::legend::{self, Legend};
use crate::plot::theme::{
    self, BOTTOM_LABELS, CAPTION, Grid, LABEL_SIZE, LEFT_LABELS, MARGIN, MAX_HEIGHT, NEUTRAL,
    RIGHT_PAD, TICK_MARK, TICK_SIZE, TITLE_BAND, WIDE,
};

/// One panel of a colour map: `values[iy * xs.len() + ix]` is the value at
/// `(xs[ix], ys[iy])`, in metres.
///
/// Each value fills the cell around its sample point, from halfway to the previous sample
/// to halfway to the next one (the outer cells are as wide again on their outer side; a
/// single sample gets a cell 1 m wide). Infinite and NaN values (an index at a singularity)
/// are drawn light grey and take no part in the colour range.
pub struct HeatmapPanel<'a> {
    /// Shown above the panel, e.g. "z = -1.5 m".
    pub title: String,
    /// The sample abscissae (m), finite and increasing.
    pub xs: &'a [f64],
    /// The sample ordinates (m), finite and increasing.
    pub ys: &'a [f64],
    /// One value per sample, row by row (`ys.len()` rows of `xs.len()` values).
    pub values: &'a [f64],
}

/// A figure of colour maps over the x-y plane, drawn by [`heatmap`].
pub struct HeatmapFigure<'a> {
    /// Shown above the panels, e.g. "Kinematic sensitivity to anchor x (inf-norm), ARAS-CAM".
    pub title: String,
    /// The quantity and unit of the colour bar, e.g. "sigma (m per m)".
    pub colour_bar_label: String,
    /// The horizontal axis, e.g. "x (m)".
    pub x_label: String,
    /// The vertical axis, e.g. "y (m)".
    pub y_label: String,
    /// The panels, laid out in rows: 1 as 1 x 1, 2 as 1 x 2, 3-4 as 2 x 2, 5-6 as 2 x 3, ...,
    /// 13-16 as 4 x 4, and more in further rows of 4 (the figure grows taller, up to
    /// [`MAX_PANELS`]). All share one pair of axes, spanning every panel and every marker.
    pub panels: Vec<HeatmapPanel<'a>>,
    /// Points (x, y) in metres, e.g. the anchors, drawn as black triangles on every panel
    /// and named "anchor" in the legend.
    pub markers: Vec<(f64, f64)>,
    /// How values are spread over the colours.
    pub scale: ColourScale,
    /// One colour range and colour bar for all panels, so that they compare (`true`), or
    /// one per panel.
    pub shared_scale: bool,
    /// What the grey cells of infinite and NaN values mean, for the legend:
    /// [`NOT_FINITE_LABEL`] for a singular index, "infeasible ..." for a map of margins.
    pub not_finite_label: String,
}

/// The legend's words for grey cells when they are singularities.
pub const NOT_FINITE_LABEL: &str = "infinite or undefined";

/// Draws `figure` to `path` as a PNG 1600 pixels wide, about 1200 high for four panels:
/// the height follows from drawing x and y to the same scale. A figure without a finite
/// value (every point singular) is drawn grey, with a note in place of its colour bar.
///
/// Fails, before writing anything, when there is no panel or more than [`MAX_PANELS`], a
/// panel's grid and values do not agree, a coordinate is not finite, or finite values
/// exist but none can be coloured (none positive on a log scale); and when `path` cannot
/// be written.
pub fn heatmap(path: &Path, figure: &HeatmapFigure) -> Result<()> {
    let layout = Layout::of(figure)?;
    canvas::write_png(path, layout.size, |canvas| layout.draw(canvas, figure))
}

/// The most panels a figure holds.
pub const MAX_PANELS: usize = 64;
/// The most panels side by side.
const MAX_COLUMNS: i32 = 4;
/// The smallest plotting area, in either direction, worth drawing (pixels).
const MIN_PLOT: i32 = 60;
/// Space between a plot (or the panels) and its colour bar.
const BAR_GAP: i32 = 30;
const BAR_WIDTH: i32 = 32;
/// Width right of a colour bar for its tick labels and label.
const BAR_LABELS: i32 = 120;
/// Colour bar ticks are about this far apart (pixels), at least.
const TICK_SPACING: i32 = 60;
/// A colour bar's end gets a tick of its own when no tick is this close (pixels).
const END_TICK_GAP: i32 = 40;

/// Where every part of a figure goes, worked out (and the figure checked) before drawing.
#[derive(Debug)]
struct Layout {
    size: (u32, u32),
    x: Range<f64>,
    y: Range<f64>,
    /// The plotting area of each panel.
    plots: Vec<Rect>,
    /// Each colour bar (one when the scale is shared, else one per panel) and its range;
    /// `None` for a panel without a value to colour.
    bars: Vec<(Rect, Option<ColourRange>)>,
    /// The legend band, and the height of its top.
    legend: Legend<LegendEntry>,
    legend_top: i32,
    /// The tick steps on x and y (m): equal when the scales are.
    step: (f64, f64),
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum LegendEntry {
    Marker,
    /// Grey cells, with what they mean.
    NotFinite(String),
}

impl Layout {
    fn of(figure: &HeatmapFigure) -> Result<Layout> {
        check(figure)?;
        font::register()?;
        let (x, y) = extent(figure);
        let n = figure.panels.len() as i32;
        let cols = (f64::from(n).sqrt().ceil() as i32).clamp(1, MAX_COLUMNS);
        let rows = (n + cols - 1) / cols;
        // Each row beyond [`MAX_COLUMNS`] adds its share to the tallest canvas.
        let max_height = MAX_HEIGHT * rows.max(MAX_COLUMNS) / MAX_COLUMNS;

        let bar_column = BAR_GAP + BAR_WIDTH + BAR_LABELS;
        let (grid_w, panel_bar) = if figure.shared_scale {
            (WIDE - 2 * MARGIN - bar_column, 0)
        } else {
            (WIDE - 2 * MARGIN, bar_column)
        };
        let cell_w = grid_w / cols;
        let room_w = cell_w - LEFT_LABELS - RIGHT_PAD - panel_bar;
        // Equal scales on x and y unless that would make a panel a sliver.
        let data_aspect = (y.end - y.start) / (x.end - x.start);
        let aspect = data_aspect.clamp(0.2, 5.0);
        let equal_scales = aspect == data_aspect;

        let legend = Legend::wrap(legend_entries(figure), WIDE - 2 * MARGIN)?;
        let fixed_h = layout::fixed_height(rows as usize, legend.height());
        let mut plot_w = room_w;
        let mut plot_h = (f64::from(plot_w) * aspect).round() as i32;
        if fixed_h + rows * plot_h > max_height {
            plot_h = (max_height - fixed_h) / rows;
            plot_w = (f64::from(plot_h) / aspect).round() as i32;
        }
        if plot_w < MIN_PLOT || plot_h < MIN_PLOT {
            bail!(
                "{} do not fit in one figure ({} of {cols}); draw fewer at a time",
                count(n as usize, "panel"),
                count(rows as usize, "row")
            );
        }
        let height = fixed_h + rows * plot_h;
        let row_h = CAPTION + plot_h + BOTTOM_LABELS;

        let plots: Vec<Rect> = (0..n)
            .map(|k| Rect {
                x: MARGIN + (k % cols) * cell_w + LEFT_LABELS + (room_w - plot_w) / 2,
                y: TITLE_BAND + (k / cols) * row_h + CAPTION,
                w: plot_w,
                h: plot_h,
            })
            .collect();
        let bars = if figure.shared_scale {
            let values = figure.panels.iter().flat_map(|p| p.values.iter().copied());
            let range = ColourRange::of(figure.scale, values);
            let bar = Rect {
                x: MARGIN + grid_w + BAR_GAP,
                y: plots[0].y,
                w: BAR_WIDTH,
                h: (rows - 1) * row_h + plot_h,
            };
            vec![(bar, range)]
        } else {
            figure
                .panels
                .iter()
                .zip(&plots)
                .map(|(panel, plot)| {
                    let bar = Rect {
                        x: plot.x + plot.w + BAR_GAP,
                        w: BAR_WIDTH,
                        ..*plot
                    };
                    (
                        bar,
                        ColourRange::of(figure.scale, panel.values.iter().copied()),
                    )
                })
                .collect()
        };
        let any_finite = || {
            figure
                .panels
                .iter()
                .any(|p| p.values.iter().any(|v| v.is_finite()))
        };
        if bars.iter().all(|(_, range)| range.is_none()) && any_finite() {
            bail!("no value can be coloured: none is positive, as a log scale needs");
        }
        let mut step = (
            Axis::fitting_step(&x, plot_w, TICK_SIZE),
            Axis::fitting_step(&y, plot_h, TICK_SIZE),
        );
        if equal_scales {
            step = (step.0.max(step.1), step.0.max(step.1));
        }
        Ok(Layout {
            size: (WIDE as u32, height as u32),
            step,
            x,
            y,
            plots,
            bars,
            legend_top: height - MARGIN - legend.height(),
            legend,
        })
    }

    /// The colour range of panel `k`.
    fn colours(&self, k: usize) -> Option<&ColourRange> {
        self.bars.get(k).or(self.bars.first())?.1.as_ref()
    }

    fn draw(&self, canvas: &Canvas, figure: &HeatmapFigure) -> Result<()> {
        theme::title(canvas, &figure.title)?;
        let x_axis = Axis::linear_with_step(self.x.clone(), self.step.0);
        let y_axis = Axis::linear_with_step(self.y.clone(), self.step.1);
        for (k, (panel, plot)) in figure.panels.iter().zip(&self.plots).enumerate() {
            self.draw_panel(
                canvas,
                figure,
                panel,
                *plot,
                (&x_axis, &y_axis),
                self.colours(k),
            )?;
        }
        for (bar, range) in &self.bars {
            match range {
                Some(range) => draw_colour_bar(canvas, *bar, range, &figure.colour_bar_label)?,
                None => draw_no_colour_bar(canvas, *bar)?,
            }
        }
        self.legend.draw(canvas, self.legend_top)
    }

    fn draw_panel(
        &self,
        canvas: &Canvas,
        figure: &HeatmapFigure,
        panel: &HeatmapPanel,
        plot: Rect,
        (x_axis, y_axis): (&Axis, &Axis),
        colours: Option<&ColourRange>,
    ) -> Result<()> {
        let mut chart = theme::chart(
            canvas,
            plot,
            (x_axis, y_axis),
            (&figure.x_label, &figure.y_label),
            Grid::None,
        )?;

        let xe = edges(panel.xs);
        let ye = edges(panel.ys);
        let nx = panel.xs.len();
        let cells = panel.values.iter().enumerate().map(|(k, &value)| {
            let (ix, iy) = (k % nx, k / nx);
            let colour = colours.map_or(NOT_FINITE, |c| c.colour(value));
            Rectangle::new(
                [(xe[ix], ye[iy]), (xe[ix + 1], ye[iy + 1])],
                colour.filled(),
            )
        });
        chart.draw_series(cells)?;
        theme::frame(&chart)?;
        for marker in &figure.markers {
            theme::anchor(canvas, chart.backend_coord(marker))?;
        }
        theme::caption(canvas, &panel.title, plot, plot.w)
    }
}

/// Checks what drawing relies on, naming the panel and the offending value.
fn check(figure: &HeatmapFigure) -> Result<()> {
    if figure.panels.is_empty() {
        bail!("a heat map needs at least one panel");
    }
    if figure.panels.len() > MAX_PANELS {
        bail!(
            "{} panels do not fit in one figure; at most {MAX_PANELS}",
            figure.panels.len()
        );
    }
    for (k, panel) in figure.panels.iter().enumerate() {
        let name = format!("panel {} ({:?})", k + 1, panel.title);
        check_grid(&name, panel.xs, panel.ys, panel.values.len())?;
    }
    if let Some((x, y)) = figure
        .markers
        .iter()
        .find(|(x, y)| !x.is_finite() || !y.is_finite())
    {
        bail!("the marker at ({x}, {y}) is not finite");
    }
    Ok(())
}

/// The x and y ranges of the axes: every cell of every panel, and every marker with a
/// margin so that its symbol is not cut.
fn extent(figure: &HeatmapFigure) -> (Range<f64>, Range<f64>) {
    let span = |ends: Vec<f64>| {
        ends.into_iter()
            .fold(f64::INFINITY..f64::NEG_INFINITY, |r, v| {
                r.start.min(v)..r.end.max(v)
            })
    };
    let outer = |samples: &[f64]| {
        let e = edges(samples);
        [e[0], e[e.len() - 1]]
    };
    let mut x = span(
        figure
            .panels
            .iter()
            .flat_map(|p| outer(p.xs))
            .chain(figure.markers.iter().map(|m| m.0))
            .collect(),
    );
    let mut y = span(
        figure
            .panels
            .iter()
            .flat_map(|p| outer(p.ys))
            .chain(figure.markers.iter().map(|m| m.1))
            .collect(),
    );
    if !figure.markers.is_empty() {
        let pad = 0.04 * (x.end - x.start).max(y.end - y.start);
        x = x.start - pad..x.end + pad;
        y = y.start - pad..y.end + pad;
    }
    (x, y)
}

fn legend_entries(figure: &HeatmapFigure) -> Vec<LegendEntry> {
    let mut entries = Vec::new();
    if !figure.markers.is_empty() {
        entries.push(LegendEntry::Marker);
    }
    if figure
        .panels
        .iter()
        .any(|p| p.values.iter().any(|v| !v.is_finite()))
    {
        entries.push(LegendEntry::NotFinite(figure.not_finite_label.clone()));
    }
    entries
}

/// A vertical colour bar in `bar` with ticks and `label` on its right.
fn draw_colour_bar(canvas: &Canvas, bar: Rect, colours: &ColourRange, label: &str) -> Result<()> {
    // The ends are labelled too when no tick is near them, so that the bar says how far
    // its colours reach.
    let end_gap = f64::from(END_TICK_GAP) / f64::from(bar.h.max(1));
    let axis = colours
        .axis((bar.h / TICK_SPACING).max(2) as usize)
        .with_end_ticks(end_gap);
    let area = bar.area(canvas, [0, BAR_LABELS, 0, 0]);
    let range = colours.range();
    let mut chart = ChartBuilder::on(&area)
        .right_y_label_area_size(BAR_LABELS)
        .build_cartesian_2d(0.0..1.0, axis.coord())?;
    let tick_label = |v: &f64| axis.label(v);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_label_formatter(&tick_label)
        .label_style(font::text(TICK_SIZE, &BLACK))
        .y_label_offset(canvas::text_drop(TICK_SIZE))
        .set_all_tick_mark_size(TICK_MARK)
        .draw()?;
    // The label beside the widest tick label, reading upwards.
    let tick_style = font::text(TICK_SIZE, &BLACK);
    let widest = axis
        .labels()
        .iter()
        .filter_map(|l| canvas.estimate_text_size(l, &tick_style).ok())
        .map(|(w, _)| w as i32)
        .max()
        .unwrap_or(0);
    let style = theme::fitted(font::text(LABEL_SIZE, &BLACK), label, bar.h, canvas);
    let x = bar.x + bar.w + 3 * TICK_MARK + widest + 12 + (LABEL_SIZE / 2.0) as i32;
    canvas::text(
        canvas,
        label,
        &style,
        (HPos::Center, VPos::Center),
        (x, bar.y + bar.h / 2),
        false,
    )?;
    let strips = bar.h.max(1);
    let span = range.end - range.start;
    chart.draw_series((0..strips).map(|k| {
        let low = range.start + span * f64::from(k) / f64::from(strips);
        let high = range.start + span * f64::from(k + 1) / f64::from(strips);
        Rectangle::new(
            [(0.0, low), (1.0, high)],
            colours.colour_at(0.5 * (low + high)).filled(),
        )
    }))?;
    chart.plotting_area().draw(&Rectangle::new(
        [(0.0, range.start), (1.0, range.end)],
        BLACK.stroke_width(1),
    ))?;
    for &c in axis.light() {
        let (x, y) = chart.backend_coord(&(1.0, c));
        canvas.draw(&PathElement::new(
            vec![(x, y), (x + TICK_MARK / 2, y)],
            BLACK.stroke_width(1),
        ))?;
    }
    Ok(())
}

/// In place of a colour bar when no value has a colour: a grey bar that says so.
fn draw_no_colour_bar(canvas: &Canvas, bar: Rect) -> Result<()> {
    let corners = [(bar.x, bar.y), (bar.x + bar.w, bar.y + bar.h)];
    canvas.draw(&Rectangle::new(corners, NOT_FINITE.filled()))?;
    canvas.draw(&Rectangle::new(corners, BLACK.stroke_width(1)))?;
    let note = "no finite value: every point singular or undefined";
    let style = theme::fitted(font::text(LABEL_SIZE, &BLACK), note, bar.h, canvas);
    canvas::text(
        canvas,
        note,
        &style,
        (HPos::Center, VPos::Center),
        (
            bar.x + bar.w + 12 + (LABEL_SIZE / 2.0) as i32,
            bar.y + bar.h / 2,
        ),
        false,
    )
}

impl legend::Entry for LegendEntry {
    fn text(&self) -> String {
        match self {
            LegendEntry::Marker => "anchor".to_owned(),
            LegendEntry::NotFinite(label) => label.clone(),
        }
    }

    fn symbol(&self, canvas: &Canvas, left: i32, y: i32) -> Result<()> {
        let centre = left + legend::SYMBOL / 2;
        match self {
            LegendEntry::Marker => theme::anchor(canvas, (centre, y)),
            LegendEntry::NotFinite(_) => {
                let half = 9;
                let corners = [(centre - half, y - half), (centre + half, y + half)];
                canvas.draw(&Rectangle::new(corners, NOT_FINITE.filled()))?;
                canvas.draw(&Rectangle::new(corners, NEUTRAL.stroke_width(1)))?;
                Ok(())
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::colour::colour_map;
    use crate::plot::tests::{ANCHORS, figure, peak, read_png, samples};
    use plotters::style::RGBColor;

    /// The pixel where panel `k` of `layout` draws `(x, y)` (m).
    fn pixel(layout: &Layout, k: usize, (x, y): (f64, f64)) -> (i32, i32) {
        let plot = layout.plots[k];
        let fx = (x - layout.x.start) / (layout.x.end - layout.x.start);
        let fy = (layout.y.end - y) / (layout.y.end - layout.y.start);
        (
            plot.x + (fx * f64::from(plot.w)).round() as i32,
            plot.y + (fy * f64::from(plot.h)).round() as i32,
        )
    }

    fn rgb(colour: RGBColor) -> [u8; 3] {
        [colour.0, colour.1, colour.2]
    }

    fn near(a: [u8; 3], b: [u8; 3]) -> bool {
        a.iter().zip(b).all(|(a, b)| a.abs_diff(b) <= 4)
    }

    /// Four panels over the ARAS-CAM workspace, panel k peaking at k + 1 at the origin;
    /// panel 2 infinite at (2.45, 0).
    fn four_panels() -> (Vec<f64>, Vec<f64>, Vec<Vec<f64>>) {
        let xs = samples(-3.5, 3.5, 41);
        let ys = samples(-2.5, 2.5, 31);
        let mut values: Vec<Vec<f64>> = (1..=4).map(|k| peak(&xs, &ys, f64::from(k))).collect();
        values[1][15 * 41 + 34] = f64::INFINITY;
        (xs, ys, values)
    }

    /// `figure`'s layout, and the PNG `heatmap` draws of it.
    fn drawn(figure: &HeatmapFigure) -> (Layout, crate::plot::tests::Image) {
        let layout = Layout::of(figure).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("map.png");
        heatmap(&path, figure).unwrap();
        (layout, read_png(&path))
    }

    #[test]
    fn a_shared_log_map_is_a_png_with_the_top_colour_at_the_peak_and_grey_at_infinity() {
        let (xs, ys, values) = four_panels();
        let figure = figure(&xs, &ys, &values, ColourScale::Log, true);
        let (layout, image) = drawn(&figure);
        assert_eq!((image.width, image.height), layout.size);
        assert_eq!(image.width, 1600);
        assert!((1000..=1400).contains(&image.height), "{}", image.height);
        assert!(image.colours() > 500, "{} colours", image.colours());
        let at = |k, point| {
            let (x, y) = pixel(&layout, k, point);
            image.pixel(x, y)
        };
        // The highest value of all (panel 4 at the origin) and the lowest (panel 1 in a
        // corner) take the ends of the colour map; panel 1's peak, a quarter of panel 4's,
        // does not reach the top: the scale is shared.
        assert_eq!(at(3, (0.0, 0.0)), rgb(colour_map(1.0)));
        assert_eq!(at(0, (-3.5, -2.5)), rgb(colour_map(0.0)));
        assert_eq!(at(0, (3.5, 2.5)), rgb(colour_map(0.0)));
        assert_ne!(at(0, (0.0, 0.0)), rgb(colour_map(1.0)));
        // On the log scale panel 1's peak (10) sits at log10(10 / lowest) / log10(40 / lowest)
        // of the colour map.
        let finite = || values.iter().flatten().copied().filter(|v| v.is_finite());
        let lowest = finite().fold(f64::INFINITY, f64::min).log10();
        let highest = finite().fold(0.0, f64::max).log10();
        let fraction = (values[0][15 * 41 + 20].log10() - lowest) / (highest - lowest);
        assert!((fraction - 0.79).abs() < 0.01, "{fraction}");
        assert_eq!(at(0, (0.0, 0.0)), rgb(colour_map(fraction)));
        assert_eq!(at(1, (xs[34], 0.0)), rgb(NOT_FINITE));
        assert_ne!(at(1, (xs[30], 0.0)), rgb(NOT_FINITE));
        for anchor in ANCHORS {
            assert_eq!(at(2, anchor), [0, 0, 0], "anchor {anchor:?}");
        }

        let (bar, _) = layout.bars[0];
        assert_eq!(layout.bars.len(), 1);
        let middle = bar.x + bar.w / 2;
        assert!(near(image.pixel(middle, bar.y + 1), rgb(colour_map(1.0))));
        assert!(near(
            image.pixel(middle, bar.y + bar.h - 2),
            rgb(colour_map(0.0))
        ));
        // The bar is as tall as the panels, top of the first row to bottom of the last.
        assert_eq!(bar.y, layout.plots[0].y);
        assert_eq!(bar.y + bar.h, layout.plots[3].y + layout.plots[3].h);
    }

    #[test]
    fn per_panel_scales_give_every_panel_the_whole_colour_map() {
        let (xs, ys, values) = four_panels();
        let figure = figure(&xs, &ys, &values, ColourScale::Linear, false);
        let (layout, image) = drawn(&figure);
        assert_eq!(layout.bars.len(), 4);
        for k in 0..4 {
            let (x, y) = pixel(&layout, k, (0.0, 0.0));
            assert_eq!(image.pixel(x, y), rgb(colour_map(1.0)), "panel {k}");
            let (x, y) = pixel(&layout, k, (-3.5, 2.5));
            assert_eq!(image.pixel(x, y), rgb(colour_map(0.0)), "panel {k}");
        }
    }

    #[test]
    fn the_panels_are_laid_out_in_rows_with_x_and_y_to_the_same_scale() {
        let xs = samples(-3.5, 3.5, 8);
        let ys = samples(-2.5, 2.5, 6);
        for (n, rows, cols) in [
            (1, 1, 1),
            (2, 1, 2),
            (3, 2, 2),
            (4, 2, 2),
            (5, 2, 3),
            (6, 2, 3),
        ] {
            let values = vec![peak(&xs, &ys, 1.0); n];
            let layout = Layout::of(&figure(&xs, &ys, &values, ColourScale::Log, true)).unwrap();
            let distinct = |key: fn(&Rect) -> i32| {
                let mut keys: Vec<i32> = layout.plots.iter().map(key).collect();
                keys.sort_unstable();
                keys.dedup();
                keys.len()
            };
            assert_eq!(
                (distinct(|p| p.y), distinct(|p| p.x)),
                (rows, cols),
                "{n} panels"
            );
            let plot = layout.plots[0];
            let x_scale = f64::from(plot.w) / (layout.x.end - layout.x.start);
            let y_scale = f64::from(plot.h) / (layout.y.end - layout.y.start);
            assert!((x_scale / y_scale - 1.0).abs() < 0.01, "{n} panels");
            // Every anchor is inside the axes.
            assert!(layout.x.start < -4.0 && layout.x.end > 4.0 && layout.y.start < -3.0);
            assert_eq!(layout.step.0, layout.step.1);
        }
    }

    #[test]
    fn bad_figures_are_errors_that_name_the_problem_and_write_nothing() {
        let xs = [0.0, 1.0];
        let ys = [0.0, 1.0];
        let values = [vec![1.0, 2.0, 3.0, 4.0]];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("map.png");
        let error = |change: &dyn Fn(&mut HeatmapFigure)| {
            let mut figure = figure(&xs, &ys, &values, ColourScale::Log, true);
            change(&mut figure);
            let message = heatmap(&path, &figure).unwrap_err().to_string();
            assert!(!path.exists(), "{message}");
            message
        };
        assert_eq!(
            error(&|f| f.panels.clear()),
            "a heat map needs at least one panel"
        );
        assert_eq!(
            error(&|f| f.panels[0].values = &[1.0, 2.0, 3.0]),
            "panel 1 (\"z = -0.5 m\") has 3 values for a grid of 2 x by 2 y (4 expected)"
        );
        assert_eq!(
            error(&|f| f.panels[0].xs = &[]),
            "panel 1 (\"z = -0.5 m\") has no x values"
        );
        assert_eq!(
            error(&|f| f.panels[0].ys = &[1.0, 0.0]),
            "panel 1 (\"z = -0.5 m\"): the y values must increase, but y[1] = 0 follows 1"
        );
        assert_eq!(
            error(&|f| f.panels[0].xs = &[0.0, f64::NAN]),
            "panel 1 (\"z = -0.5 m\"): x[1] = NaN is not finite"
        );
        assert_eq!(
            error(&|f| f.markers.push((f64::INFINITY, 0.0))),
            "the marker at (inf, 0) is not finite"
        );
        assert_eq!(
            error(&|f| f.panels[0].values = &[f64::INFINITY, 0.0, -1.0, f64::NAN]),
            "no value can be coloured: none is positive, as a log scale needs"
        );

        let many = vec![values[0].clone(); MAX_PANELS + 1];
        let too_many = figure(&xs, &ys, &many, ColourScale::Log, false);
        let message = heatmap(&path, &too_many).unwrap_err().to_string();
        assert_eq!(message, "65 panels do not fit in one figure; at most 64");

        let figure = figure(&xs, &ys, &values, ColourScale::Linear, true);
        let missing = dir.path().join("no such folder").join("map.png");
        let message = format!("{:#}", heatmap(&missing, &figure).unwrap_err());
        assert!(message.starts_with("cannot create "), "{message}");
    }

    /// Up to 16 panels in a square, then rows of 4 in a taller figure, each panel as big as
    /// in a 4 x 4 figure, with the colour bar from the first row to the last.
    #[test]
    fn many_panels_go_in_rows_of_four() {
        let xs = samples(-3.5, 3.5, 8);
        let ys = samples(-2.5, 2.5, 6);
        let layout = |n: usize, shared| {
            let values = vec![peak(&xs, &ys, 1.0); n];
            Layout::of(&figure(&xs, &ys, &values, ColourScale::Log, shared)).unwrap()
        };
        let sixteen = layout(16, true);
        for (n, rows) in [(17, 5), (50, 13), (MAX_PANELS, 16)] {
            let many = layout(n, true);
            assert_eq!(many.plots.len(), n);
            let columns: std::collections::BTreeSet<i32> = many.plots.iter().map(|p| p.x).collect();
            assert_eq!(columns.len(), 4, "{n} panels");
            assert_eq!(
                many.plots[n - 1].y,
                many.plots[4 * (rows - 1)].y,
                "{n} panels"
            );
            assert_eq!(
                (many.plots[0].w, many.plots[0].h),
                (sixteen.plots[0].w, sixteen.plots[0].h)
            );
            let (bar, _) = many.bars[0];
            let last = many.plots[n - 1];
            assert_eq!(bar.y + bar.h, last.y + last.h, "{n} panels");
            assert!(many.size.1 > sixteen.size.1);
        }
        // Per-panel colour bars still leave each panel room.
        assert!(layout(50, false).plots[0].w >= MIN_PLOT);
    }

    /// Every point singular: grey panels, and a grey bar that says so instead of colours.
    #[test]
    fn a_map_without_a_finite_value_is_drawn_grey_with_a_note() {
        let xs = samples(-3.5, 3.5, 8);
        let ys = samples(-2.5, 2.5, 6);
        let values = vec![vec![f64::INFINITY; 48]; 4];
        let figure = figure(&xs, &ys, &values, ColourScale::Log, true);
        let (layout, image) = drawn(&figure);
        for k in 0..4 {
            let (x, y) = pixel(&layout, k, (0.0, 0.0));
            assert_eq!(image.pixel(x, y), rgb(NOT_FINITE), "panel {k}");
        }
        let (bar, range) = &layout.bars[0];
        assert_eq!(*range, None);
        assert_eq!(image.pixel(bar.x + bar.w / 2, bar.y + 5), rgb(NOT_FINITE));
        // The note beside the bar: dark text pixels.
        let x = bar.x + bar.w + 12 + (LABEL_SIZE / 2.0) as i32;
        let dark = (bar.y..bar.y + bar.h)
            .filter(|&y| image.pixel(x, y).iter().all(|&c| c < 100))
            .count();
        assert!(dark > 20, "{dark} dark pixels");
    }
}
