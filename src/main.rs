//! The `rov-oc` command line: one module per subcommand in [`cli`], parsed with clap. The
//! commands live in the binary only, so the `rov_oc` library builds without clap and
//! indicatif (cargo feature `cli`, on by default).

use std::process::ExitCode;

mod cli;

fn main() -> ExitCode {
    cli::run()
}
