//! The typeface of every figure, embedded so that plotting needs no system fonts.

use std::sync::OnceLock;

use anyhow::{Result, anyhow};
use plotters::style::{FontFamily, FontStyle, IntoFont, RGBColor, TextStyle, register_font};

/// DejaVu Sans (Bitstream Vera license, see `assets/DejaVu-LICENSE.txt`).
const REGULAR: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
const BOLD: &[u8] = include_bytes!("../../assets/DejaVuSans-Bold.ttf");

/// The family name the fonts are registered under; plotters' `FontFamily::SansSerif`.
const FAMILY: FontFamily<'static> = FontFamily::SansSerif;

/// Registers the embedded fonts with plotters; later calls only return the first outcome.
pub(super) fn register() -> Result<()> {
    static REGISTERED: OnceLock<Result<(), String>> = OnceLock::new();
    REGISTERED
        .get_or_init(|| {
            for (style, bytes, name) in [
                (FontStyle::Normal, REGULAR, "DejaVuSans.ttf"),
                (FontStyle::Bold, BOLD, "DejaVuSans-Bold.ttf"),
            ] {
                register_font(FAMILY.as_str(), style, bytes)
                    .map_err(|_| format!("the embedded font {name} cannot be read"))?;
            }
            Ok(())
        })
        .clone()
        .map_err(|message| anyhow!(message))
}

/// Regular text of `size` pixels in `colour`.
pub(super) fn text(size: f64, colour: &RGBColor) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(colour)
}

/// Bold text of `size` pixels in `colour`.
pub(super) fn bold(size: f64, colour: &RGBColor) -> TextStyle<'static> {
    (FAMILY, size, FontStyle::Bold).into_font().color(colour)
}
