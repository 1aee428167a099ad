//! Numerical safeguards shared by the sensitivity module: exact rescaling, and (from
//! [`crate::linalg`]) an eigen-decomposition that cannot hang.

pub(crate) use crate::linalg::symmetric_eigen;

/// The power of two at or below `largest` (clamped to 2^-1000 ..= 2^1000): dividing by it is
/// exact and brings `largest` into [1, 2), so that squares of values up to it neither
/// overflow nor underflow.
pub(crate) fn binary_scale(largest: f64) -> f64 {
    // 2^e is the exponent field of the number alone.
    const EXPONENT: u64 = 0x7ff0_0000_0000_0000;
    const SMALLEST: f64 = f64::from_bits((1023 - 1000) << 52);
    const LARGEST: f64 = f64::from_bits((1023 + 1000) << 52);
    f64::from_bits(largest.to_bits() & EXPONENT).clamp(SMALLEST, LARGEST)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn binary_scale_is_the_power_of_two_below() {
        assert_eq!(binary_scale(1.0), 1.0);
        assert_eq!(binary_scale(3.9), 2.0);
        assert_eq!(binary_scale(0.3), 0.25);
        assert_eq!(binary_scale(1e-310), 2f64.powi(-1000));
        assert_eq!(binary_scale(0.0), 2f64.powi(-1000));
        assert_eq!(binary_scale(f64::INFINITY), 2f64.powi(1000));
        assert_eq!(binary_scale(f64::MAX), 2f64.powi(1000));
    }
}
