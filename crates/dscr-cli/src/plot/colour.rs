//! Values to colours: the viridis colour map over a linear or log10 range of values.

use std::ops::Range;

use plotters::style::RGBColor;
use plotters::style::colors::colormaps::ViridisRGB;

use super::axis::Axis;

/// How the values of a colour map are spread over its colours.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ColourScale {
    /// Equal differences of value, equal differences of colour.
    Linear,
    /// Equal ratios of value, equal differences of colour (log10): for values that span
    /// orders of magnitude, as a sensitivity index does. Values at or below zero take the
    /// lowest colour and do not count for the range.
    Log,
}

/// The colour of cells whose value is infinite or NaN (a singularity): a light grey that
/// viridis never takes.
pub(super) const NOT_FINITE: RGBColor = RGBColor(200, 200, 200);

/// The colour of `fraction` (0 lowest, 1 highest, clamped) of the colour map.
pub(super) fn colour_map(fraction: f64) -> RGBColor {
    ViridisRGB::get_color(fraction.clamp(0.0, 1.0))
}

/// The values a colour map spans, as coordinates of its scale (log10 of the values for
/// [`ColourScale::Log`]).
#[derive(Clone, Debug, PartialEq)]
pub(super) struct ColourRange {
    scale: ColourScale,
    range: Range<f64>,
}

impl ColourRange {
    /// The range of the values that have a place on `scale` (finite, and positive for a log
    /// scale); `None` when there is none. A single value is put in the middle of a range.
    pub(super) fn of(scale: ColourScale, values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let (low, high) = values
            .into_iter()
            .filter_map(|value| coordinate(scale, value))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(low, high), c| {
                (low.min(c), high.max(c))
            });
        if low > high {
            return None;
        }
        let range = if low < high {
            low..high
        } else {
            let half = match scale {
                ColourScale::Log => 0.5,
                ColourScale::Linear if low == 0.0 => 1.0,
                ColourScale::Linear => 0.1 * low.abs(),
            };
            low - half..high + half
        };
        Some(ColourRange { scale, range })
    }

    /// The colour of `value`: the colour map for values in range (clamped outside it),
    /// [`NOT_FINITE`] for infinite and NaN values.
    pub(super) fn colour(&self, value: f64) -> RGBColor {
        if !value.is_finite() {
            return NOT_FINITE;
        }
        match coordinate(self.scale, value) {
            Some(c) => self.colour_at(c),
            None => colour_map(0.0),
        }
    }

    /// The colour at coordinate `c` of the scale (log10 of a value on a log scale).
    pub(super) fn colour_at(&self, c: f64) -> RGBColor {
        colour_map((c - self.range.start) / (self.range.end - self.range.start))
    }

    /// The range as coordinates of the scale.
    pub(super) fn range(&self) -> Range<f64> {
        self.range.clone()
    }

    /// The ticks of a colour bar showing this range.
    pub(super) fn axis(&self, max_ticks: usize) -> Axis {
        match self.scale {
            ColourScale::Linear => Axis::linear(self.range(), max_ticks),
            ColourScale::Log => Axis::log10(self.range(), max_ticks),
        }
    }
}

/// Where `value` lies on `scale`; `None` when it has no place there.
fn coordinate(scale: ColourScale, value: f64) -> Option<f64> {
    match scale {
        ColourScale::Linear => value.is_finite().then_some(value),
        ColourScale::Log => (value.is_finite() && value > 0.0).then(|| value.log10()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_holds_only_values_the_scale_can_place() {
        let values = [f64::INFINITY, 0.01, 100.0, f64::NAN, 0.0, -3.0];
        let log = ColourRange::of(ColourScale::Log, values).unwrap();
        assert_eq!(log.range(), -2.0..2.0);
        assert_eq!(log.colour(100.0), colour_map(1.0));
        assert_eq!(log.colour(0.01), colour_map(0.0));
        assert_eq!(log.colour(1.0), colour_map(0.5));
        assert_eq!(log.colour(-3.0), colour_map(0.0));
        assert_eq!(log.colour(f64::INFINITY), NOT_FINITE);
        assert_eq!(log.colour(f64::NAN), NOT_FINITE);

        let linear = ColourRange::of(ColourScale::Linear, values).unwrap();
        assert_eq!(linear.range(), -3.0..100.0);
        assert_eq!(linear.colour(1e9), colour_map(1.0));
    }

    #[test]
    fn a_single_value_lies_mid_range_and_no_value_is_no_range() {
        let zero = ColourRange::of(ColourScale::Linear, [0.0, 0.0]).unwrap();
        assert_eq!(zero.range(), -1.0..1.0);
        let two = ColourRange::of(ColourScale::Linear, [2.0]).unwrap().range();
        assert!((two.start - 1.8).abs() < 1e-12 && (two.end - 2.2).abs() < 1e-12);
        let five = ColourRange::of(ColourScale::Log, [5.0]).unwrap();
        assert_eq!(five.colour(5.0), colour_map(0.5));
        assert_eq!(
            ColourRange::of(ColourScale::Log, [0.0, f64::INFINITY]),
            None
        );
        assert_eq!(ColourRange::of(ColourScale::Linear, []), None);
    }

    #[test]
    fn viridis_runs_from_dark_violet_to_yellow_and_never_gives_the_grey() {
        assert_eq!(colour_map(0.0), RGBColor(68, 1, 84));
        assert_eq!(colour_map(1.0), RGBColor(254, 232, 37));
        assert!((0..=100).all(|k| colour_map(f64::from(k) / 100.0) != NOT_FINITE));
    }
}
