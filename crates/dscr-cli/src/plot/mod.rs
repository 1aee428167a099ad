//! Report-quality PNG figures: colour maps over the workspace, line plots, and sections of
//! the region the geometric forward kinematics finds.
//!
//! Every figure is drawn with the DejaVu Sans embedded in the binary, so plotting needs no
//! system fonts.

mod axis;
mod canvas;
mod colour;
mod font;
mod heatmap;
mod line;
mod sections;

#[cfg(test)]
mod tests;

pub use colour::ColourScale;
pub use heatmap::{HeatmapFigure, HeatmapPanel, heatmap};
pub use line::{LineFigure, Series, line_plot};
pub use sections::{Circle, Marker, SectionFigure, SectionPanel, sections};
