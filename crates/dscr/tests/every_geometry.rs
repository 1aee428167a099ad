//! The right root, or a warning, on every geometry the robot file accepts.
//!
//! Random robots of 3 to 8 cables and spans from 0.5 m to 200 m, in six families: anchors at
//! very different heights, all at one height, in a tilted plane, within 1e-4 of the span of a
//! tilted plane, in a vertical plane, and printer-style (low anchors with one or two high
//! ones above their middle, and a workspace that reaches above the low ones). Poses hang where
//! the cables can hold them: below a random point of the anchors' convex hull (for the
//! vertical plane, off it to either side), or anywhere below the lowest anchor that the
//! admissible region allows. Every method gets the exact lengths.
//!
//! A result more than 1 mm from the truth must carry an error or a warning that says why
//! (`ambiguous-mirror`, `inconsistent-lengths`, `not-converged`); a result within 1 mm must
//! not be flagged `above-anchors`, and a result that this test finds above the anchors (its
//! own statics check) must be. For `geometric`, whose estimate is a region's centroid, the
//! region's guarantee must hold (the truth in its box and within `max_error` of the
//! estimate) unless it says `truncated-region`, and a region that holds the truth's mirror
//! image far from it must say `ambiguous-mirror`.
//!
//! `cargo test --release -p dscr --test every_geometry -- --nocapture` prints the counts the
//! "Every geometry the robot file accepts" of `docs/findings.md` quotes.

use std::collections::BTreeMap;

use dscr::fk::{FkOptions, ForwardKinematics, Geometric, Method, Warning};
use dscr::{Cable, Robot, Workspace};
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Robots per family; six families, ten poses each: 12,000 poses per method.
const ROBOTS_PER_FAMILY: u64 = 200;
const POSES_PER_ROBOT: usize = 10;
/// The accuracy a result must have, or explain (m).
const ACCURACY: f64 = 1e-3;

#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Family {
    Heights,
    Flat,
    Tilted,
    NearlyCoplanar,
    Vertical,
    Printer,
}

const FAMILIES: [Family; 6] = [
    Family::Heights,
    Family::Flat,
    Family::Tilted,
    Family::NearlyCoplanar,
    Family::Vertical,
    Family::Printer,
];

struct Case {
    family: Family,
    seed: u64,
    robot: Robot,
    anchors: Vec<Vector3<f64>>,
    poses: Vec<Vector3<f64>>,
    /// The anchors' best-fit plane, computed here: centroid and unit normal (z >= 0).
    plane: (Vector3<f64>, Vector3<f64>),
}

fn log_uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    rng.random_range(lo.ln()..hi.ln()).exp()
}

/// `n` points on a jittered ellipse of semi-axes `rx`, `ry` around `(cx, cy)`.
fn ellipse(rng: &mut ChaCha8Rng, n: usize, cx: f64, cy: f64, rx: f64, ry: f64) -> Vec<[f64; 2]> {
    let rotation = rng.random_range(0.0..std::f64::consts::TAU);
    (0..n)
        .map(|k| {
            let angle = rotation
                + (k as f64 + rng.random_range(-0.35..0.35)) * std::f64::consts::TAU / n as f64;
            [cx + rx * angle.cos(), cy + ry * angle.sin()]
        })
        .collect()
}

fn best_fit_plane(anchors: &[Vector3<f64>]) -> (Vector3<f64>, Vector3<f64>) {
    let centroid = anchors.iter().sum::<Vector3<f64>>() / anchors.len() as f64;
    let scatter: Matrix3<f64> = anchors
        .iter()
        .map(|a| (a - centroid) * (a - centroid).transpose())
        .sum();
    let eigen = SymmetricEigen::new(scatter);
    let mut normal = eigen
        .eigenvectors
        .column(eigen.eigenvalues.imin())
        .into_owned();
    if normal.z < 0.0 {
        normal = -normal;
    }
    (centroid, normal)
}

fn robot_of(family: Family, seed: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = if family == Family::Printer {
        rng.random_range(4..=8)
    } else {
        rng.random_range(3..=8)
    };
    let span = log_uniform(&mut rng, 0.5, 200.0);
    let c = Vector3::new(
        rng.random_range(-2.0..2.0) * span,
        rng.random_range(-2.0..2.0) * span,
        rng.random_range(-1.0..1.0) * span,
    );
    let rx = span / 2.0;
    let ry = rx * rng.random_range(0.6..1.0);
    let slope = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
    let mut anchors: Vec<Vector3<f64>> = match family {
        Family::Vertical => {
            let theta: f64 = rng.random_range(0.0..std::f64::consts::TAU);
            let d = Vector3::new(theta.cos(), theta.sin(), 0.0);
            ellipse(&mut rng, n, 0.0, 0.0, rx, ry)
                .into_iter()
                .map(|[u, h]| c + d * u + Vector3::z() * h)
                .collect()
        }
        Family::Printer => {
            let high = if n >= 6 { 2 } else { 1 };
            let mut anchors: Vec<Vector3<f64>> = ellipse(&mut rng, n - high, c.x, c.y, rx, ry)
                .into_iter()
                .map(|[x, y]| Vector3::new(x, y, c.z + rng.random_range(-0.02..0.02) * span))
                .collect();
            for _ in 0..high {
                anchors.push(Vector3::new(
                    c.x + rng.random_range(-0.3..0.3) * rx,
                    c.y + rng.random_range(-0.3..0.3) * ry,
                    c.z + rng.random_range(0.5..1.5) * span,
                ));
            }
            // The high anchors first or last: `conventional` uses cables 1-3.
            if rng.random_bool(0.5) {
                anchors.rotate_right(high);
            }
            anchors
        }
        _ => ellipse(&mut rng, n, c.x, c.y, rx, ry)
            .into_iter()
            .map(|[x, y]| {
                let z = match family {
                    Family::Flat => c.z,
                    Family::Heights => c.z + rng.random_range(-0.5..0.5) * span,
                    Family::Tilted | Family::NearlyCoplanar => {
                        let off = if family == Family::NearlyCoplanar {
                            rng.random_range(-1e-4..1e-4) * span
                        } else {
                            0.0
                        };
                        c.z + slope[0] * (x - c.x) + slope[1] * (y - c.y) + off
                    }
                    Family::Vertical | Family::Printer => unreachable!(),
                };
                Vector3::new(x, y, z)
            })
            .collect(),
    };
    if family == Family::Flat {
        // One height exactly, as a robot file would give it.
        for a in &mut anchors {
            a.z = c.z;
        }
    }
    let cables: Vec<Cable> = anchors.iter().map(|a| Cable::new((*a).into())).collect();
    let radius = span * log_uniform(&mut rng, 1e-5, 1e-2);
    let mut robot = Robot::new(format!("{family:?}-{seed}"), cables)
        .expect("valid layout")
        .with_anchor_radius(radius)
        .expect("valid radius");
    if rng.random_bool(0.5) {
        robot = robot
            .with_length_tolerance(span * log_uniform(&mut rng, 1e-6, 1e-3))
            .expect("valid tolerance");
    }
    let lowest = anchors.iter().map(|a| a.z).fold(f64::INFINITY, f64::min);
    if family == Family::Printer {
        let workspace = Workspace::new(
            [c.x - 0.6 * rx, c.y - 0.6 * ry, lowest - 0.6 * span],
            [c.x + 0.6 * rx, c.y + 0.6 * ry, lowest + 0.3 * span],
        )
        .expect("valid box");
        robot = robot
            .with_workspace(workspace)
            .expect("below the high anchor");
    }
    let plane = best_fit_plane(&anchors);
    let vertical = family == Family::Vertical;
    let region = robot.admissible_region();
    let (lo, hi) = anchors.iter().fold(
        (
            Vector3::repeat(f64::INFINITY),
            Vector3::repeat(f64::NEG_INFINITY),
        ),
        |(lo, hi), a| (lo.inf(a), hi.sup(a)),
    );
    let mut poses = Vec::with_capacity(POSES_PER_ROBOT);
    while poses.len() < POSES_PER_ROBOT {
        let p = if rng.random_bool(0.7) {
            // Below a random point of the convex hull, where the cables can hold it.
            let weights: Vec<f64> = (0..n)
                .map(|_| -rng.random_range(1e-9f64..1.0).ln())
                .collect();
            let total: f64 = weights.iter().sum();
            let on_hull = anchors
                .iter()
                .zip(&weights)
                .map(|(a, w)| a * (w / total))
                .sum::<Vector3<f64>>();
            let mut p = on_hull - Vector3::z() * span * log_uniform(&mut rng, 1e-2, 1.0);
            if vertical {
                p += plane.1 * span * rng.random_range(-0.5..0.5);
            }
            p
        } else {
            let margin = 0.3 * span;
            Vector3::new(
                rng.random_range(lo.x - margin..hi.x + margin),
                rng.random_range(lo.y - margin..hi.y + margin),
                lowest - span * log_uniform(&mut rng, 1e-2, 1.0),
            )
        };
        if region.supports(&p) && !above_anchors(&anchors, &plane, &p, vertical, 1e-9 * span) {
            poses.push(p);
        }
    }
    Case {
        family,
        seed,
        robot,
        anchors,
        poses,
        plane,
    }
}

/// This test's own statics check: above the highest anchor, or beyond the highest anchor
/// along the upward normal of a plane that is not vertical.
fn above_anchors(
    anchors: &[Vector3<f64>],
    (_, normal): &(Vector3<f64>, Vector3<f64>),
    p: &Vector3<f64>,
    vertical: bool,
    slack: f64,
) -> bool {
    let highest = anchors
        .iter()
        .map(|a| a.z)
        .fold(f64::NEG_INFINITY, f64::max);
    let top = anchors
        .iter()
        .map(|a| a.dot(normal))
        .fold(f64::NEG_INFINITY, f64::max);
    p.z > highest + slack || (!vertical && normal.z > 1e-6 && p.dot(normal) > top + slack)
}

/// Whether `p` lies in every lower half-shell of `lengths` with radius `r`, and below the
/// anchors' plane raised by `r`: the geometric method's region, computed here.
fn in_region(case: &Case, lengths: &[f64], r: f64, p: &Vector3<f64>) -> bool {
    let (_, normal) = case.plane;
    let top = case
        .anchors
        .iter()
        .map(|a| a.dot(&normal))
        .fold(f64::NEG_INFINITY, f64::max);
    let below_plane = case.family == Family::Vertical || p.dot(&normal) <= top + r;
    below_plane
        && case.anchors.iter().zip(lengths).all(|(a, l)| {
            let d = (p - a).norm();
            p.z <= a.z && d <= l + r && d >= l - r
        })
}

#[derive(Default)]
struct Tally {
    poses: usize,
    within: usize,
    /// More than 1 mm off, with a warning that says why.
    explained: usize,
    /// Geometric: the truth within the region's guaranteed bounds.
    guaranteed: usize,
    errors: BTreeMap<String, usize>,
    warnings: BTreeMap<&'static str, usize>,
    failures: Vec<String>,
}

fn error_kind(e: &dscr::Error) -> String {
    format!("{e:?}")
        .split([' ', '{', '('])
        .next()
        .unwrap_or("?")
        .to_owned()
}

#[test]
fn every_method_finds_the_right_root_or_says_why_on_every_geometry() {
    let mut tallies: BTreeMap<(&'static str, Family), Tally> = BTreeMap::new();
    for family in FAMILIES {
        for k in 0..ROBOTS_PER_FAMILY {
            let seed = 1_000 * (family as u64 + 1) + k;
            let case = robot_of(family, seed);
            check_case(&case, &mut tallies);
        }
    }
    let mut failures = Vec::new();
    println!("method, family: poses, within 1 mm, warnings, errors");
    for ((method, family), t) in &tallies {
        println!(
            "{method}, {family:?}: {} poses, {} within 1 mm, warnings {:?}, errors {:?}, {} failures",
            t.poses,
            t.within,
            t.warnings,
            t.errors,
            t.failures.len()
        );
        failures.extend(t.failures.iter().take(5).cloned());
    }
    println!(
        "| method | poses | within 1 mm | off, flagged | errors | geometric: truth in its bounds | failures |"
    );
    println!("| --- | --- | --- | --- | --- | --- | --- |");
    for method in Method::STRAIGHT_CABLE {
        let mut sum = Tally::default();
        for (_, t) in tallies.iter().filter(|((m, _), _)| *m == method.name()) {
            sum.poses += t.poses;
            sum.within += t.within;
            sum.explained += t.explained;
            sum.guaranteed += t.guaranteed;
            let errors: usize = t.errors.values().sum();
            sum.errors
                .entry(String::new())
                .and_modify(|e| *e += errors)
                .or_insert(errors);
            sum.failures.extend(t.failures.iter().cloned());
        }
        let errors = sum.errors.values().sum::<usize>();
        println!(
            "| {method} | {} | {} | {} | {errors} | {} | {} |",
            sum.poses,
            sum.within,
            sum.explained,
            if method == Method::Geometric {
                sum.guaranteed.to_string()
            } else {
                "-".to_owned()
            },
            sum.failures.len()
        );
        assert!(sum.poses >= 10_000, "{method}: only {} poses", sum.poses);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

fn check_case(case: &Case, tallies: &mut BTreeMap<(&'static str, Family), Tally>) {
    let robot = &case.robot;
    let span = robot.span();
    let options = FkOptions::for_robot(robot);
    let radius = options.anchor_radius();
    for method in Method::STRAIGHT_CABLE {
        let tally = tallies.entry((method.name(), case.family)).or_default();
        let solver: Result<Box<dyn ForwardKinematics>, dscr::Error> = match method {
            // The centroid to 1 % of R: this test checks bounds and warnings, not accuracy.
            Method::Geometric => Geometric::with_options(robot, options)
                .and_then(|g| g.with_tolerance(0.01 * radius))
                .map(|g| Box::new(g) as Box<dyn ForwardKinematics>),
            _ => method.solver(robot, options),
        };
        let solver = match solver {
            Ok(s) => s,
            Err(e) => {
                tally.poses += case.poses.len();
                *tally
                    .errors
                    .entry(format!("robot: {}", error_kind(&e)))
                    .or_default() += case.poses.len();
                continue;
            }
        };
        for truth in &case.poses {
            tally.poses += 1;
            let lengths: Vec<f64> = case.anchors.iter().map(|a| (truth - a).norm()).collect();
            let where_ = format!(
                "{method} on {:?} seed {} (n = {}, span {span:.3} m, R {radius:.3e} m), truth {:?}",
                case.family,
                case.seed,
                case.anchors.len(),
                truth.as_slice()
            );
            let solution = match solver.solve(&lengths) {
                Ok(s) => s,
                Err(e) => {
                    *tally.errors.entry(error_kind(&e)).or_default() += 1;
                    continue;
                }
            };
            for w in solution.warnings.iter() {
                *tally.warnings.entry(w.code()).or_default() += 1;
            }
            let error = (solution.position - truth).norm();
            if error <= ACCURACY {
                tally.within += 1;
            }
            let warned = |w: Warning| solution.warnings.contains(w);
            let above = above_anchors(
                &case.anchors,
                &case.plane,
                &solution.position,
                case.family == Family::Vertical,
                1e-9 * span,
            );
            if above && !warned(Warning::AboveAnchors) {
                tally.failures.push(format!(
                    "{where_}: estimate above the anchors, not flagged: {solution:?}"
                ));
            }
            if method == Method::Geometric {
                let region = solution.region.expect("geometric has a region");
                let in_box = (0..3).all(|k| region.min[k] <= truth[k] && truth[k] <= region.max[k]);
                let guaranteed = in_box && error <= region.max_distance;
                tally.guaranteed += usize::from(guaranteed);
                if !guaranteed && !warned(Warning::TruncatedRegion) {
                    tally.failures.push(format!(
                        "{where_}: the truth is outside the guaranteed bounds without a warning: {solution:?}"
                    ));
                }
                let (centroid, normal) = case.plane;
                let mirror = truth - normal * (2.0 * (truth - centroid).dot(&normal));
                if (mirror - truth).norm() > 2.0 * radius.max(ACCURACY)
                    && in_region(case, &lengths, radius, &mirror)
                    && in_region(case, &lengths, radius, truth)
                    && !warned(Warning::AmbiguousMirror)
                {
                    tally.failures.push(format!(
                        "{where_}: the region holds the mirror image {:?} too, not flagged: {solution:?}",
                        mirror.as_slice()
                    ));
                }
            } else {
                let reason = warned(Warning::AmbiguousMirror)
                    || warned(Warning::InconsistentLengths)
                    || warned(Warning::NotConverged);
                if error > ACCURACY {
                    if reason {
                        tally.explained += 1;
                    } else {
                        tally.failures.push(format!(
                            "{where_}: {error:.3e} m off without a reason: {solution:?}"
                        ));
                    }
                }
                if error <= ACCURACY && warned(Warning::AboveAnchors) {
                    tally.failures.push(format!(
                        "{where_}: exact but flagged above-anchors: {solution:?}"
                    ));
                }
            }
        }
    }
}

/// Found: anchors in the vertical plane y = 0, exact lengths of (0, 1, -2): `nonlinear`
/// returned the mirror pose (0, -1, -2) with no warning, while the closed forms warned.
/// Every method now returns one of the two and says `ambiguous-mirror`.
#[test]
fn every_method_flags_the_mirror_of_a_vertical_plane() {
    let robot = dscr::robots::wall();
    let truth = Vector3::new(0.0, 1.0, -2.0);
    let mirror = Vector3::new(0.0, -1.0, -2.0);
    let lengths = robot.inverse_kinematics(&truth).unwrap();
    for method in Method::STRAIGHT_CABLE {
        let solver = method.solver(&robot, FkOptions::for_robot(&robot)).unwrap();
        let solution = solver.solve(&lengths).unwrap();
        assert!(
            solution.warnings.contains(Warning::AmbiguousMirror),
            "{method}: {solution:?}"
        );
        if method != Method::Geometric {
            let off = (solution.position - truth)
                .norm()
                .min((solution.position - mirror).norm());
            assert!(off < 1e-9, "{method}: {solution:?}");
        }
    }
}

/// Found: three coplanar anchors and a pose in their plane: `nonlinear` rejected the exact
/// pose with "did not converge in 100 iterations (RMS residual 1.28e-16 m)". A residual at
/// round-off is converged, whatever the step along the singular normal.
#[test]
fn a_pose_in_the_plane_of_three_anchors_converges() {
    let anchors = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [1.0, 2.0, 0.0]];
    let robot = Robot::from_anchors("tripod", &anchors).unwrap();
    let truth = Vector3::new(1.0, 0.7, 0.0);
    let lengths = robot.inverse_kinematics(&truth).unwrap();
    let solution = method_solve(Method::Nonlinear, &robot, &lengths);
    assert!(solution.converged, "{solution:?}");
    assert!(!solution.warnings.contains(Warning::NotConverged));
    assert!(solution.warnings.contains(Warning::NearSingular));
    assert!((solution.position - truth).norm() < 1e-6, "{solution:?}");
}

fn method_solve(method: Method, robot: &Robot, lengths: &[f64]) -> dscr::fk::FkSolution {
    method
        .solver(robot, FkOptions::for_robot(robot))
        .unwrap()
        .solve(lengths)
        .unwrap()
}

/// Found: three anchors low and one high, the end effector above the low ones (exact
/// lengths): `conventional` took the root below the low anchors' plane, 2.33 m off on every
/// pose with only `inconsistent-lengths`. Cable 4 tells the roots apart: exact now.
#[test]
fn conventional_uses_the_high_anchor_of_a_printer_to_choose_the_root() {
    // Without an anchor radius: a mirror then fits only within the length tolerance.
    let anchors: Vec<[f64; 3]> = dscr::robots::printer().anchors().map(Into::into).collect();
    let robot = Robot::from_anchors("printer", &anchors).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for _ in 0..300 {
        // Not within 10 cm of the low anchors' plane, where the two roots are within the
        // length tolerance of each other and rightly flagged.
        let height = rng.random_range(0.1..1.3) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let truth = Vector3::new(
            rng.random_range(-0.8..0.8),
            rng.random_range(-0.6..0.6),
            height,
        );
        let lengths = robot.inverse_kinematics(&truth).unwrap();
        for method in [
            Method::Conventional,
            Method::LeastSquares,
            Method::Nonlinear,
        ] {
            let solution = method_solve(method, &robot, &lengths);
            assert!(
                (solution.position - truth).norm() < 1e-9,
                "{method}: {truth:?} {solution:?}"
            );
            assert!(
                !solution.warnings.contains(Warning::AmbiguousMirror),
                "{method}: {solution:?}"
            );
        }
    }
}

/// Found: a 100 m stadium whose masts are 29-32 m high (R = 1 m, true anchors within R of the
/// nominal ones, poses 3 m to 60 m below the lowest anchor): `nonlinear` returned a position
/// above every anchor with no warning, `least-squares` some too. Every estimate above the
/// anchors now carries `above-anchors`, and `nonlinear` tries the mirror start before it
/// settles there.
#[test]
fn no_estimate_above_the_stadium_masts_goes_unflagged() {
    let nominal = [
        [-50.0, -35.0, 29.0],
        [-50.0, 35.0, 30.5],
        [50.0, 35.0, 32.0],
        [50.0, -35.0, 29.7],
    ];
    let robot = Robot::from_anchors("stadium", &nominal)
        .unwrap()
        .with_anchor_radius(1.0)
        .unwrap();
    let region = robot.admissible_region();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let (mut flagged, mut poses) = (0, 0);
    for _ in 0..20 {
        let moved: Vec<[f64; 3]> = nominal
            .iter()
            .map(|a| {
                let d = loop {
                    let d = Vector3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    );
                    if d.norm() <= 1.0 {
                        break d;
                    }
                };
                (Vector3::from(*a) + d).into()
            })
            .collect();
        let truth_robot = Robot::from_anchors("true", &moved).unwrap();
        for _ in 0..100 {
            let truth = Vector3::new(
                rng.random_range(-45.0..45.0),
                rng.random_range(-30.0..30.0),
                29.0 - rng.random_range(3.0..60.0),
            );
            let lengths = truth_robot.inverse_kinematics(&truth).unwrap();
            poses += 1;
            for method in [
                Method::Conventional,
                Method::LeastSquares,
                Method::Nonlinear,
            ] {
                let Ok(solution) = robot_solve(method, &robot, &lengths) else {
                    continue;
                };
                let above = !region.supports(&solution.position);
                assert_eq!(
                    above,
                    solution.warnings.contains(Warning::AboveAnchors),
                    "{method}: {solution:?}"
                );
                assert!(
                    solution.position.z <= 32.0 || above,
                    "{method}: {solution:?}"
                );
                flagged += usize::from(above);
            }
        }
    }
    assert_eq!(poses, 2000);
    println!("{flagged} estimates flagged above-anchors");
}

fn robot_solve(
    method: Method,
    robot: &Robot,
    lengths: &[f64],
) -> Result<dscr::fk::FkSolution, dscr::Error> {
    method
        .solver(robot, FkOptions::for_robot(robot))?
        .solve(lengths)
}
