//! `rov-oc params [--file F] [--json]`: print the active vehicle parameter set.

use super::output::{out, outln};
use super::CliResult;
use rov_oc::vehicle::VehicleParams;
use std::path::PathBuf;

/// Arguments of `rov-oc params`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// A parameter file (TOML) to load and validate instead of the DST-R-100-4 preset.
    #[arg(long)]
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
        (Some(f), _) => VehicleParams::from_toml_file(f)?,
        (None, true) => VehicleParams::dst_r100_4_as_printed(),
        (None, false) => VehicleParams::dst_r100_4(),
    };
    if a.json {
        outln!("{}", serde_json::to_string_pretty(&p)?)?;
    } else {
        out!("{}", p.to_toml())?;
    }
    Ok(())
}
