//! The bitmap every figure is drawn on, and the PNG file it is written to.
//!
//! plotters' bitmap backend does not smooth lines or shapes, so a figure is drawn
//! [`SUPERSAMPLING`] times larger in each direction and averaged down. The drawing code
//! never sees the larger bitmap: [`Supersampled`] takes the coordinates of the final
//! image and scales them itself.

use std::path::Path;

use anyhow::{Context, Result};
use plotters::coord::Shift;
use plotters::prelude::{BitMapBackend, DrawingArea, DrawingBackend, IntoDrawingArea};
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::{FontTransform, TextStyle, WHITE};
use plotters_backend::{BackendColor, BackendCoord, BackendStyle, DrawingErrorKind};
use plotters_bitmap::BitMapBackendError;

use super::font;
use crate::output::AtomicFile;

/// Each pixel of a figure is the average of this many squared pixels.
const SUPERSAMPLING: i32 = 3;

/// The drawing area of a figure, in the pixels of the final image.
pub(super) type Canvas<'a> = DrawingArea<Supersampled<'a>, Shift>;

/// A rectangle of the canvas in pixels: left, top, width, height.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Rect {
    pub x: i32,
    pub y: i32,
    pub w: i32,
    pub h: i32,
}

impl Rect {
    /// The part of `canvas` this rectangle covers, grown by `margin` pixels (top, right,
    /// bottom, left) on each side.
    pub(super) fn area<'a>(&self, canvas: &Canvas<'a>, margin: [i32; 4]) -> Canvas<'a> {
        let [top, right, bottom, left] = margin;
        canvas.clone().shrink(
            (self.x - left, self.y - top),
            (self.w + left + right, self.h + top + bottom),
        )
    }
}

/// Draws a white `size` (width, height) canvas with `draw` and writes it to `path` as PNG,
/// whatever the extension of `path`. The file's temporary is created first, so that a path
/// that cannot be written fails before any drawing; a drawing that fails leaves an existing
/// file as it was.
pub(super) fn write_png(
    path: &Path,
    size: (u32, u32),
    draw: impl FnOnce(&Canvas) -> Result<()>,
) -> Result<()> {
    font::register()?;
    let mut file = AtomicFile::create(path)?;
    render(size, draw)
        .and_then(|pixels| encode(&mut file, size, &pixels))
        .with_context(|| format!("cannot write {}", path.display()))?;
    file.commit()
}

/// The RGB pixels of a white `width` x `height` canvas drawn by `draw`.
fn render(
    (width, height): (u32, u32),
    draw: impl FnOnce(&Canvas) -> Result<()>,
) -> Result<Vec<u8>> {
    let s = SUPERSAMPLING as usize;
    let (w, h) = (width as usize, height as usize);
    let mut fine = vec![0u8; w * s * h * s * 3];
    {
        let backend = Supersampled {
            fine: BitMapBackend::with_buffer(&mut fine, (width * s as u32, height * s as u32)),
            size: (width, height),
        };
        let canvas = backend.into_drawing_area();
        canvas.fill(&WHITE)?;
        draw(&canvas)?;
        canvas.present()?;
    }
    Ok(average_down(&fine, w, h, s))
}

fn encode(file: &mut AtomicFile, (width, height): (u32, u32), pixels: &[u8]) -> Result<()> {
    let mut encoder = png::Encoder::new(file, width, height);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let mut writer = encoder.write_header()?;
    writer.write_image_data(pixels)?;
    writer.finish()?;
    Ok(())
}

/// The `w` x `h` RGB image whose pixels average the `s` x `s` blocks of `fine`.
fn average_down(fine: &[u8], w: usize, h: usize, s: usize) -> Vec<u8> {
    let fine_row = w * s * 3;
    let samples = (s * s) as u32;
    let mut pixels = vec![0u8; w * h * 3];
    let mut sums = vec![0u32; w * 3];
    for (block_rows, out) in fine
        .chunks_exact(s * fine_row)
        .zip(pixels.chunks_exact_mut(w * 3))
    {
        sums.fill(0);
        for row in block_rows.chunks_exact(fine_row) {
            let mut at = 0;
            for x in 0..w {
                for _ in 0..s {
                    sums[3 * x] += u32::from(row[at]);
                    sums[3 * x + 1] += u32::from(row[at + 1]);
                    sums[3 * x + 2] += u32::from(row[at + 2]);
                    at += 3;
                }
            }
        }
        for (pixel, sum) in out.iter_mut().zip(&sums) {
            *pixel = ((sum + samples / 2) / samples) as u8;
        }
    }
    pixels
}

/// Draws `text` in `style` with the point (`h`, `v`) of its box at `at`, turned to read
/// upwards when `upright` is false.
///
/// plotters draws ab_glyph text about a fifth of its size above (before turning) the box it
/// reports; this moves it back so that centred text is centred.
pub(super) fn text(
    canvas: &Canvas,
    text: &str,
    style: &TextStyle,
    (h, v): (HPos, VPos),
    (x, y): (i32, i32),
    upright: bool,
) -> Result<()> {
    let drop = (style.font.get_size() * 0.22).round() as i32;
    let placed = style.pos(Pos::new(h, v));
    if upright {
        canvas.draw_text(text, &placed, (x, y + drop))?;
    } else {
        canvas.draw_text(
            text,
            &placed.transform(FontTransform::Rotate270),
            (x + drop, y),
        )?;
    }
    Ok(())
}

/// How far plotters draws ab_glyph text of `size` above where it was asked to: the
/// vertical offset to give tick labels.
pub(super) fn text_drop(size: f64) -> i32 {
    (size * 0.22).round() as i32
}

/// A bitmap backend that draws on a [`SUPERSAMPLING`] times finer bitmap: shapes are
/// drawn at the fine resolution (and so come out smooth once averaged down), text pixel
/// by pixel as blocks (ab_glyph text is already smooth).
pub(super) struct Supersampled<'a> {
    fine: BitMapBackend<'a>,
    size: (u32, u32),
}

/// A style `SUPERSAMPLING` times wider.
struct Wider {
    colour: BackendColor,
    width: u32,
}

impl BackendStyle for Wider {
    fn color(&self) -> BackendColor {
        self.colour
    }

    fn stroke_width(&self) -> u32 {
        self.width
    }
}

fn wider<S: BackendStyle>(style: &S) -> Wider {
    Wider {
        colour: style.color(),
        width: style.stroke_width() * SUPERSAMPLING as u32,
    }
}

/// The fine pixel at the centre of pixel `p`.
fn centre(p: BackendCoord) -> BackendCoord {
    (
        p.0 * SUPERSAMPLING + SUPERSAMPLING / 2,
        p.1 * SUPERSAMPLING + SUPERSAMPLING / 2,
    )
}

/// The fine pixel at the upper-left corner of pixel `p`.
fn corner(p: BackendCoord) -> BackendCoord {
    (p.0 * SUPERSAMPLING, p.1 * SUPERSAMPLING)
}

type Drawn = Result<(), DrawingErrorKind<BitMapBackendError>>;

impl DrawingBackend for Supersampled<'_> {
    type ErrorType = BitMapBackendError;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }

    fn ensure_prepared(&mut self) -> Drawn {
        self.fine.ensure_prepared()
    }

    fn present(&mut self) -> Drawn {
        self.fine.present()
    }

    fn draw_pixel(&mut self, p: BackendCoord, colour: BackendColor) -> Drawn {
        let (x, y) = corner(p);
        self.fine.draw_rect(
            (x, y),
            (x + SUPERSAMPLING, y + SUPERSAMPLING),
            &colour,
            true,
        )
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        from: BackendCoord,
        to: BackendCoord,
        style: &S,
    ) -> Drawn {
        // Grid lines, axes and frames as whole pixels, so that they stay sharp.
        if from.0 == to.0 || from.1 == to.1 {
            let width = style.stroke_width() as i32;
            let before = (width - 1) / 2;
            let (x0, x1) = (from.0.min(to.0), from.0.max(to.0));
            let (y0, y1) = (from.1.min(to.1), from.1.max(to.1));
            let (x0, x1, y0, y1) = if from.1 == to.1 {
                (x0, x1 + 1, y0 - before, y0 - before + width)
            } else {
                (x0 - before, x0 - before + width, y0, y1 + 1)
            };
            return self
                .fine
                .draw_rect(corner((x0, y0)), corner((x1, y1)), &style.color(), true);
        }
        self.fine.draw_line(centre(from), centre(to), &wider(style))
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        upper_left: BackendCoord,
        bottom_right: BackendCoord,
        style: &S,
        fill: bool,
    ) -> Drawn {
        if fill {
            return self
                .fine
                .draw_rect(corner(upper_left), corner(bottom_right), style, true);
        }
        let (x0, y0, x1, y1) = (upper_left.0, upper_left.1, bottom_right.0, bottom_right.1);
        for (from, to) in [
            ((x0, y0), (x1, y0)),
            ((x1, y0), (x1, y1)),
            ((x0, y1), (x1, y1)),
            ((x0, y0), (x0, y1)),
        ] {
            self.draw_line(from, to, style)?;
        }
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        style: &S,
    ) -> Drawn {
        if style.stroke_width() == 1 {
            let points: Vec<BackendCoord> = path.into_iter().collect();
            for pair in points.windows(2) {
                self.draw_line(pair[0], pair[1], style)?;
            }
            return Ok(());
        }
        self.fine
            .draw_path(path.into_iter().map(centre), &wider(style))
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        center: BackendCoord,
        radius: u32,
        style: &S,
        fill: bool,
    ) -> Drawn {
        self.fine.draw_circle(
            centre(center),
            radius * SUPERSAMPLING as u32,
            &wider(style),
            fill,
        )
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vertices: I,
        style: &S,
    ) -> Drawn {
        self.fine
            .fill_polygon(vertices.into_iter().map(centre), style)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn averaging_down_keeps_flat_colours_and_mixes_edges() {
        // A 2 x 1 image at 2x: the left pixel all red, the right one half red, half white.
        let red = [255, 0, 0];
        let white = [255, 255, 255];
        let fine: Vec<u8> = [red, red, red, white, red, red, red, white].concat();
        assert_eq!(average_down(&fine, 2, 1, 2), [255, 0, 0, 255, 128, 128]);
    }
}
