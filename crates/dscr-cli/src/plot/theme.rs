//! The one look of every figure: text sizes, the bands and margins around plots, line
//! widths and colours, and the parts every figure draws the same way (titles, captions,
//! framed charts with their axes, anchor symbols).
//!
//! All sizes are in pixels of the final image.

use std::ops::Range;

use anyhow::Result;
use plotters::chart::ChartContext;
use plotters::coord::cartesian::Cartesian2d;
use plotters::prelude::{ChartBuilder, Rectangle, TriangleMarker};
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{BLACK, Color, RGBColor, TextStyle, WHITE};

use super::axis::{Axis, TickedCoord};
use super::canvas::{self, Canvas, Rect, Supersampled};
use super::font;

/// Text of the figure title, above everything else.
pub(super) const TITLE_SIZE: f64 = 34.0;
/// Text of a panel's title, above its plot.
pub(super) const CAPTION_SIZE: f64 = 26.0;
/// Text of an axis title ("x (m)") and of notes.
pub(super) const LABEL_SIZE: f64 = 24.0;
/// Text of tick labels.
pub(super) const TICK_SIZE: f64 = 20.0;
/// Text of legend entries.
pub(super) const LEGEND_SIZE: f64 = 22.0;

/// Width of a figure of several panels side by side: colour maps, a path in 3-D and from
/// above.
pub(super) const WIDE: i32 = 1600;
/// Width and height of a figure of one plot: a line plot, a histogram.
pub(super) const SINGLE: (i32, i32) = (1200, 800);
/// The tallest canvas of a figure of panels; taller data is drawn to a smaller scale.
pub(super) const MAX_HEIGHT: i32 = 1800;
/// Space between the label area of a panel and the plot before it.
pub(super) const PANEL_GAP: i32 = 20;

/// Length of the tick marks; tick labels stand twice as far from the axis.
pub(super) const TICK_MARK: i32 = 6;
/// Empty border around a figure.
pub(super) const MARGIN: i32 = 20;
/// Height of the band with the figure title, from the top of the canvas.
pub(super) const TITLE_BAND: i32 = 80;
/// Height above a plot for its panel title.
pub(super) const CAPTION: i32 = 44;
/// Width left of a plot for its tick labels and y label.
pub(super) const LEFT_LABELS: i32 = 96;
/// Height below a plot for its tick labels and x label.
pub(super) const BOTTOM_LABELS: i32 = 70;
/// Space right of a plot, for its last tick label.
pub(super) const RIGHT_PAD: i32 = 30;

/// Width of thin lines: circles, boxes, paths through many points.
pub(super) const LINE_WIDTH: u32 = 2;
/// Width of the lines of a line plot and of histogram outlines, the figures' only marks.
pub(super) const SERIES_WIDTH: u32 = 3;
/// Size of an anchor's triangle.
pub(super) const ANCHOR_SIZE: i32 = 11;

/// Grid lines at labelled ticks, and between them.
pub(super) const GRID: RGBColor = RGBColor(215, 215, 215);
pub(super) const MINOR_GRID: RGBColor = RGBColor(238, 238, 238);
/// The border of a legend box drawn over a plot.
pub(super) const LEGEND_BORDER: RGBColor = RGBColor(160, 160, 160);
/// Symbols and marks that stand for no series (a legend's key to line styles, a neutral
/// marker).
pub(super) const NEUTRAL: RGBColor = RGBColor(90, 90, 90);
/// What stands out on every figure: a true position.
pub(super) const HIGHLIGHT: RGBColor = RGBColor(214, 39, 40);

/// Tableau 10: distinct hues that stay apart for most colour-blind readers.
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    HIGHLIGHT,
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(127, 127, 127),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
];

/// The colour of series `k` (from 0), the same in every figure: a method keeps its colour
/// from the error histogram to the path figure.
pub(super) fn series_colour(k: usize) -> RGBColor {
    PALETTE[k % PALETTE.len()]
}

/// The colour of series `k` among series that leave [`HIGHLIGHT`] to a true position.
pub(super) fn series_colour_but_highlight(k: usize) -> RGBColor {
    const NOT_HIGHLIGHT: [usize; 9] = [0, 1, 2, 4, 5, 6, 7, 8, 9];
    series_colour(NOT_HIGHLIGHT[k % NOT_HIGHLIGHT.len()])
}

/// `colour` drawn with opacity `alpha` on white.
pub(super) fn over_white(colour: RGBColor, alpha: f64) -> RGBColor {
    let mix = |c: u8| (alpha * f64::from(c) + (1.0 - alpha) * 255.0).round() as u8;
    RGBColor(mix(colour.0), mix(colour.1), mix(colour.2))
}

/// `style`, made smaller (down to half its size) when `text` would be wider than `width`.
pub(super) fn fitted<'a>(
    style: TextStyle<'a>,
    text: &str,
    width: i32,
    canvas: &Canvas,
) -> TextStyle<'a> {
    let size = style.font.get_size();
    let Ok((w, _)) = canvas.estimate_text_size(text, &style) else {
        return style;
    };
    if w as i32 <= width {
        return style;
    }
    let smaller = (size * f64::from(width) / f64::from(w as i32)).max(0.5 * size);
    let font = style.font.resize(smaller);
    TextStyle { font, ..style }
}

/// The figure title, centred across the top band, made smaller when it would reach into the
/// canvas's margins.
pub(super) fn title(canvas: &Canvas, text: &str) -> Result<()> {
    let canvas_width = canvas.dim_in_pixel().0 as i32;
    let (centre, width) = (canvas_width / 2, canvas_width - 2 * MARGIN);
    let style = fitted(font::bold(TITLE_SIZE, &BLACK), text, width, canvas);
    let y = (MARGIN + TITLE_BAND - CAPTION / 2) / 2;
    canvas::text(
        canvas,
        text,
        &style,
        (HPos::Center, VPos::Center),
        (centre, y),
        true,
    )
}

/// A panel's title over `plot`, made smaller when it would be wider than `width`.
pub(super) fn caption(canvas: &Canvas, text: &str, plot: Rect, width: i32) -> Result<()> {
    let style = fitted(font::bold(CAPTION_SIZE, &BLACK), text, width, canvas);
    canvas::text(
        canvas,
        text,
        &style,
        (HPos::Center, VPos::Center),
        (plot.x + plot.w / 2, plot.y - CAPTION / 2),
        true,
    )
}

/// A chart of the canvas, on the axes of an [`Axis`] pair.
pub(super) type Chart<'a> =
    ChartContext<'a, Supersampled<'a>, Cartesian2d<TickedCoord, TickedCoord>>;

/// Which grid lines a chart draws.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Grid {
    /// None: the plot is covered (a colour map).
    None,
    /// Across the vertical axis only (a histogram's counts).
    Horizontal,
    /// At every tick of both axes, light ones between labelled ones.
    Both,
}

/// The chart whose plotting area is `plot`, with the ticks and labels of `axes`, the axis
/// titles `titles` (x, y) and `grid`, its labels in the bands around `plot`.
pub(super) fn chart<'a>(
    canvas: &Canvas<'a>,
    plot: Rect,
    (x, y): (&Axis, &Axis),
    titles: (&str, &str),
    grid: Grid,
) -> Result<Chart<'a>> {
    let area = plot.area(canvas, [0, RIGHT_PAD, BOTTOM_LABELS, LEFT_LABELS]);
    let mut chart = ChartBuilder::on(&area)
        .margin_right(RIGHT_PAD)
        .x_label_area_size(BOTTOM_LABELS)
        .y_label_area_size(LEFT_LABELS)
        .build_cartesian_2d(x.coord(), y.coord())?;
    let x_label = |v: &f64| x.label(v);
    let y_label = |v: &f64| y.label(v);
    let mut mesh = chart.configure_mesh();
    match grid {
        Grid::None => {
            mesh.disable_mesh();
        }
        Grid::Horizontal => {
            mesh.disable_x_mesh();
        }
        Grid::Both => {}
    }
    mesh.bold_line_style(GRID.stroke_width(1))
        .light_line_style(MINOR_GRID.stroke_width(1))
        .x_desc(titles.0)
        .y_desc(titles.1)
        .x_label_formatter(&x_label)
        .y_label_formatter(&y_label)
        .label_style(font::text(TICK_SIZE, &BLACK))
        .axis_desc_style(font::text(LABEL_SIZE, &BLACK))
        .y_label_offset(canvas::text_drop(TICK_SIZE))
        .set_all_tick_mark_size(TICK_MARK)
        .draw()?;
    Ok(chart)
}

/// The black frame around `chart`'s plotting area, drawn over what the plot holds.
pub(super) fn frame(chart: &Chart) -> Result<()> {
    let area = chart.plotting_area();
    let (x, y): (Range<f64>, Range<f64>) = (area.get_x_range(), area.get_y_range());
    area.draw(&Rectangle::new(
        [(x.start, y.start), (x.end, y.end)],
        BLACK.stroke_width(1),
    ))?;
    Ok(())
}

/// An anchor: a black triangle with a white halo, centred on the pixel `at`.
pub(super) fn anchor(canvas: &Canvas, at: (i32, i32)) -> Result<()> {
    canvas.draw(&TriangleMarker::new(at, ANCHOR_SIZE + 3, WHITE.filled()))?;
    canvas.draw(&TriangleMarker::new(at, ANCHOR_SIZE, BLACK.filled()))?;
    Ok(())
}
