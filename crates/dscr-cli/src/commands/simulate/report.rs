//! The text of `dscr simulate`: the header, Table I's representative points, the errors over
//! the path and over the trials, and whether the paper's claim holds, in words.

use std::fmt::Write as _;

use dscr::sim::{AnchorError, Claim, SimConfig, SimRun, TrialsSummary};
use nalgebra::Vector3;

use super::Settings;
use crate::number;
use crate::robot_io;

/// Representative points of the paper's Table I.
const TABLE_POINTS: usize = 6;

fn describe_error(error: &AnchorError) -> String {
    match error {
        AnchorError::Fraction(f) => format!(
            "each anchor coordinate off by up to {} % of the anchor's horizontal distance from the anchors' centre",
            number::format(f * 100.0)
        ),
        AnchorError::Bound(b) => format!(
            "each anchor coordinate off by up to {} m",
            number::format(*b)
        ),
    }
}

fn mm(metres: f64) -> String {
    if metres.is_finite() {
        format!("{:.3}", metres * 1000.0)
    } else {
        "-".to_owned()
    }
}

fn xyz(p: &Vector3<f64>) -> String {
    format!("({:.4}, {:.4}, {:.4})", p.x, p.y, p.z)
}

/// How many times smaller than `conventional` the error `m` is (both in m); an error below
/// what the tables print (half a micrometre, shown as 0.000 mm: round-off and solver
/// tolerances) is said so rather than given as a ratio of them.
fn ratio(conventional: f64, m: f64) -> String {
    if !(conventional.is_finite() && m.is_finite()) {
        "-".to_owned()
    } else if m < 0.5e-6 {
        "exact: below 1 µm".to_owned()
    } else {
        format!("{:.2}x", conventional / m)
    }
}

/// The library's verdict on the paper's claim, in words; `what` says over what.
fn claim_text(claim: &Claim, what: &str) -> String {
    let Some(conventional) = claim.conventional else {
        return "the paper's claim cannot be checked: conventional failed everywhere".to_owned();
    };
    let compared = |name: &str, m: f64| format!("{name} {} mm ({})", mm(m), ratio(conventional, m));
    let parts: Vec<String> = claim
        .proposed
        .iter()
        .map(|(e, m)| m.map_or_else(|| format!("{e} failed"), |m| compared(e.name(), m)))
        .collect();
    let corrected: String = claim
        .corrected
        .iter()
        .map(|(e, m)| format!("; {}", compared(e.name(), *m)))
        .collect();
    format!(
        "paper's claim (both proposed methods beat conventional on average) {} {what}: conventional {} mm, {}{corrected}",
        if claim.holds {
            "HOLDS"
        } else {
            "DOES NOT HOLD"
        },
        mm(conventional),
        parts.join(", ")
    )
}

/// The report of `run` (and its `trials`), simulated on `robot` with `config`.
pub fn text(
    robot: &dscr::Robot,
    settings: &Settings,
    config: &SimConfig,
    run: &SimRun,
    trials: Option<&TrialsSummary>,
) -> String {
    let mut t = String::new();
    let n = run.path.len();
    let _ = writeln!(
        t,
        "{}: {}, {}; geometric R = {} m; length noise {} m; seed {}",
        robot_io::titled("dscr simulate", robot),
        number::count(n, "path point"),
        describe_error(&settings.anchor_error),
        number::format(run.anchor_radius),
        number::format(settings.length_noise),
        settings.seed
    );
    let _ = writeln!(
        t,
        "geometric+home: home pose {} m ({})",
        xyz(&run.home),
        config.home_origin(robot)
    );
    let _ = writeln!(t);
    let _ = writeln!(
        t,
        "Table I: representative points (positions in m, errors in mm)"
    );
    let picks: Vec<usize> = (0..TABLE_POINTS.min(n))
        .map(|k| (k * (n - 1)) / (TABLE_POINTS.min(n) - 1).max(1))
        .collect();
    for &i in &picks {
        let truth = run.path[i];
        let _ = writeln!(t, "point {:>4}  truth          {}", i + 1, xyz(&truth));
        for m in &run.methods {
            match m.estimates.get(i).copied().flatten() {
                Some(e) => {
                    let _ = writeln!(
                        t,
                        "            {:<14} {}  error {:>9}",
                        m.name(),
                        xyz(&e),
                        mm(m.errors[i])
                    );
                }
                None => {
                    let why = m
                        .failure_at(i)
                        .map_or_else(String::new, ToString::to_string);
                    let _ = writeln!(t, "            {:<14} failed: {why}", m.name());
                }
            }
        }
    }
    let _ = writeln!(t);
    let _ = writeln!(t, "Errors over the path (mm)");
    let _ = writeln!(
        t,
        "{:<16} {:>10} {:>10} {:>10} {:>9}",
        "method", "mean", "rms", "max", "failures"
    );
    for m in &run.methods {
        let s = m.stats();
        let _ = writeln!(
            t,
            "{:<16} {:>10} {:>10} {:>10} {:>9}",
            m.name(),
            mm(s.mean),
            mm(s.rms),
            mm(s.max),
            s.failures
        );
    }
    let _ = writeln!(t);
    let _ = writeln!(t, "{}", claim_text(&run.claim(), "in this run"));
    if let Some(summary) = trials {
        let count = summary.trials();
        let _ = writeln!(t);
        let _ = writeln!(
            t,
            "Over {count} trials (independent anchor-error draws): per-trial mean error (mm)"
        );
        let _ = writeln!(
            t,
            "{:<16} {:>10} {:>10} {:>10} {:>10} {:>20}",
            "method", "mean", "median", "p95", "max", "beats conventional"
        );
        for (name, s) in &summary.methods {
            let _ = writeln!(
                t,
                "{:<16} {:>10} {:>10} {:>10} {:>10} {:>19.1}%",
                name,
                mm(s.mean),
                mm(s.median),
                mm(s.p95),
                mm(s.max),
                s.beats_conventional * 100.0
            );
        }
        let _ = writeln!(t);
        let _ = writeln!(
            t,
            "{}",
            claim_text(
                &summary.claim(),
                &format!("over {count} trials (mean of the trial means)")
            )
        );
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;
    use dscr::sim::Estimator;

    /// A method that failed everywhere has a NaN mean: no ratio, no claim, never "NaNx".
    #[test]
    fn non_finite_means_give_no_ratio_and_no_claim() {
        assert_eq!(ratio(f64::NAN, 0.2), "-");
        assert_eq!(ratio(0.3, f64::NAN), "-");
        assert_eq!(ratio(0.3, 0.2), "1.50x");
        let nan = [
            (Estimator::Conventional, f64::NAN),
            (Estimator::LeastSquares, 0.2),
            (Estimator::Geometric, 0.1),
        ];
        assert_eq!(
            claim_text(&Claim::from_means(&nan), "in this run"),
            "the paper's claim cannot be checked: conventional failed everywhere"
        );
        let text = claim_text(
            &Claim::from_means(&[
                (Estimator::Conventional, 0.3),
                (Estimator::LeastSquares, f64::NAN),
                (Estimator::Geometric, 0.1),
            ]),
            "in this run",
        );
        assert!(
            text.contains("DOES NOT HOLD") && text.contains("least-squares failed"),
            "{text}"
        );
        assert!(!text.contains("NaN"), "{text}");
    }
}
