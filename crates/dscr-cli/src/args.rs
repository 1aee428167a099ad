//! The command line, as clap sees it.

use std::path::PathBuf;

use clap::{Parser, Subcommand};

/// Kinematics of deployable suspended cable robots: inverse and forward kinematics for robots
/// whose anchors are known only roughly (ARAS-CAM, Spidercam-like camera robots, rescue
/// robots). Lengths are in metres, z points up, the end effector hangs below the anchors.
///
/// Without --robot every command uses the built-in ARAS-CAM: anchors at (-4,-3,0), (-4,3,0),
/// (4,3,0), (4,-3,0), anchor radius 0.25 m (`dscr robot` prints it).
#[derive(Debug, Parser)]
#[command(
    name = "dscr",
    version,
    about,
    long_about,
    after_help = "Exit status: 0 success; 1 some rows could not be computed (every row is still \
                  written, with an `error` column); 2 the command could not run (bad arguments, \
                  input file or robot file); 130 or 143 stopped by SIGINT or SIGTERM (no \
                  temporary file is left behind)."
)]
pub struct Args {
    /// Robot file (TOML; see docs/robot-file.md or `dscr robot` for the format). May stand
    /// before or after the subcommand.
    #[arg(long, global = true, value_name = "FILE")]
    pub robot: Option<PathBuf>,

    #[command(subcommand)]
    pub command: Command,
}

/// Input and output files of a CSV command.
#[derive(Debug, clap::Args)]
pub struct Io {
    /// Input CSV with a header row (default: standard input; `-` also means standard input).
    #[arg(long, short, value_name = "FILE")]
    pub input: Option<PathBuf>,
    /// Output CSV (default: standard output). Written to a temporary beside it and renamed
    /// into place when complete, so a run that stops leaves an existing file as it was
    /// (track writes the file as it goes); the input file itself is refused.
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

/// The forward-kinematics method and its settings, shared by `fk` and `track`.
#[derive(Debug, clap::Args)]
pub struct FkArgs {
    /// Forward-kinematics method. The first four are the paper's straight cables; sag models
    /// cables that sag under their weight and stretch under their tension (the elastic
    /// catenary, docs/methods.md, "Sag and stretch") and needs a robot file with `[platform]
    /// mass` and the cables' `ea` and `mass_per_length` (or `weight`). On such a robot the
    /// straight-cable methods flag every row straight-cable-model.
    #[arg(long, short, default_value = "nonlinear", value_parser = method_names())]
    pub method: String,
    /// Anchor-uncertainty radius R (m): the consistency check's allowance on every length
    /// and, for geometric, the thickness of the shells l_i - R <= |P - A_i| <= l_i + R
    /// (default: the robot's uncertainty.anchor_radius, or 0; geometric needs R > 0).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub anchor_radius: Option<f64>,
    /// Tolerance on the readings beyond R (m) (default: the robot's
    /// uncertainty.length_tolerance, or 0.01).
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub length_tolerance: Option<f64>,
    /// Condition number above which a solution is flagged near-singular.
    #[arg(
        long,
        value_name = "C",
        default_value_t = dscr::fk::DEFAULT_CONDITION_LIMIT,
        allow_negative_numbers = true
    )]
    pub condition_limit: f64,
    /// sag: solve each row again from six starts 5 % of the robot's span away and flag
    /// other-equilibrium when one ends at another equilibrium (about eight times the time).
    #[arg(long)]
    pub check_equilibria: bool,
    #[command(flatten)]
    pub geometric: GeometricArgs,
}

/// A parameter `calibrate --estimate` can estimate besides the anchors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Estimate {
    /// Each cable's length offset (m).
    Offsets,
    /// Each pulley's radius (m).
    PulleyRadius,
    /// Each spool's radius at motor angle 0 (m), from motor angles.
    SpoolRadius,
}

/// Line formats of `track`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum StreamFormat {
    /// CSV with a header row.
    Csv,
    /// One JSON object per line.
    Jsonl,
}

/// Options of the geometric method.
#[derive(Debug, clap::Args)]
pub struct GeometricArgs {
    /// geometric: do not add the home correction (the offset between the robot file's [home]
    /// position and the centroid computed there); it is on whenever the robot has a [home].
    #[arg(long)]
    pub no_home_correction: bool,
    /// geometric: accuracy of the centroid (m), default 0.0001 (0.1 mm); from 1e-6 R (0.25 um
    /// for the built-in robot) upwards. The time grows about as 1/M: 1e-6 takes some 15 ms a
    /// row on the built-in robot.
    #[arg(long, value_name = "M", allow_negative_numbers = true)]
    pub tolerance: Option<f64>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the robot in use as a robot file (TOML); reading it back gives the same robot.
    Robot,

    /// Inverse kinematics: CSV with columns x,y,z (m) -> adds l1..ln, the cable-length
    /// readings (m, each cable's length_offset included), through each cable's pulley when it
    /// has one; and m1..mn, the motor angles (degrees) through the spools, when every cable
    /// has a spool.
    ///
    /// With --tensions also t1..tn, the cable tensions (N) that hold the platform there (the
    /// minimum 2-norm distribution within each cable's min_tension and max_tension; see
    /// docs/methods.md, "Statics"), and feasible: true when every tension is within its
    /// limits. An infeasible position keeps its row: feasible is false and the tensions are
    /// the least-norm ones without limits, some below min_tension (a cable that goes slack)
    /// or above max_tension. The robot file needs `[platform] mass` (kg).
    ///
    /// Other columns are carried through unchanged; a row that cannot be computed (a position
    /// on a pulley's swivel axis or within a pulley, a length a spool cannot wind) gets empty
    /// lengths and an `error` column saying why, and the exit status is 1.
    Ik {
        /// Add the tensions t1..tn (N) and `feasible`; needs `[platform] mass` in the robot
        /// file.
        #[arg(long)]
        tensions: bool,
        #[command(flatten)]
        io: Io,
    },

    /// Forward kinematics: CSV with columns l1..ln (m, as the encoders read), or m1..mn
    /// (motor angles, degrees, for a robot whose cables all have spools) -> adds x,y,z (m) and
    /// diagnostics.
    ///
    /// Added columns: x, y, z; residual_rms and residual_max, the cable-length residuals at the
    /// estimate (m); condition, the condition number of the cable directions (large near the
    /// anchor plane); iterations and converged (iterative methods); warning (codes joined by
    /// `;`: near-singular, inconsistent-lengths, outside-workspace, not-converged,
    /// ambiguous-mirror (a mirror pose fits too), above-anchors (where no cable could hold
    /// the end effector), truncated-region (geometric: the region reaches an anchor's height,
    /// above which it does not look), straight-cable-model (cables run over pulleys and the
    /// method's model is the straight cable's: a closed form whose iteration to the pulley
    /// model did not converge, or geometric, whose region is of straight shells corrected at
    /// the estimate; the position may be off by up to about the pulley radius; or any
    /// straight-cable method on a robot whose cables sag and stretch), other-equilibrium (sag
    /// with --check-equilibria: a start 5 % of the span away found another equilibrium for
    /// the same readings)); error.
    /// The residuals are always against the full model, pulleys included; for sag,
    /// residual_rms is the RMS of the cables' catenary misses (m) and residual_max the largest
    /// miss or the platform's motion under the force left out of equilibrium (m). With --method geometric also volume (m^3) of the intersection
    /// of the shells, its guaranteed bounding box xmin, xmax, ymin, ymax, zmin, zmax (m), and
    /// max_error, the largest distance from the estimate to the region: the worst-case error
    /// when every anchor is within R (m), and model_error (m; 0 without pulleys): how far the
    /// pulley correction of any shell varies over the box, so that the true region lies between
    /// those of radii R - model_error and R + model_error. Other columns are carried through unchanged. A row that cannot
    /// be solved gets empty numbers and an `error`, and the exit status is 1.
    Fk {
        #[command(flatten)]
        fk: FkArgs,
        #[command(flatten)]
        io: Io,
    },

    /// Forward kinematics on a live stream: one sample of encoder readings per input line, one
    /// position per output line, written and flushed at once.
    ///
    /// `encoder-reader | dscr track | consumer`. CSV (default): a header row first, then one
    /// row per sample with columns l1..ln (m), or m1..mn (motor angles, degrees, through the
    /// spools); the output adds the columns of `dscr fk` (x, y, z, residual_rms,
    /// residual_max, condition, iterations, converged, warning, error), other columns (a
    /// timestamp) carried through. JSON lines (--format jsonl): one object per line with
    /// numbers l1..ln, or an array `lengths`, or numbers m1..mn; the output is the object with x, y, z,
    /// residual_rms, residual_max, condition (null when infinite), iterations, converged and
    /// warnings (a list of codes) added, or an `error` string. Each sample is warm-started
    /// from the previous solution (sag: one Newton solve from there, without
    /// --check-equilibria), with a cold start when that fails or there is none. A bad
    /// line gives an output line with the error in its place and the stream goes on; the
    /// command stops at the end of the input, and quietly when the output pipe closes. Memory
    /// stays constant however long it runs. Exit status 1 when some lines failed.
    Track {
        #[command(flatten)]
        fk: FkArgs,
        /// Input and output format.
        #[arg(long, value_enum, default_value = "csv")]
        format: StreamFormat,
        #[command(flatten)]
        io: Io,
    },

    /// The paper's experiment (Section V): install the robot with anchor errors, drive the end
    /// effector along a path, and compare every forward-kinematics method's estimates, made
    /// with the nominal anchors, with the truth.
    ///
    /// Prints the paper's Table I (representative points, each method's estimate and error),
    /// each method's mean, RMS and maximum error, and whether the paper's claim holds in this
    /// run. --out DIR also writes path.csv, summary.csv, path.png, errors.png and report.md.
    Simulate {
        /// Installation error of every anchor coordinate (uniform): a fraction of the anchor's
        /// horizontal distance from the anchors' centre, as `5%` or `0.05`, or a bound in
        /// metres, as `0.2m`. The geometric method's R is the radius of the ball that holds
        /// every such error (sqrt(3) times the largest bound).
        #[arg(
            long,
            default_value = "5%",
            value_name = "E",
            allow_hyphen_values = true
        )]
        anchor_error: String,
        /// Path: a CSV with columns x,y,z (m) (default: the spiral).
        #[arg(long, value_name = "FILE", conflicts_with = "grid")]
        path: Option<PathBuf>,
        /// Path: a grid over the workspace with this step (m), instead of the spiral.
        #[arg(long, value_name = "M", allow_negative_numbers = true)]
        grid: Option<f64>,
        /// Points of the spiral (3 turns through the workspace, top to bottom).
        #[arg(
            long,
            default_value_t = 200,
            value_name = "N",
            allow_negative_numbers = true
        )]
        points: usize,
        /// Gaussian noise on every length reading, standard deviation (m).
        #[arg(
            long,
            default_value_t = 0.0,
            value_name = "M",
            allow_negative_numbers = true
        )]
        length_noise: f64,
        /// Constant offsets on the readings that the estimators do not know (m): one value for
        /// every cable, or one per cable, comma separated.
        #[arg(
            long,
            value_delimiter = ',',
            value_name = "M,...",
            allow_hyphen_values = true
        )]
        length_offset: Vec<f64>,
        /// Home pose of geometric+home x,y,z (m): where the robot is parked and its position
        /// is known, the paper's home mapping (default: the robot file's [home] position,
        /// else the centre of the workspace box).
        #[arg(
            long,
            value_delimiter = ',',
            num_args = 1,
            allow_hyphen_values = true,
            value_name = "X,Y,Z"
        )]
        home: Option<Vec<f64>>,
        /// The true robot's cables run over swivelling pulleys of this radius (m), axis up
        /// (the winch at the mast's foot). Every estimator ignores them (the nominal cables
        /// are straight), calibrated included, except calibrated+pulley: the calibration and
        /// the nonlinear method with the pulley model, shown side by side.
        #[arg(long, value_name = "M", allow_negative_numbers = true)]
        pulley_radius: Option<f64>,
        /// Seed of the anchor errors and noise: the same seed gives the same numbers.
        #[arg(long, default_value_t = 1, allow_negative_numbers = true)]
        seed: u64,
        /// Run N independent anchor-error draws and report the distribution of each method's
        /// per-trial mean error.
        #[arg(long, value_name = "N", allow_negative_numbers = true)]
        trials: Option<usize>,
        /// Write path.csv, summary.csv, path.png, errors.png, report.md (and with --trials
        /// trials.csv and histogram.png) to DIR.
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Print the summary as one JSON object: {"methods": {name: {mean, rms, max}}} in
        /// metres, and with --trials a "trials" object with its own "methods" map of {mean,
        /// median, p95, max, beats_conventional}.
        #[arg(long)]
        json: bool,
    },

    /// Self-calibration: the true anchors (and encoder offsets) from the robot's own cable
    /// lengths at many poses, or (--plan K) the poses to drive to for the best calibration.
    ///
    /// LOG.csv has columns l1..ln (readings, m) or m1..mn (motor angles, degrees, through
    /// each cable's [cables.spool]) per pose, and x,y,z filled only on the rows whose position
    /// is known (reference marks). Each cable's length is its model's: over its pulley when
    /// the robot file gives one ([cables.pulley]), straight otherwise. Prints a report;
    /// --output writes the calibrated robot file, which `dscr --robot FILE ...` then uses.
    Calibrate {
        /// The log of readings (CSV).
        #[arg(long, short, value_name = "LOG.csv", required_unless_present = "plan")]
        input: Option<PathBuf>,
        /// Estimate a constant length offset per cable too (relative encoders); the same as
        /// `--estimate offsets`.
        #[arg(long)]
        estimate_offsets: bool,
        /// Parameters to estimate besides the anchors, comma-separated: `offsets` (as
        /// --estimate-offsets; from motor angles, the correction of each spool's
        /// reference_length), `pulley-radius` (every pulley's radius; the robot file needs
        /// [cables.pulley] tables), `spool-radius` (every spool's radius at motor angle 0;
        /// needs a [cables.spool] table on every cable and a log of motor angles m1..mn).
        /// Each has a weak prior around the robot file's value: 1 m for an offset, 0.1 m for
        /// a radius.
        #[arg(long, value_enum, value_delimiter = ',', value_name = "LIST")]
        estimate: Vec<Estimate>,
        /// Standard deviation of the length readings (m).
        #[arg(
            long,
            default_value_t = 0.5e-3,
            value_name = "M",
            allow_negative_numbers = true
        )]
        length_noise: f64,
        /// Robust loss: Huber with this threshold in standard deviations (default: squared).
        #[arg(long, value_name = "K", allow_negative_numbers = true)]
        huber: Option<f64>,
        /// Plan a calibration run instead: K poses in the workspace that make FK with the
        /// calibrated robot most accurate, --marks of them reference marks (column
        /// `reference` = 1: measure their position and fill x,y,z in the log). With
        /// --estimate-offsets or --estimate the plan also serves those parameters (with
        /// spool-radius, for a log of motor angles).
        #[arg(
            long,
            value_name = "K",
            conflicts_with = "input",
            allow_negative_numbers = true
        )]
        plan: Option<usize>,
        /// With --plan: how many of the poses are reference marks (the frame needs 3).
        #[arg(
            long,
            value_name = "M",
            default_value_t = 3,
            requires = "plan",
            allow_negative_numbers = true
        )]
        marks: usize,
        /// Output: the calibrated robot file (TOML), or with --plan the poses (CSV
        /// x,y,z,reference).
        #[arg(long, short, value_name = "FILE")]
        output: Option<PathBuf>,
        /// Print the result as JSON: anchors, length_offsets, anchor_std, pulley_radii,
        /// pulley_radius_std, spool_radii, spool_radius_std (null for a cable without one),
        /// residual_rms, iterations, converged (and more).
        #[arg(long)]
        json: bool,
    },

    /// The geometric method's picture (the paper's Fig. 7): sections of the intersection of
    /// the cables' uncertainty shells through its centroid (horizontal and two vertical), with
    /// the shells' boundaries, the region filled, the centroid, the guaranteed bounding box and
    /// the true position marked.
    GeometricPlot {
        /// Cable-length readings l1,l2,...,ln (m), one per cable.
        #[arg(
            long,
            value_delimiter = ',',
            required = true,
            allow_hyphen_values = true
        )]
        lengths: Vec<f64>,
        /// The true position x,y,z (m), to mark in the picture.
        #[arg(long, value_delimiter = ',', num_args = 1, allow_hyphen_values = true)]
        truth: Option<Vec<f64>>,
        /// Anchor-uncertainty radius R (m) (default: the robot's uncertainty.anchor_radius).
        #[arg(long, value_name = "M", allow_negative_numbers = true)]
        anchor_radius: Option<f64>,
        /// Output PNG file (its name must end in .png).
        #[arg(long, value_name = "FILE.png")]
        out: PathBuf,
    },

    /// Kinematic sensitivity (THEORY.md eqs. 5-12): how far the end effector moves per unit
    /// error of the robot's geometric parameters, at each position or as workspace maps.
    ///
    /// Without --map: CSV with columns x,y,z (m) -> adds `sigma` (with several --params, one
    /// `sigma_<set>` column per set), in metres of position error per metre (or per unit) of
    /// parameter error. With --anchor-bound and --length-bound, also `error_bound` (or
    /// `error_bound_<set>`): the worst-case position error (m) when every anchor coordinate is
    /// within +-anchor-bound and every length within +-length-bound (and, for pulley-radius,
    /// every pulley radius within +-pulley-radius-bound). With pulleys the Jacobian is the
    /// pulley model's: its rows are the unit vectors from the pulleys' exit points, and a
    /// position on a swivel axis or within a pulley is a row error. An infinite index (`inf`)
    /// marks a singular position. Every other column is kept; a row that has no index (not
    /// below the anchors, at an anchor, not a number) keeps its place with empty index
    /// columns and its message in an `error` column, and the exit status is then 1.
    ///
    /// With --map: the index on an (x, y) grid over the workspace at several heights (at most
    /// 64), written to DIR as map.csv (columns set,norm,x,y,z,sigma; one row per set and grid
    /// point, `inf` where singular), one PNG per parameter set (sensitivity-<set>.png, one
    /// panel per height, rows of four beyond 16) and height-profile.png (the index along the
    /// vertical through the workspace centre).
    Sensitivity {
        /// Parameter sets, comma separated: lengths, anchor-x, anchor-y, anchor-z, anchors
        /// (all anchor coordinates), all (anchors and lengths), pulley-radius (the pulley
        /// radii; only for a robot with pulleys) (default: all; with --map: lengths,
        /// anchor-x, anchor-y, anchor-z, all, and pulley-radius for a robot with pulleys).
        #[arg(long, short, value_delimiter = ',', value_name = "SETS")]
        params: Vec<String>,
        /// Norm on the parameter errors: `inf` (the paper's: every parameter off by up to its
        /// bound at once) or `2`.
        #[arg(long, default_value = "inf", value_parser = ["inf", "2"])]
        norm: String,
        /// Bound on each anchor coordinate's error (m), for the error_bound column; needs
        /// --length-bound.
        #[arg(
            long,
            value_name = "M",
            requires = "length_bound",
            allow_negative_numbers = true
        )]
        anchor_bound: Option<f64>,
        /// Bound on each cable length's error (m), for the error_bound column; needs
        /// --anchor-bound.
        #[arg(
            long,
            value_name = "M",
            requires = "anchor_bound",
            allow_negative_numbers = true
        )]
        length_bound: Option<f64>,
        /// Bound on each pulley radius's error (m), for the error_bound column of
        /// pulley-radius: the uncertainty of the radius the cable runs at (groove radius plus
        /// half the cable's diameter) [default: 0.0005, half a millimetre].
        #[arg(long, value_name = "M", allow_negative_numbers = true)]
        pulley_radius_bound: Option<f64>,
        /// Write workspace maps instead of reading positions.
        #[arg(long, requires = "out")]
        map: bool,
        /// Heights of the map panels (m), comma separated (default: four heights evenly
        /// spread over the workspace's z range).
        #[arg(
            long,
            value_delimiter = ',',
            value_name = "Z,...",
            requires = "map",
            allow_hyphen_values = true
        )]
        heights: Vec<f64>,
        /// Grid step of the map (m) (default: 1/140 of the workspace's x extent; 0.05 m for
        /// the built-in robot, a 141 x 101 grid).
        #[arg(
            long,
            value_name = "M",
            requires = "map",
            allow_negative_numbers = true
        )]
        step: Option<f64>,
        /// Output folder of --map (created if missing).
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        #[command(flatten)]
        io: Io,
    },

    /// The static (wrench-feasible) workspace: the grid points of the workspace box where
    /// tensions within every cable's limits hold the platform, with the smallest tension
    /// margin. The robot file needs `[platform] mass` (kg); each cable's limits are its
    /// min_tension (default 1 N) and max_tension (default none).
    ///
    /// Writes CSV (to --output, or standard output) with columns x,y,z (m), feasible
    /// (true/false), margin (N: the smallest of t_i - min_tension and max_tension - t_i over
    /// the cables, negative where infeasible), t1..tn (N), slack (the cables below
    /// min_tension, e.g. `1;2`: they would have to push), over (the cables above
    /// max_tension) and error (a point with no tensions at all, e.g. in the anchors' plane).
    /// A summary line on standard error gives the fraction that is feasible. With all
    /// anchors above the end effector no pretension raises every tension at once: where the
    /// weight leaves a cable slack, no distribution exists.
    ///
    /// With --map --out DIR: DIR/workspace.csv and one PNG per height,
    /// margin-z<HEIGHT>.png, the margin coloured over x and y, the infeasible points grey;
    /// the summary on standard output.
    Workspace {
        /// Grid step (m) in x, y and z, from the workspace box's lower corner (default: 1/70
        /// of the box's x extent; 0.1 m for the built-in robot).
        #[arg(long, value_name = "M", allow_negative_numbers = true)]
        step: Option<f64>,
        /// Draw one PNG per height to --out.
        #[arg(long, requires = "out")]
        map: bool,
        /// Heights of the grid (m), comma separated, instead of the box's z range in steps
        /// (with --map at most 64, one PNG each).
        #[arg(
            long,
            value_delimiter = ',',
            value_name = "Z,...",
            allow_hyphen_values = true
        )]
        heights: Vec<f64>,
        /// Output folder of --map (created if missing).
        #[arg(long, value_name = "DIR", requires = "map")]
        out: Option<PathBuf>,
        /// Output CSV without --map (default: standard output).
        #[arg(long, short, value_name = "FILE", conflicts_with = "map")]
        output: Option<PathBuf>,
    },

    /// Measure the speed of ik and of each fk method on this machine, over random poses in the
    /// robot's workspace.
    Bench {
        /// One JSON object per line: task, method, n, ns_per_solve, solves, failures,
        /// max_error_m, robot.
        #[arg(long)]
        json: bool,
        /// Number of distinct random poses (seeded, the same on every run).
        #[arg(
            long,
            default_value_t = 10_000,
            value_name = "N",
            allow_negative_numbers = true
        )]
        poses: usize,
        /// Minimum measuring time per task (s).
        #[arg(
            long,
            default_value_t = 0.5,
            value_name = "S",
            allow_negative_numbers = true
        )]
        seconds: f64,
    },
}

fn method_names() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(dscr::fk::Method::ALL.map(|m| m.name()))
}

/// What a numeric option's value must be: the library's [`dscr::Requirement`], so that a
/// rule is worded the same whichever layer applies it.
pub use dscr::Requirement as Rule;

/// `value` of the option `flag` when it obeys `rule`; otherwise an error that names the
/// option, the rule and the value, in the terms of the command line rather than the
/// library's.
pub fn check(flag: &str, value: f64, rule: Rule) -> anyhow::Result<f64> {
    if !rule.holds(value) {
        anyhow::bail!(refusal(flag, value, rule));
    }
    Ok(value)
}

/// `built`, an option of the library's set from the option `flag`: a value the builder
/// refused ([`dscr::Error::OutOfRangeSetting`]) is said in the terms of the command line, as
/// [`check`] says it; any other error as the library says it.
pub fn option<T>(flag: &str, built: dscr::Result<T>) -> anyhow::Result<T> {
    built.map_err(|error| match error {
        dscr::Error::OutOfRangeSetting {
            value, requirement, ..
        } => anyhow::anyhow!(refusal(flag, value, requirement)),
        other => other.into(),
    })
}

/// The message of `flag` given `value`, which breaks `rule`.
fn refusal(flag: &str, value: f64, rule: Rule) -> String {
    format!(
        "{flag} must be {rule} (got {})",
        crate::number::format(value)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn option_errors_name_the_option_the_rule_and_the_value() {
        let message = |flag, value, rule| check(flag, value, rule).unwrap_err().to_string();
        assert_eq!(
            message("--condition-limit", 0.5, Rule::AtLeast(1.0)),
            "--condition-limit must be at least 1 (got 0.5)"
        );
        assert_eq!(
            message("--condition-limit", f64::NAN, Rule::AtLeast(1.0)),
            "--condition-limit must be at least 1 (got NaN)"
        );
        assert_eq!(
            message("--grid", -1.0, Rule::Positive("step")),
            "--grid must be a finite step > 0 (got -1)"
        );
        assert_eq!(
            message("--huber", f64::INFINITY, Rule::Positive("threshold")),
            "--huber must be a finite threshold > 0 (got inf)"
        );
        assert_eq!(
            message("--anchor-bound", -1e-9, Rule::NonNegative("length")),
            "--anchor-bound must be a finite length >= 0 (got -1e-9)"
        );
        assert_eq!(
            check("--condition-limit", f64::INFINITY, Rule::AtLeast(1.0)).ok(),
            Some(f64::INFINITY)
        );
        assert_eq!(
            check("--anchor-radius", 0.0, Rule::NonNegative("radius")).ok(),
            Some(0.0)
        );
    }

    /// A value the library's builder refuses is said as `check` says it, with the flag.
    #[test]
    fn refused_options_name_the_flag() {
        let options = dscr::fk::FkOptions::for_robot(&dscr::robots::aras_cam());
        let message = |flag, built| option(flag, built).unwrap_err().to_string();
        assert_eq!(
            message("--condition-limit", options.with_condition_limit(0.5)),
            "--condition-limit must be at least 1 (got 0.5)"
        );
        assert_eq!(
            message("--tolerance", options.with_tolerance(-1.0)),
            "--tolerance must be a finite tolerance > 0 (got -1)"
        );
        assert_eq!(
            message("--anchor-radius", options.with_anchor_radius(1e10)),
            "anchor_radius = 1e10 m is too large: dscr computes with coordinates and lengths up to 1e9 m"
        );
    }
}
