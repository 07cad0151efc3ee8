//! `rov-oc params [--file F] [--json]`: print the active vehicle parameter set, in either form
//! that `--file` (and `--params` of the other commands, and a scenario's `[vehicle] file`)
//! reads back.

use super::common::print_json;
use super::output::out;
use super::CliResult;
use rov_oc::vehicle::VehicleParams;
use std::path::PathBuf;

/// Arguments of `rov-oc params`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc params > my_rov.toml                  the DST-R-100-4 as a file to edit
  rov-oc params --file my_rov.toml             check an edited file
  rov-oc params --file my_rov.toml --json > my_rov.json
  rov-oc guide mission.toml --params my_rov.json

Units are SI (kg, m, s, N); damping and added mass are SNAME derivatives (negative numbers);
[[thrusters.unit]] lists the thrusters (position and direction in body axes, or an allocation
column; limits; time constant; power law); thrusters.xi is the power coefficient of
P = xi |T|^1.5 (W/N^1.5) of every unit that gives no power law.")]
pub struct Args {
    /// A parameter file (TOML or JSON, as this command prints it) to load and validate instead
    /// of the DST-R-100-4 preset.
    #[arg(long, value_name = "FILE")]
    pub file: Option<PathBuf>,
    /// Print JSON instead of TOML.
    #[arg(long)]
    pub json: bool,
    /// Start from the preset with the buoyancy as printed in the thesis (Eq 2.38).
    #[arg(long, conflicts_with = "file")]
    pub as_printed: bool,
}

/// Run `rov-oc params`.
pub fn run(a: Args) -> CliResult {
    let p = match (&a.file, a.as_printed) {
        (Some(f), _) => VehicleParams::from_file(f)?,
        (None, true) => VehicleParams::dst_r100_4_as_printed(),
        (None, false) => VehicleParams::dst_r100_4(),
    };
    if a.json {
        return print_json(&p);
    }
    out!("{}", p.to_toml())?;
    Ok(())
}
