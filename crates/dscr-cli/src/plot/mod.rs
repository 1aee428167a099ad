//! Report-quality PNG figures: colour maps over the workspace, line plots, sections of the
//! region the geometric forward kinematics finds, paths through the workspace in 3-D and
//! histograms.
//!
//! The shared parts: [`theme`] (sizes, fonts, colours and the parts every figure draws the
//! same way), [`legend`], [`layout`], [`axis`] (ticks), [`colour`] (colour maps), [`cells`]
//! (grids of cells) and [`canvas`] (the supersampled bitmap and its PNG file); then one file
//! per figure under [`figures`]. Every figure is drawn with the DejaVu Sans embedded in the
//! binary, so plotting needs no system fonts.

mod axis;
mod canvas;
mod cells;
mod colour;
mod figures;
mod font;
mod layout;
mod legend;
mod theme;

#[cfg(test)]
mod tests;

pub use colour::ColourScale;
pub use figures::*;
