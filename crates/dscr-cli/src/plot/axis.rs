//! Tick marks and their labels: round numbers on linear axes, decades (labelled in plain
//! numbers, 0.1, 1, 10) on logarithmic ones.

use std::ops::Range;

use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;

/// The ticks of one axis over `range`. On a logarithmic axis every coordinate, the range
/// and the ticks included, is log10 of the value it stands for.
pub(super) struct Axis {
    range: Range<f64>,
    /// Labelled ticks, drawn with a grid line where the chart has grid lines.
    bold: Vec<f64>,
    /// Unlabelled grid lines between the labelled ones.
    light: Vec<f64>,
    log: bool,
    /// Digits after the point of every label, or `None` for three significant digits.
    decimals: Option<usize>,
    /// Labelled ticks that are not round numbers (the ends of the range): labelled with
    /// three significant digits whatever `decimals` says.
    exact: Vec<f64>,
}

/// Labels from this magnitude up are written as 1e6, 2.5e7.
const PLAIN_LIMIT: f64 = 1e6;
/// Labels below this magnitude are written as 1e-5, 2.5e-7.
const SMALL_LIMIT: f64 = 1e-4;

impl Axis {
    /// About `max_ticks` round-numbered ticks (steps 1, 2 or 5 times a power of ten) over
    /// `range`, which must be finite with `start < end`.
    pub(super) fn linear(range: Range<f64>, max_ticks: usize) -> Axis {
        let step = round_step(range.end - range.start, max_ticks);
        Axis::linear_with_step(range, step)
    }

    /// The smallest round step (1, 2 or 5 times a power of ten) for `range` drawn `pixels`
    /// long whose ticks stand at least 55 pixels apart, and 40 more than the widest label
    /// in text of `label_size` pixels.
    pub(super) fn fitting_step(range: &Range<f64>, pixels: i32, label_size: f64) -> f64 {
        let per_pixel = (range.end - range.start) / f64::from(pixels.max(1));
        let mut step = round_step(per_pixel * 55.0, 1);
        for _ in 0..30 {
            let axis = Axis::linear_with_step(range.clone(), step);
            let widest = axis
                .labels()
                .iter()
                .map(|l| l.chars().count())
                .max()
                .unwrap_or(0);
            // DejaVu Sans digits are 0.55 of the text size wide.
            let needed = (0.55 * label_size * widest as f64 + 40.0).max(55.0);
            if step / per_pixel >= needed || axis.bold.len() <= 2 {
                break;
            }
            step = round_step(2.0 * step, 1);
        }
        step
    }

    /// Ticks at the multiples of `step` (positive) in `range`.
    pub(super) fn linear_with_step(range: Range<f64>, step: f64) -> Axis {
        let bold = multiples(&range, step);
        let largest = range.start.abs().max(range.end.abs());
        let decimals = (largest < PLAIN_LIMIT && step >= SMALL_LIMIT)
            .then(|| (-(step.log10() + 1e-9).floor()).max(0.0) as usize);
        Axis {
            range,
            bold,
            light: Vec::new(),
            log: false,
            decimals,
            exact: Vec::new(),
        }
    }

    /// Ticks at the multiples of `step` in `range`, as [`Axis::linear_with_step`], with
    /// unlabelled grid lines between them at a fifth of the step (a quarter when the step is
    /// 2 times a power of ten).
    pub(super) fn linear_with_minor_lines(range: Range<f64>, step: f64) -> Axis {
        let mut axis = Axis::linear_with_step(range.clone(), step);
        let mantissa = step / 10f64.powf(step.log10().floor());
        let parts = if (mantissa - 2.0).abs() < 1e-6 {
            4.0
        } else {
            5.0
        };
        let bold = &axis.bold;
        axis.light = multiples(&range, step / parts)
            .into_iter()
            .filter(|v| bold.iter().all(|b| (b - v).abs() > 1e-6 * step))
            .collect();
        axis
    }

    /// At most about `max_ticks` ticks of a logarithmic axis over the exponents `range`
    /// (log10 of the values): the decades (every second or fifth one when there are many),
    /// or, when the range spans too few of them, 1-2-5 or 1..9 times the decades, with
    /// unlabelled ticks and grid lines at the other multiples. When those are too few or too
    /// many, the ticks are the round numbers of a linear axis over the values.
    pub(super) fn log10(range: Range<f64>, max_ticks: usize) -> Axis {
        let first = range.start.floor() as i32;
        let last = range.end.ceil() as i32;
        let decades = (last - first) as usize;
        let within = |exponents: Vec<f64>| -> Vec<f64> {
            let slack = 1e-9 * (range.end - range.start);
            exponents
                .into_iter()
                .filter(|e| *e >= range.start - slack && *e <= range.end + slack)
                .collect()
        };
        let times = |multipliers: &[f64]| -> Vec<f64> {
            within(
                (first..=last)
                    .flat_map(|d| multipliers.iter().map(move |m| f64::from(d) + m.log10()))
                    .collect(),
            )
        };
        let every = decades.div_ceil(max_ticks.max(1)).max(1);
        let every = [1, 2, 5, 10, 20, 50, 100]
            .into_iter()
            .find(|&n| n >= every)
            .unwrap_or(every);
        let decade_ticks = within(
            (first..=last)
                .filter(|d| d.rem_euclid(every as i32) == 0)
                .map(f64::from)
                .collect(),
        );
        const ALL: [f64; 9] = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
        let log = |bold: Vec<f64>, light: Vec<f64>| Axis {
            range: range.clone(),
            bold,
            light,
            log: true,
            decimals: None,
            exact: Vec::new(),
        };
        if decade_ticks.len() >= 3 {
            let light = if every == 1 {
                times(&ALL[1..])
            } else {
                Vec::new()
            };
            return log(decade_ticks, light);
        }
        let one_two_five = times(&[1.0, 2.0, 5.0]);
        if (3..=max_ticks).contains(&one_two_five.len()) {
            return log(one_two_five, times(&[3.0, 4.0, 6.0, 7.0, 8.0, 9.0]));
        }
        let one_to_nine = times(&ALL);
        if (2..=max_ticks).contains(&one_to_nine.len()) {
            return log(one_to_nine, Vec::new());
        }
        let values = 10f64.powf(range.start)..10f64.powf(range.end);
        let linear = Axis::linear(values, max_ticks);
        Axis {
            range,
            bold: linear.bold.iter().map(|v| v.log10()).collect(),
            light: Vec::new(),
            log: true,
            decimals: linear.decimals,
            exact: Vec::new(),
        }
    }

    /// This axis with a labelled tick at each end of its range that has no labelled tick
    /// within `gap` of the range's length: a colour bar then says how far it reaches.
    pub(super) fn with_end_ticks(mut self, gap: f64) -> Axis {
        let span = self.range.end - self.range.start;
        for end in [self.range.start, self.range.end] {
            if self.bold.iter().all(|b| (b - end).abs() > gap * span) {
                self.bold.push(end);
                self.exact.push(end);
            }
        }
        self.bold.sort_by(f64::total_cmp);
        self
    }

    /// The label of the tick at coordinate `at`.
    pub(super) fn label(&self, at: &f64) -> String {
        let value = if self.log { 10f64.powf(*at) } else { *at };
        if self.exact.contains(at) {
            return plain(value);
        }
        match self.decimals {
            Some(decimals) => without_negative_zero(format!("{value:.decimals$}")),
            None => plain(value),
        }
    }

    /// The plotters coordinate of this axis, with its ticks and grid lines.
    pub(super) fn coord(&self) -> TickedCoord {
        TickedCoord {
            inner: self.range.clone().into(),
            bold: self.bold.clone(),
            light: self.light.clone(),
        }
    }

    /// The labelled ticks.
    pub(super) fn ticks(&self) -> &[f64] {
        &self.bold
    }

    /// The unlabelled ticks.
    pub(super) fn light(&self) -> &[f64] {
        &self.light
    }

    /// The labels of the labelled ticks.
    pub(super) fn labels(&self) -> Vec<String> {
        self.bold.iter().map(|at| self.label(at)).collect()
    }
}

/// A plotters coordinate with the ticks of an [`Axis`]. (plotters' own `WithKeyPoints` over
/// `f64` has no label formatter, so a chart on it cannot draw its mesh.)
pub(super) struct TickedCoord {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for TickedCoord {
    /// Never used: every chart formats its labels with [`Axis::label`].
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, hint: Hint) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }

    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
}

/// The range of `values`, widened around a single value (by a tenth of it each way, or 0.5
/// around zero); `None` for no value.
pub(super) fn span(values: impl IntoIterator<Item = f64>) -> Option<Range<f64>> {
    let (low, high) = values
        .into_iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| {
            (l.min(v), h.max(v))
        });
    if low > high {
        None
    } else if low == high {
        let half = if low == 0.0 { 0.5 } else { 0.1 * low.abs() };
        Some(low - half..high + half)
    } else {
        Some(low..high)
    }
}

/// A step of 1, 2 or 5 times a power of ten that cuts `span` into at most `max_ticks` parts.
pub(super) fn round_step(span: f64, max_ticks: usize) -> f64 {
    let raw = span / max_ticks.max(1) as f64;
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * magnitude)
        .find(|step| *step >= raw * (1.0 - 1e-9))
        .unwrap_or(10.0 * magnitude)
}

/// The multiples of `step` in `range`, computed as k * step so that errors do not accumulate.
fn multiples(range: &Range<f64>, step: f64) -> Vec<f64> {
    let slack = 1e-9;
    let first = (range.start / step - slack).ceil() as i64;
    let last = (range.end / step + slack).floor() as i64;
    (first..=last).map(|k| k as f64 * step).collect()
}

/// `value` with at least three significant digits, and without an exponent from 0.0001 up
/// to a million: 0.1, 2, 50, 1000, 0.002; outside that as 1e7, 2.5e-8.
pub(super) fn plain(value: f64) -> String {
    if value == 0.0 || !value.is_finite() {
        return format!("{value}");
    }
    let magnitude = value.abs();
    if !(SMALL_LIMIT..PLAIN_LIMIT).contains(&magnitude) {
        let text = format!("{value:.2e}");
        let (mantissa, exponent) = text.split_once('e').unwrap_or((&text, "0"));
        return format!("{}e{exponent}", trim_zeros(mantissa));
    }
    let decimals = (2.0 - magnitude.log10().floor()).max(0.0) as usize;
    without_negative_zero(trim_zeros(&format!("{value:.decimals$}")).to_owned())
}

fn trim_zeros(number: &str) -> &str {
    if number.contains('.') {
        number.trim_end_matches('0').trim_end_matches('.')
    } else {
        number
    }
}

fn without_negative_zero(label: String) -> String {
    if label
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        label.trim_start_matches('-').to_owned()
    } else {
        label
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn linear_ticks_are_round_numbers_with_just_enough_decimals() {
        assert_eq!(
            Axis::linear(-4.3..4.3, 10).labels(),
            ["-4", "-3", "-2", "-1", "0", "1", "2", "3", "4"]
        );
        assert_eq!(
            Axis::linear(-0.52..0.3, 5).labels(),
            ["-0.4", "-0.2", "0.0", "0.2"]
        );
        assert_eq!(Axis::linear(0.0..2.5e7, 5).labels()[1], "5e6");
    }

    #[test]
    fn ticks_leave_room_for_their_labels() {
        // 8.8 m over 567 pixels: 1 m is 64 pixels, room for "-4".
        assert_eq!(Axis::fitting_step(&(-4.4..4.4), 567, 20.0), 1.0);
        // 0.5 m would be 72 pixels apart, too close for "-3.5".
        assert_eq!(Axis::fitting_step(&(-4.4..4.4), 1267, 20.0), 1.0);
        assert_eq!(Axis::fitting_step(&(-4.4..4.4), 2600, 20.0), 0.5);
        assert_eq!(Axis::fitting_step(&(-3.5..3.5), 340, 20.0), 2.0);
    }

    #[test]
    fn minor_grid_lines_split_the_steps_into_fifths_or_quarters() {
        let axis = Axis::linear_with_minor_lines(0.27..1.5, 0.5);
        assert_eq!(axis.labels(), ["0.5", "1.0", "1.5"]);
        let light: Vec<String> = axis.light().iter().map(|v| format!("{v:.1}")).collect();
        assert_eq!(
            light,
            [
                "0.3", "0.4", "0.6", "0.7", "0.8", "0.9", "1.1", "1.2", "1.3", "1.4"
            ]
        );
        let quarters = Axis::linear_with_minor_lines(0.0..2.0, 2.0);
        assert_eq!(quarters.light(), [0.5, 1.0, 1.5]);
    }

    #[test]
    fn log_ticks_are_decades_in_plain_numbers() {
        assert_eq!(
            Axis::log10(-1.3..2.2, 8).labels(),
            ["0.1", "1", "10", "100"]
        );
        // A wide range keeps every second decade.
        assert_eq!(
            Axis::log10(-6.0..8.0, 8).labels(),
            ["1e-6", "0.0001", "0.01", "1", "100", "10000", "1e6", "1e8"]
        );
        // Less than two decades: 1, 2 and 5 times the decades.
        assert_eq!(Axis::log10(0.1..1.5, 8).labels(), ["2", "5", "10", "20"]);
        // Less than a factor of two: the round numbers of a linear axis.
        assert_eq!(
            Axis::log10(0.5f64.log10()..0.8f64.log10(), 4).labels(),
            ["0.5", "0.6", "0.7", "0.8"]
        );
        // Too many multiples for the room: the round numbers of a linear axis.
        assert_eq!(
            Axis::log10(5.2f64.log10()..41f64.log10(), 4).labels(),
            ["10", "20", "30", "40"]
        );
        assert_eq!(
            Axis::log10(5.2f64.log10()..41f64.log10(), 10).labels(),
            ["6", "7", "8", "9", "10", "20", "30", "40"]
        );
        // Less than a factor of 1.5: the round numbers of a linear axis.
        assert_eq!(
            Axis::log10(1.2f64.log10()..1.6f64.log10(), 4).labels(),
            ["1.2", "1.3", "1.4", "1.5", "1.6"]
        );
    }

    #[test]
    fn end_ticks_label_the_ends_far_from_every_tick() {
        // 2 to 18.07: ticks at 2, 5 and 10; the top is far from 10, the bottom is a tick.
        let axis = Axis::log10(2f64.log10()..18.07f64.log10(), 8).with_end_ticks(0.05);
        assert_eq!(axis.labels(), ["2", "5", "10", "18.1"]);
        // A tick within the gap of an end leaves it alone; an end tick has the digits it
        // needs, not those of the round ticks.
        let axis = Axis::linear(0.0..10.2, 5).with_end_ticks(0.05);
        assert_eq!(axis.labels(), ["0", "5", "10"]);
        let axis = Axis::linear(0.0..11.5, 5).with_end_ticks(0.05);
        assert_eq!(axis.labels(), ["0", "5", "10", "11.5"]);
    }

    #[test]
    fn plain_numbers() {
        assert_eq!(plain(0.1), "0.1");
        assert_eq!(plain(10f64.powf(-1.0)), "0.1");
        assert_eq!(plain(1234.4), "1234");
        assert_eq!(plain(-0.000_25), "-0.00025");
        assert_eq!(plain(3.0e9), "3e9");
        assert_eq!(plain(2.5e-8), "2.5e-8");
    }
}
