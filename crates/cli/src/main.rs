//! `overturn`: when and how a tractor overturns, from one tractor file.
//!
//! This binary is glue: it parses the command line, reads the input files,
//! calls the library and hands the result to the report layer. Exit codes:
//! 0 success (an overturn is a result), 2 invalid input or numerical failure,
//! 1 when an output file cannot be written.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod backward;
mod ballast;
mod check;
mod cog;
mod drive;
mod flags;
mod handling;
mod impact;
mod input;
mod output;
mod report;
mod scale;
mod statics;
mod study;
mod tilt;
mod turn;

/// Predict when and how agricultural and forestry tractors overturn.
///
/// Every analysis reads one tractor file (schema `overturn.tractor.v1`) or a
/// configuration file (`overturn.configuration.v1`: a tractor file and the
/// implements, ballast and loads it carries; `--position LOAD=POS`).
/// Angles are in degrees, lengths in metres, speeds in m/s unless an option
/// says otherwise.
#[derive(Debug, Parser)]
#[command(name = "overturn", version, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Validate a tractor file and print its derived properties.
    Check(check::Args),
    /// Centre of gravity from weighings, with its uncertainty.
    Cog(cog::Args),
    /// Static lateral and longitudinal stability, classical and general methods.
    Static(statics::Args),
    /// Lateral overturn in a steady turn: critical acceleration and speed.
    Turn(turn::Args),
    /// Backward rollover: critical pitch rate; front-axle unloading.
    Backward(backward::Args),
    /// Ballast and axle loads of a configuration: the 20 %/45 % rules, limits, stability against the bare tractor.
    Ballast(ballast::Args),
    /// Scale models: miniature mass properties, ballast, expected and measured results.
    Scale(scale::Args),
    /// Dynamic tilt-table test: lift-off, axle stop and overturn angles per side.
    Tilt(tilt::Args),
    /// Driving test on a plane: path, turning radius, contact forces.
    Drive(drive::Args),
    /// Planar handling: manoeuvres with traction, braking and steering; the overturn margin in time.
    Handling(handling::Args),
    /// Roll-plane overturn and impact: ROPS energy, half-rolls, contact forces (bank falls, rolls down slopes).
    Impact(Box<impact::Args>),
    /// One report of every analysis of a tractor: HTML page, JSON document, CSV and SVG files.
    Report(Box<report::Args>),
    /// Studies: sweeps, Monte Carlo and sensitivities of any analysis, resumable and shardable.
    Study(Box<study::Args>),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match &cli.command {
        Command::Check(a) => check::run(a),
        Command::Cog(a) => cog::run(a),
        Command::Static(a) => statics::run(a),
        Command::Turn(a) => turn::run(a),
        Command::Backward(a) => backward::run(a),
        Command::Ballast(a) => ballast::run(a),
        Command::Scale(a) => scale::run(a),
        Command::Tilt(a) => tilt::run(a),
        Command::Drive(a) => drive::run(a),
        Command::Handling(a) => handling::run(a),
        Command::Impact(a) => impact::run(a),
        Command::Report(a) => report::run(a),
        Command::Study(a) => study::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(output::exit_code(&e))
        }
    }
}
