//! The command line: one file per subcommand, the shared helpers in `common.rs`.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod avoid_batch;
mod batch_missions;
mod bound;
mod build_db;
mod common;
mod compare;
mod completions;
mod db;
mod export;
mod guide;
mod import;
pub(crate) mod output;
mod params;
mod plan_args;
mod solve;

/// rov-oc: energy-optimal guidance for the DST-R-100-4 mini ROV (or a vehicle of your own).
#[derive(Debug, Parser)]
#[command(
    name = "rov-oc",
    version,
    about,
    long_about = None,
    after_help = "Examples:
  rov-oc guide mission.toml --method oc --plot run.svg     fly a scenario with optimal-control guidance
  rov-oc guide survey.plan                                  fly a QGroundControl mission directly
  rov-oc import survey.plan --out survey.toml               turn it into a scenario file to edit
  rov-oc export mission.toml --out mission.plan             a scenario as a mission for ArduSub
  rov-oc compare mission.toml --json                        LOS against OC on the same scenario
  rov-oc solve --from 0,0,0,0 --to 20,40,0.8,60             one energy-optimal manoeuvre
  rov-oc params > my_rov.toml                               start a parameter file of your own vehicle
  rov-oc completions bash > /etc/bash_completion.d/rov-oc   shell completions

Every --json document carries schema_version; keys carry their unit (time_s, energy_j, psi_deg).
Documentation: https://docs.rs/rov-oc"
)]
pub struct Cli {
    /// The subcommand.
    #[command(subcommand)]
    pub command: Command,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print the vehicle parameter set (TOML, or JSON with --json); both forms read back.
    Params(params::Args),
    /// Fly a scenario (or a QGroundControl / UUV Simulator mission) and report the run.
    Guide(guide::Args),
    /// Fly a scenario with several guidance methods (LOS and OC by default) and compare how they end, time and energy.
    Compare(compare::Args),
    /// Solve one energy-optimal control problem (GA, then the SCP stage) and print Table 5.1's form.
    Solve(solve::Args),
    /// Solve every case of a grid in parallel and write the database (Sec 5.3.2).
    BuildDb(build_db::Args),
    /// The mission's minimum energy through its circles of acceptance, and each method against it.
    Bound(bound::Args),
    /// Inspect, verify and merge database files.
    Db(db::Args),
    /// Fly LOS with obstacle avoidance (Algorithm 3) through seeded random obstacle fields.
    ObstaclesBatch(avoid_batch::Args),
    /// Fly seeded random missions with each guidance method and tally how they end.
    BatchMissions(batch_missions::Args),
    /// Read a QGroundControl (.plan, QGC WPL) or UUV Simulator (YAML) mission as a scenario.
    Import(import::Args),
    /// Write a scenario, as planned or as flown, as a mission that ArduSub flies (.plan, QGC WPL).
    Export(export::Args),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions(completions::Args),
}

/// The command line, parsed. Every subcommand (and every subcommand of those) takes negative
/// numbers as option values: `--kappa -1` is the value -1 of `--kappa`, refused by its own
/// check with the option named, not "unexpected argument '-1'".
fn parse() -> Cli {
    use clap::{CommandFactory, FromArgMatches};
    fn negatives(c: clap::Command) -> clap::Command {
        c.allow_negative_numbers(true).mut_subcommands(negatives)
    }
    let matches = negatives(Cli::command()).get_matches();
    Cli::from_arg_matches(&matches).unwrap_or_else(|e| e.exit())
}

/// Parse the command line and run; errors are printed to stderr and give exit code 1.
pub fn run() -> ExitCode {
    let cli = parse();
    let result = match cli.command {
        Command::Params(a) => params::run(a),
        Command::Guide(a) => guide::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Solve(a) => solve::run(a),
        Command::BuildDb(a) => build_db::run(a),
        Command::Db(a) => db::run(a),
        Command::Bound(a) => bound::run(a),
        Command::ObstaclesBatch(a) => avoid_batch::run(a),
        Command::BatchMissions(a) => batch_missions::run(a),
        Command::Import(a) => import::run(a),
        Command::Export(a) => export::run(a),
        Command::Completions(a) => completions::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // A closed stdout (`| head`): nothing more to say, and nobody to say it to.
        Err(e) if output::is_broken_pipe(e.as_ref()) => ExitCode::from(output::BROKEN_PIPE_EXIT),
        Err(e) => {
            use std::io::Write;
            // Not eprintln!: it panics when stderr is closed too.
            let _ = writeln!(std::io::stderr(), "error: {e}");
            ExitCode::FAILURE
        }
    }
}

/// The error type of the command line: any module's error, as a message.
pub type CliResult = Result<(), Box<dyn std::error::Error>>;
