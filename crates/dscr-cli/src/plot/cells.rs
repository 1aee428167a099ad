//! Grids of cells around sample points, as a colour map or a section's region fills them.

use anyhow::{Result, bail};

/// Checks that `xs` and `ys` are finite and increasing and that `values` values fill the
/// grid they span, naming the panel `name` and the offending value.
pub(super) fn check_grid(name: &str, xs: &[f64], ys: &[f64], values: usize) -> Result<()> {
    for (axis, samples) in [("x", xs), ("y", ys)] {
        if samples.is_empty() {
            bail!("{name} has no {axis} values");
        }
        if let Some(i) = samples.iter().position(|v| !v.is_finite()) {
            bail!("{name}: {axis}[{i}] = {} is not finite", samples[i]);
        }
        if let Some(i) = samples.windows(2).position(|w| w[1] <= w[0]) {
            bail!(
                "{name}: the {axis} values must increase, but {axis}[{}] = {} follows {}",
                i + 1,
                samples[i + 1],
                samples[i]
            );
        }
    }
    let expected = xs.len() * ys.len();
    if values != expected {
        bail!(
            "{name} has {values} values for a grid of {} x by {} y ({expected} expected)",
            xs.len(),
            ys.len()
        );
    }
    Ok(())
}

/// The cell edges around increasing samples: the midpoints, and the outer cells as wide
/// again outside (1 m wide for a single sample).
pub(super) fn edges(samples: &[f64]) -> Vec<f64> {
    match samples {
        [] => Vec::new(),
        [only] => vec![only - 0.5, only + 0.5],
        [first, second, ..] => {
            let n = samples.len();
            let last = samples[n - 1];
            let before_last = samples[n - 2];
            std::iter::once(first - 0.5 * (second - first))
                .chain(samples.windows(2).map(|w| 0.5 * (w[0] + w[1])))
                .chain(std::iter::once(last + 0.5 * (last - before_last)))
                .collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_are_centred_on_the_samples() {
        assert_eq!(edges(&[0.0, 1.0, 3.0]), [-0.5, 0.5, 2.0, 4.0]);
        assert_eq!(edges(&[2.0]), [1.5, 2.5]);
    }
}
