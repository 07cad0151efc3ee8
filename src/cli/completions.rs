//! `rov-oc completions SHELL`: a completion script for the shell, generated from the command
//! line's definition by `clap_complete`.

use super::output::out;
use super::CliResult;
use clap::CommandFactory;

/// Arguments of `rov-oc completions`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc completions bash > ~/.local/share/bash-completion/completions/rov-oc
  rov-oc completions zsh > ~/.zfunc/_rov-oc
  rov-oc completions fish > ~/.config/fish/completions/rov-oc.fish")]
pub struct Args {
    /// The shell.
    #[arg(value_enum)]
    pub shell: clap_complete::Shell,
}

/// Run `rov-oc completions`.
pub fn run(a: Args) -> CliResult {
    let mut cmd = super::Cli::command();
    let mut script = Vec::new();
    clap_complete::generate(a.shell, &mut cmd, "rov-oc", &mut script);
    out!("{}", String::from_utf8_lossy(&script))?;
    Ok(())
}
