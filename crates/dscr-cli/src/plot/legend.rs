//! Legends: a band below the plots, its entries wrapped into lines of about equal length,
//! or a box in a corner of a single plot.

use anyhow::Result;
use plotters::prelude::{PathElement, SeriesLabelPosition};
use plotters::style::text_anchor::{HPos, VPos};
use plotters::style::{BLACK, Color, RGBColor, WHITE};

use super::canvas::{self, Canvas};
use super::font;
use super::theme::{self, Chart, LEGEND_BORDER, LEGEND_SIZE};

/// Width of an entry's symbol, and the space between it and its text.
pub(super) const SYMBOL: i32 = 30;
const SYMBOL_GAP: i32 = 10;
/// Space between entries on a line.
pub(super) const SPACING: i32 = 30;
/// Height of one line of a legend band, and the space above the band.
const LINE: i32 = 38;
const PAD: i32 = 14;
/// A corner legend's distance from the plot's frame.
pub(super) const CORNER_MARGIN: i32 = 16;
/// Width of a corner legend's symbols, and the height of its lines.
pub(super) const CORNER_SYMBOL: i32 = 40;
pub(super) const CORNER_LINE: i32 = 32;

/// One entry of a legend band: a symbol and its text.
pub(super) trait Entry: Clone {
    /// The entry's text.
    fn text(&self) -> String;

    /// Draws the symbol in the `SYMBOL` pixels from `left`, centred on height `y`.
    fn symbol(&self, canvas: &Canvas, left: i32, y: i32) -> Result<()>;
}

/// A legend band: its entries, each with its width, in lines.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct Legend<E> {
    pub(super) lines: Vec<Vec<(E, i32)>>,
}

impl<E: Entry> Legend<E> {
    /// `entries` in as few lines no wider than `width` as they fit in, the lines about
    /// equally long.
    pub(super) fn wrap(entries: Vec<E>, width: i32) -> Result<Self> {
        let style = font::text(LEGEND_SIZE, &BLACK);
        let mut sized = Vec::with_capacity(entries.len());
        for entry in entries {
            let (text_w, _) = style.font.box_size(&entry.text())?;
            let w = SYMBOL + SYMBOL_GAP + text_w as i32;
            sized.push((entry, w));
        }
        let count = fill(&sized, width).len();
        // The narrowest lines that take no more of them.
        let total = sized.iter().map(|(_, w)| w + SPACING).sum::<i32>();
        let mut limit = total / count.max(1) as i32;
        while limit < width && fill(&sized, limit).len() > count {
            limit += 10;
        }
        Ok(Legend {
            lines: fill(&sized, limit.min(width)),
        })
    }

    /// The height of the band (pixels), the space above it included; 0 without entries.
    pub(super) fn height(&self) -> i32 {
        if self.lines.is_empty() {
            0
        } else {
            PAD + self.lines.len() as i32 * LINE
        }
    }

    /// Draws the band from height `top` down, each line centred on the canvas.
    pub(super) fn draw(&self, canvas: &Canvas, top: i32) -> Result<()> {
        let width = canvas.dim_in_pixel().0 as i32;
        let style = font::text(LEGEND_SIZE, &BLACK);
        for (k, line) in self.lines.iter().enumerate() {
            let y = top + PAD + k as i32 * LINE + LINE / 2;
            let total =
                line.iter().map(|(_, w)| w).sum::<i32>() + SPACING * (line.len() as i32 - 1);
            let mut x = (width - total) / 2;
            for (entry, w) in line {
                entry.symbol(canvas, x, y)?;
                canvas::text(
                    canvas,
                    &entry.text(),
                    &style,
                    (HPos::Left, VPos::Center),
                    (x + SYMBOL + SYMBOL_GAP, y),
                    true,
                )?;
                x += w + SPACING;
            }
        }
        Ok(())
    }
}

/// `entries` in order, as many to a line as fit in `width` (an entry wider than that on a
/// line of its own).
fn fill<E: Clone>(entries: &[(E, i32)], width: i32) -> Vec<Vec<(E, i32)>> {
    let mut lines: Vec<Vec<(E, i32)>> = Vec::new();
    let mut used = 0;
    for (entry, w) in entries {
        match lines.last_mut() {
            Some(line) if used + SPACING + w <= width => {
                line.push((entry.clone(), *w));
                used += SPACING + w;
            }
            _ => {
                lines.push(vec![(entry.clone(), *w)]);
                used = *w;
            }
        }
    }
    lines
}

/// A legend symbol: a line across the symbol's width in `colour`.
pub(super) fn line_symbol(canvas: &Canvas, left: i32, y: i32, colour: RGBColor) -> Result<()> {
    canvas.draw(&PathElement::new(
        vec![(left + 1, y), (left + SYMBOL - 1, y)],
        colour.stroke_width(theme::LINE_WIDTH + 1),
    ))?;
    Ok(())
}

/// Draws the labels `chart`'s series were given in a box in the `corner` of its plot.
pub(super) fn corner(chart: &mut Chart, corner: SeriesLabelPosition) -> Result<()> {
    chart
        .configure_series_labels()
        .position(corner)
        .margin(CORNER_MARGIN)
        .legend_area_size(CORNER_SYMBOL)
        .label_font(font::text(LEGEND_SIZE, &BLACK))
        .background_style(WHITE.mix(0.9))
        .border_style(LEGEND_BORDER)
        .draw()?;
    Ok(())
}
