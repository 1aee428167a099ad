//! Report-quality PNG figures: colour maps over the workspace, line plots, sections of the
//! region the geometric forward kinematics finds, paths through the workspace in 3-D and
//! histograms.
//!
//! Every figure is drawn with the DejaVu Sans embedded in the binary, so plotting needs no
//! system fonts.

mod axis;
mod canvas;
mod colour;
mod font;
mod heatmap;
mod histogram;
mod line;
mod path3d;
mod sections;

#[cfg(test)]
mod tests;

pub use colour::ColourScale;
pub use heatmap::{HeatmapFigure, HeatmapPanel, MAX_PANELS, heatmap};
pub use histogram::{HistogramFigure, HistogramSeries, histogram};
pub use line::{LineFigure, Series, line_plot};
pub use path3d::{Path3dFigure, Path3dSeries, path3d};
pub use sections::{Circle, MAX_CABLES, Marker, SectionFigure, SectionPanel, sections};
