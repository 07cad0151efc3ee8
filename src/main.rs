//! The `rov-oc` command line: parse with clap, hand over to [`rov_oc::cli::run`].
use std::process::ExitCode;

fn main() -> ExitCode {
    rov_oc::cli::run()
}
