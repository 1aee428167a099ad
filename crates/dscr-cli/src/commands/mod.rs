//! One function per subcommand; each turns validated arguments into library calls.

mod bench;
mod calibrate;
mod fk;
mod geometric_plot;
mod ik;
pub mod sensitivity;
mod simulate;
mod track;
mod workspace;

use anyhow::Result;

use crate::Outcome;
use crate::args::{Args, Command};
use crate::robot_io;

/// Runs the command `args` names.
pub fn run(args: Args) -> Result<Outcome> {
    let robot = robot_io::load(args.robot.as_deref())?;
    match args.command {
        Command::Robot => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            out.write_all(robot.to_toml_string().as_bytes())?;
            out.flush()?;
            Ok(Outcome::Success)
        }
        Command::Ik { tensions, io } => ik::run(&robot, &io, tensions),
        Command::Fk { fk, io } => fk::run(&robot, &fk::Settings::new(&robot, &fk)?, &io),
        Command::Track { fk, format, io } => {
            track::run(&robot, &fk::Settings::new(&robot, &fk)?, format, &io)
        }
        Command::Simulate {
            anchor_error,
            path,
            grid,
            points,
            length_noise,
            length_offset,
            home,
            pulley_radius,
            seed,
            trials,
            out,
            json,
        } => {
            let settings = simulate::Settings {
                anchor_error: simulate::parse_anchor_error(&anchor_error)?,
                path,
                grid,
                points,
                length_noise,
                length_offset,
                home: simulate::parse_home(home.as_deref())?,
                pulley_radius,
                seed,
                trials,
                out,
                json,
            };
            simulate::run(&robot, &settings)
        }
        Command::Calibrate {
            input,
            estimate_offsets,
            estimate,
            length_noise,
            huber,
            plan,
            marks,
            output,
            json,
        } => {
            let settings =
                calibrate::Settings::new(estimate_offsets, &estimate, length_noise, huber, json);
            match (plan, input) {
                (Some(count), _) => {
                    calibrate::plan(&robot, count, marks, &settings, output.as_deref())
                }
                (None, Some(log)) => calibrate::run(&robot, &log, &settings, output.as_deref()),
                (None, None) => anyhow::bail!("calibrate needs --input LOG.csv or --plan K"),
            }
        }
        Command::GeometricPlot {
            lengths,
            truth,
            anchor_radius,
            out,
        } => geometric_plot::run(&robot, &lengths, truth.as_deref(), anchor_radius, &out),
        Command::Sensitivity {
            params,
            norm,
            anchor_bound,
            length_bound,
            pulley_radius_bound,
            map,
            heights,
            step,
            out,
            io,
        } => {
            let bounds =
                sensitivity::Bounds::new(anchor_bound.zip(length_bound), pulley_radius_bound)?;
            let settings = sensitivity::Settings::new(&params, &norm, bounds, map)?;
            match out {
                Some(dir) if map => sensitivity::run_map(&robot, &settings, &heights, step, &dir),
                _ => sensitivity::run_points(&robot, &settings, &io),
            }
        }
        Command::Workspace {
            step,
            map,
            heights,
            out,
            output,
        } => workspace::run(
            &robot,
            &workspace::Settings {
                step,
                heights,
                map: map.then_some(out).flatten(),
                output,
            },
        ),
        Command::Bench {
            json,
            poses,
            seconds,
        } => bench::run(&robot, json, poses, seconds),
    }
}

/// A progress bar on stderr counting `unit`, drawn only when stderr is a terminal.
fn progress_bar(total: u64, unit: &str) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let bar = indicatif::ProgressBar::new(total);
    let template = format!("{{msg:>10}} [{{bar:40}}] {{pos}}/{{len}} {unit} ({{eta}} left)");
    if let Ok(style) = indicatif::ProgressStyle::with_template(&template) {
        bar.set_style(style.progress_chars("=> "));
    }
    bar
}

/// The names `l1..ln` of the cable-length columns.
fn length_columns(cable_count: usize) -> Vec<String> {
    crate::readings::Kind::Lengths.names(cable_count)
}
