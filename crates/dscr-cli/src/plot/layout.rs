//! Where the parts of a figure go: the title band at the top, panels in rows below it (each
//! a plot with its caption above, its labels left and below), the legend band at the bottom.

use std::ops::Range;

use super::canvas::Rect;
use super::theme::{BOTTOM_LABELS, CAPTION, LEFT_LABELS, MARGIN, RIGHT_PAD, TITLE_BAND};

/// The plotting area of a `width` x `height` figure of one plot without a caption.
pub(super) const fn single_plot(width: i32, height: i32) -> Rect {
    let top = TITLE_BAND - 4;
    Rect {
        x: MARGIN + LEFT_LABELS,
        y: top,
        w: width - MARGIN - LEFT_LABELS - 2 * MARGIN,
        h: height - top - BOTTOM_LABELS - 16,
    }
}

/// `n` panels in rows of `columns`: the panels of each row.
pub(super) fn rows(n: usize, columns: usize) -> Vec<Range<usize>> {
    let columns = columns.max(1);
    (0..n)
        .step_by(columns)
        .map(|first| first..(first + columns).min(n))
        .collect()
}

/// The height of a figure's parts other than its plots (pixels): the title band, the caption
/// and labels of `rows` rows of panels, a legend band `legend` high and the bottom margin.
pub(super) fn fixed_height(rows: usize, legend: i32) -> i32 {
    TITLE_BAND + rows as i32 * (CAPTION + BOTTOM_LABELS) + legend + MARGIN
}

/// The plotting areas of rows of panels with plots of `sizes` (width, height), from height
/// `top` down on a canvas `width` wide, each row centred with `gap` between its panels'
/// labels; and the height below the last row.
pub(super) fn centred_rows(
    sizes: &[(i32, i32)],
    rows: &[Range<usize>],
    width: i32,
    gap: i32,
    mut top: i32,
) -> (Vec<Rect>, i32) {
    let mut plots = Vec::with_capacity(sizes.len());
    for row in rows {
        let sizes = &sizes[row.clone()];
        let content: i32 = sizes
            .iter()
            .map(|(w, _)| LEFT_LABELS + w + RIGHT_PAD)
            .sum::<i32>()
            + gap * (sizes.len() as i32 - 1);
        let mut x = (width - content) / 2 + LEFT_LABELS;
        for &(w, h) in sizes {
            plots.push(Rect {
                x,
                y: top + CAPTION,
                w,
                h,
            });
            x += w + RIGHT_PAD + gap + LEFT_LABELS;
        }
        let tallest = sizes.iter().map(|s| s.1).max().unwrap_or(0);
        top += CAPTION + tallest + BOTTOM_LABELS;
    }
    (plots, top)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_centred_and_stacked() {
        let (plots, bottom) = centred_rows(
            &[(100, 50), (200, 80), (100, 60)],
            &rows(3, 2),
            1000,
            20,
            TITLE_BAND,
        );
        let box_width = |w| LEFT_LABELS + w + RIGHT_PAD;
        let first = box_width(100) + 20 + box_width(200);
        assert_eq!(plots[0].x, (1000 - first) / 2 + LEFT_LABELS);
        assert_eq!(plots[1].x, plots[0].x + 100 + RIGHT_PAD + 20 + LEFT_LABELS);
        assert_eq!(plots[2].x, (1000 - box_width(100)) / 2 + LEFT_LABELS);
        assert_eq!(
            plots[2].y,
            TITLE_BAND + CAPTION + 80 + BOTTOM_LABELS + CAPTION
        );
        assert_eq!(bottom, plots[2].y + 60 + BOTTOM_LABELS);
    }
}
