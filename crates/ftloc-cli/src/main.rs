//! `ftloc`: locate contacts on a robot tool from six-axis force/torque data.
//!
//! Thin: raw arguments → validated configuration → library call → output.
//! Exit status: 0 on success, 2 on bad input or usage (one line on stderr
//! naming the place and the fix), 1 when a run fails for another reason
//! (a device that stops answering, an output that cannot be written).

// The doc comments of the clap argument structs are the `--help` text, written
// for a terminal (`HOST[:PORT]`, `<cfgcpf>`), not rustdoc markup.
#![allow(rustdoc::broken_intra_doc_links, rustdoc::invalid_html_tags)]

use std::process::ExitCode;

use clap::{Parser, Subcommand};
use ftloc_cli::{cmd, exit};

/// Locate contacts on a robot's end-effector from six-axis force/torque data.
#[derive(Debug, Parser)]
#[command(name = "ftloc", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Find the contact events in a wrench log (CSV or ROS 2 bag) and locate each one.
    Locate(cmd::locate::LocateArgs),
    /// Identify the payload (mass, centre of mass, biases) from a log of static poses.
    Calibrate(cmd::calibrate::CalibrateArgs),
    /// Write a simulated wrench log and its truth.
    Simulate(cmd::simulate::SimulateArgs),
    /// Reproduce the source's experiments in simulation and write a report.
    Experiment(cmd::experiment::ExperimentArgs),
    /// Run the main job on built-in defaults (the paper experiment, quick).
    Demo(cmd::demo::DemoArgs),
    /// Stream from an ATI Net F/T (RDT over UDP) and report contacts live.
    Live(cmd::live::LiveArgs),
    /// Emulate an ATI Net F/T on 127.0.0.1 from a scenario or a CSV.
    SimSensor(cmd::sim_sensor::SimSensorArgs),
    /// Convert a ROS 2 bag's wrenches to the CSV wrench log.
    Convert(cmd::convert::ConvertArgs),
    /// Join a running ROS 2 system over DDS: subscribe to a WrenchStamped topic, publish contacts.
    Ros2(cmd::ros2::Ros2Args),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => return usage_error(err),
    };
    let result = match cli.command {
        Command::Locate(a) => cmd::locate::run(a),
        Command::Calibrate(a) => cmd::calibrate::run(a),
        Command::Simulate(a) => cmd::simulate::run(a),
        Command::Experiment(a) => cmd::experiment::run(a),
        Command::Demo(a) => cmd::demo::run(a),
        Command::Live(a) => cmd::live::run(a),
        Command::SimSensor(a) => cmd::sim_sensor::run(a),
        Command::Convert(a) => cmd::convert::run(a),
        Command::Ros2(a) => cmd::ros2::run(a),
    };
    exit::report(result)
}

/// Help and version go to stdout with status 0; a usage error is one line on
/// stderr (clap's first line plus where to look) with status 2.
fn usage_error(err: clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    match err.kind() {
        ErrorKind::DisplayHelp | ErrorKind::DisplayVersion => {
            // Printing help can only fail on a closed stdout; nothing to add then.
            let _ = err.print();
            ExitCode::SUCCESS
        }
        ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            eprintln!(
                "ftloc: error: a command is needed (locate, calibrate, simulate, experiment, demo, live, sim-sensor, \
                 convert, ros2); see `ftloc --help`"
            );
            ExitCode::from(2)
        }
        _ => {
            eprintln!("ftloc: error: {}", exit::usage_message(&err));
            ExitCode::from(2)
        }
    }
}
