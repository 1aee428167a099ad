//! The chi-square distribution's upper tail, for the test of a fit against its noise model,
//! and the expectation of the Huber loss under Gaussian noise, which makes a Huber fit's
//! objective comparable to a chi-square.
//!
//! The tail is the regularized upper incomplete gamma function `Q(a, x)` (`a = dof / 2`,
//! `x = chi2 / 2`), by its power series below `x = a + 1` and its continued fraction above
//! (Lentz's method), with `ln Gamma` from Lanczos' approximation: relative error near 1e-14.

/// Relative accuracy at which the series and the continued fraction stop.
const EPSILON: f64 = 1e-15;

/// Terms of the series or the continued fraction after which they count as not converging:
/// both need about `10 sqrt(a)` terms, so this serves `a` up to about 1e9.
const MAX_TERMS: usize = 1_000_000;

/// Guard against division by zero in Lentz's method.
const TINY: f64 = 1e-300;

/// Lanczos' coefficients for `g = 7`, 9 terms (relative error of `ln Gamma` below 2e-15).
const LANCZOS: [f64; 9] = [
    0.999_999_999_999_809_9,
    676.520_368_121_885_1,
    -1_259.139_216_722_402_8,
    771.323_428_777_653_1,
    -176.615_029_162_140_6,
    12.507_343_278_686_905,
    -0.138_571_095_265_720_12,
    9.984_369_578_019_572e-6,
    1.505_632_735_149_311_6e-7,
];

/// `ln Gamma(a)` for `a > 0`.
fn ln_gamma(a: f64) -> f64 {
    if a < 0.5 {
        // Reflection: Gamma(a) Gamma(1 - a) = pi / sin(pi a).
        return (std::f64::consts::PI / (std::f64::consts::PI * a).sin()).ln() - ln_gamma(1.0 - a);
    }
    let a = a - 1.0;
    let t = a + 7.5;
    let mut sum = LANCZOS[0];
    for (k, c) in LANCZOS.iter().enumerate().skip(1) {
        sum += c / (a + k as f64);
    }
    0.5 * (2.0 * std::f64::consts::PI).ln() + (a + 0.5) * t.ln() - t + sum.ln()
}

/// The regularized upper incomplete gamma function `Q(a, x) = Gamma(a, x) / Gamma(a)` for
/// `a > 0`, `x >= 0` (no unit); NaN for other arguments or when the expansion does not
/// converge (it does for every `a` below about 1e9).
pub(crate) fn upper_regularized_gamma(a: f64, x: f64) -> f64 {
    if !(a > 0.0 && x >= 0.0 && a.is_finite()) {
        return f64::NAN;
    }
    if x == 0.0 {
        return 1.0;
    }
    if x.is_infinite() {
        return 0.0;
    }
    // x^a e^-x / Gamma(a), in logarithms: each term alone overflows for large a.
    let prefactor = (a * x.ln() - x - ln_gamma(a)).exp();
    if x < a + 1.0 {
        // P(a, x) = x^a e^-x / Gamma(a + 1) * sum_n x^n / ((a + 1) ... (a + n)).
        let mut term = 1.0 / a;
        let mut sum = term;
        for n in 1..MAX_TERMS {
            term *= x / (a + n as f64);
            sum += term;
            if term.abs() < sum.abs() * EPSILON {
                return (1.0 - sum * prefactor).clamp(0.0, 1.0);
            }
        }
        f64::NAN
    } else {
        // Q(a, x) = x^a e^-x / Gamma(a) * 1 / (x + 1 - a - 1 (1 - a) / (x + 3 - a - ...)).
        let mut b = x + 1.0 - a;
        let mut c = 1.0 / TINY;
        let mut d = 1.0 / b;
        let mut h = d;
        for i in 1..MAX_TERMS {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            if d.abs() < TINY {
                d = TINY;
            }
            c = b + an / c;
            if c.abs() < TINY {
                c = TINY;
            }
            d = 1.0 / d;
            let delta = d * c;
            h *= delta;
            if (delta - 1.0).abs() < EPSILON {
                return (prefactor * h).clamp(0.0, 1.0);
            }
        }
        f64::NAN
    }
}

/// Probability that a chi-square variable with `dof` degrees of freedom exceeds `chi_square`
/// (the p-value of a fit's chi-square, no unit); 1 for `chi_square <= 0`, NaN for `dof = 0`.
pub(crate) fn chi_square_upper_tail(chi_square: f64, dof: usize) -> f64 {
    if chi_square <= 0.0 && dof > 0 {
        return 1.0;
    }
    upper_regularized_gamma(dof as f64 / 2.0, chi_square / 2.0)
}

/// `E[rho(r)]` for a standard normal `r` and twice the Huber loss with threshold `c` (in
/// standard deviations): `rho(r) = r^2` for `|r| <= c`, `2 c |r| - c^2` beyond. It is
/// `erf(c / sqrt 2) - c^2 erfc(c / sqrt 2) + 2 c phi(c)`, below 1 (1 for `c = infinity`, the
/// squared loss), with `erfc(c / sqrt 2) = Q(1/2, c^2 / 2)` and `phi` the normal density.
pub(crate) fn huber_expectation(c: f64) -> f64 {
    if c.is_infinite() {
        return 1.0;
    }
    let tail = upper_regularized_gamma(0.5, c * c / 2.0);
    let density = (-c * c / 2.0).exp() / (2.0 * std::f64::consts::PI).sqrt();
    (1.0 - tail) - c * c * tail + 2.0 * c * density
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, StandardNormal};

    /// Critical values from a printed chi-square table (Abramowitz and Stegun, Table 26.8):
    /// (dof, chi-square, upper-tail probability).
    const TABLE: [(usize, f64, f64); 12] = [
        (1, 3.841, 0.05),
        (1, 6.635, 0.01),
        (1, 10.828, 0.001),
        (2, 5.991, 0.05),
        (5, 11.070, 0.05),
        (10, 29.588, 0.001),
        (30, 43.773, 0.05),
        (30, 50.892, 0.01),
        (30, 59.703, 0.001),
        (34, 48.602, 0.05),
        (100, 124.342, 0.05),
        (100, 149.449, 0.001),
    ];

    #[test]
    fn upper_tail_matches_the_printed_table() {
        for (dof, chi2, p) in TABLE {
            let q = chi_square_upper_tail(chi2, dof);
            // The table's 3 decimals move the probability by less than 0.2 %.
            assert!(
                (q / p - 1.0).abs() < 2e-3,
                "dof {dof}, chi2 {chi2}: {q} vs {p}"
            );
        }
        // The fit: chi-square 79.7 for 34 degrees of freedom.
        let q = chi_square_upper_tail(79.7, 34);
        assert!(q > 1e-6 && q < 1e-4, "{q}");
        assert_eq!(chi_square_upper_tail(0.0, 5), 1.0);
        assert_eq!(chi_square_upper_tail(f64::INFINITY, 5), 0.0);
        assert!(chi_square_upper_tail(1.0, 0).is_nan());
    }

    #[test]
    fn ln_gamma_matches_factorials_and_the_half_integer() {
        let mut factorial: f64 = 1.0;
        for n in 1..60 {
            // ln Gamma(n) = ln((n - 1)!).
            let expected = factorial.ln();
            assert!(
                (ln_gamma(n as f64) - expected).abs() <= 1e-13 * expected.abs().max(1.0),
                "{n}"
            );
            factorial *= n as f64;
        }
        let half = std::f64::consts::PI.sqrt().ln();
        assert!((ln_gamma(0.5) - half).abs() < 1e-14);
        assert!((ln_gamma(0.25) - 3.625_609_908_221_908_f64.ln()).abs() < 1e-13);
    }

    #[test]
    fn huber_expectation_matches_monte_carlo() {
        let mut rng = ChaCha8Rng::seed_from_u64(0x40be);
        let samples: Vec<f64> = (0..400_000)
            .map(|_| StandardNormal.sample(&mut rng))
            .collect();
        for c in [0.5, 1.0, 1.345, 2.0, 5.0] {
            let rho2 = |r: f64| {
                if r.abs() <= c {
                    r * r
                } else {
                    2.0 * c * r.abs() - c * c
                }
            };
            let mean = samples.iter().map(|&r| rho2(r)).sum::<f64>() / samples.len() as f64;
            // Standard error of the mean: below 0.3 % for these thresholds.
            assert!(
                (huber_expectation(c) - mean).abs() < 6e-3,
                "c {c}: {} vs {mean}",
                huber_expectation(c)
            );
        }
        assert_eq!(huber_expectation(f64::INFINITY), 1.0);
        assert!((huber_expectation(40.0) - 1.0).abs() < 1e-12);
    }

    proptest! {
        /// For an even number of degrees of freedom `2k` the tail is a Poisson sum:
        /// `Q(k, x) = e^-x sum_{i < k} x^i / i!`.
        #[test]
        fn even_degrees_of_freedom_give_the_poisson_sum(k in 1usize..80, x in 0.01f64..150.0) {
            let mut term = (-x).exp();
            let mut sum = 0.0;
            for i in 0..k {
                if i > 0 {
                    term *= x / i as f64;
                }
                sum += term;
            }
            let q = chi_square_upper_tail(2.0 * x, 2 * k);
            prop_assert!((q - sum).abs() <= 1e-12 * sum + 1e-300, "k {k}, x {x}: {q} vs {sum}");
        }

        /// The recurrence `Q(a + 1, x) = Q(a, x) + x^a e^-x / Gamma(a + 1)` links every
        /// degree of freedom to the one below it, odd ones to the table's dof = 1.
        #[test]
        fn consecutive_shapes_satisfy_the_recurrence(a in 0.5f64..400.0, x in 0.01f64..600.0) {
            let step = (a * x.ln() - x - ln_gamma(a + 1.0)).exp();
            let lower = upper_regularized_gamma(a, x);
            let upper = upper_regularized_gamma(a + 1.0, x);
            prop_assert!((upper - lower - step).abs() <= 1e-11 * upper.max(1e-200), "a {a}, x {x}: {upper} vs {lower} + {step}");
        }
    }

    #[test]
    fn large_degrees_of_freedom_stay_finite_and_centred() {
        for dof in [1_000, 12_000, 1_000_000] {
            let q = chi_square_upper_tail(dof as f64, dof);
            // The median of chi-square is about dof (1 - 2 / (9 dof))^3: just below the mean.
            assert!(q > 0.45 && q < 0.5, "dof {dof}: {q}");
            let far = chi_square_upper_tail(1.2 * dof as f64, dof);
            assert!(far.is_finite() && far < q, "dof {dof}: {far}");
        }
    }
}
