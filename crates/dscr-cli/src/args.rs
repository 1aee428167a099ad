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
                  input file or robot file)."
)]
pub struct Args {
    /// Robot file (TOML; see the README or `dscr robot` for the format). May stand before or
    /// after the subcommand.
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
    /// Output CSV (default: standard output).
    #[arg(long, short, value_name = "FILE")]
    pub output: Option<PathBuf>,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the robot in use as a robot file (TOML); reading it back gives the same robot.
    Robot,

    /// Inverse kinematics: CSV with columns x,y,z (m) -> adds l1..ln, the cable-length
    /// readings (m, each cable's length_offset included).
    ///
    /// Other columns are carried through unchanged; a row that cannot be computed gets empty
    /// lengths and an `error` column saying why, and the exit status is 1.
    Ik {
        #[command(flatten)]
        io: Io,
    },

    /// Forward kinematics: CSV with columns l1..ln (m, as the encoders read) -> adds x,y,z (m)
    /// and diagnostics.
    ///
    /// Added columns: x, y, z; residual_rms and residual_max, the cable-length residuals at the
    /// estimate (m); condition, the condition number of the cable directions (large near the
    /// anchor plane); iterations and converged (iterative methods); warning (codes joined by
    /// `;`: near-singular, inconsistent-lengths, outside-workspace, not-converged,
    /// ambiguous-mirror); error. Other columns are carried through unchanged. A row that cannot
    /// be solved gets empty numbers and an `error`, and the exit status is 1.
    Fk {
        /// Forward-kinematics method.
        #[arg(long, short, default_value = "nonlinear", value_parser = method_names())]
        method: String,
        /// Anchor-uncertainty radius R (m) for the consistency check (default: the robot's
        /// uncertainty.anchor_radius, or 0).
        #[arg(long, value_name = "M")]
        anchor_radius: Option<f64>,
        /// Tolerance on the readings beyond R (m) (default: the robot's
        /// uncertainty.length_tolerance, or 0.01).
        #[arg(long, value_name = "M")]
        length_tolerance: Option<f64>,
        /// Condition number above which a solution is flagged near-singular.
        #[arg(long, value_name = "C", default_value_t = dscr::fk::DEFAULT_CONDITION_LIMIT)]
        condition_limit: f64,
        #[command(flatten)]
        io: Io,
    },

    /// Measure the speed of ik and of each fk method on this machine, over random poses in the
    /// robot's workspace.
    Bench {
        /// One JSON object per line: task, method, n, ns_per_solve, solves, failures,
        /// max_error_m, robot.
        #[arg(long)]
        json: bool,
        /// Number of distinct random poses (seeded, the same on every run).
        #[arg(long, default_value_t = 10_000, value_name = "N")]
        poses: usize,
        /// Minimum measuring time per task (s).
        #[arg(long, default_value_t = 0.5, value_name = "S")]
        seconds: f64,
    },
}

fn method_names() -> clap::builder::PossibleValuesParser {
    clap::builder::PossibleValuesParser::new(dscr::fk::Method::ALL.map(|m| m.name()))
}
