//! One file a figure: each draws its data with the parts the theme, the legends and the
//! layout share.

mod heatmap;
mod histogram;
mod line;
mod path3d;
mod sections;

pub use heatmap::{HeatmapFigure, HeatmapPanel, MAX_PANELS, NOT_FINITE_LABEL, heatmap};
pub use histogram::{HistogramFigure, HistogramSeries, histogram};
pub use line::{LineFigure, Series, line_plot};
pub use path3d::{Path3dFigure, Path3dSeries, path3d};
pub use sections::{Circle, MAX_CABLES, Marker, SectionFigure, SectionPanel, sections};
