//! Where the command line writes, and how it behaves when it cannot.
//!
//! * **Output flags** (`--out`, `--plot`, `--entries`, ...) are checked by [`Output::new`]
//!   when the command starts, before any heavy work: `-` means stdout; any other path must
//!   name a regular file or nothing yet, in an existing folder the command can create files in
//!   (tested by creating and removing a probe file there). A file is written atomically
//!   ([`rov_oc::atomic::write_atomic`]).
//! * **The summary** (the text or JSON a command prints) goes to stdout through [`outln!`] and
//!   [`out!`]; when an output flag takes stdout (`--out -`), the summary moves to stderr
//!   ([`claim_stdout`]), so the file on stdout stays clean. At most one output may be `-`.
//! * **A closed stdout** (`rov-oc guide ... | head -1`) is not an error of the command: every
//!   write returns the `BrokenPipe` error instead of panicking, and [`super::run`] ends the
//!   process quietly with [`BROKEN_PIPE_EXIT`], the status a shell reports for a tool ended by
//!   `SIGPIPE` (128 + 13).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};

/// Exit status after a write to a closed stdout: 128 + SIGPIPE (13).
pub const BROKEN_PIPE_EXIT: u8 = 141;

/// Whether the summary goes to stderr because an output took stdout.
static SUMMARY_TO_STDERR: AtomicBool = AtomicBool::new(false);

/// Where one output goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// Standard output (`-`).
    Stdout,
    /// A file, written atomically.
    File(PathBuf),
}

/// One output flag, checked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Output {
    /// The flag, for messages (`--plot`).
    pub flag: &'static str,
    /// Where it goes.
    pub target: Target,
}

impl Output {
    /// Check `flag PATH` (module docs); the error names the flag, the path and what to do.
    pub fn new(flag: &'static str, path: &Path) -> Result<Self, String> {
        if path.as_os_str() == "-" {
            return Ok(Self {
                flag,
                target: Target::Stdout,
            });
        }
        let shown = path.display();
        if let Ok(meta) = std::fs::metadata(path) {
            if !meta.is_file() {
                return Err(format!(
                    "{flag} {shown}: is {}; give a file path (or - for stdout)",
                    rov_oc::input::text::file_kind(meta.file_type())
                ));
            }
        }
        let name = path
            .file_name()
            .ok_or_else(|| format!("{flag} {shown}: not a file path"))?;
        let dir = match path.parent() {
            Some(d) if !d.as_os_str().is_empty() => d,
            _ => Path::new("."),
        };
        match std::fs::metadata(dir) {
            Ok(m) if m.is_dir() => {}
            Ok(_) => return Err(format!("{flag} {shown}: {} is not a folder", dir.display())),
            Err(_) => {
                return Err(format!(
                    "{flag} {shown}: the folder {} does not exist",
                    dir.display()
                ))
            }
        }
        let probe = dir.join(format!(
            ".{}.{}.probe",
            name.to_string_lossy(),
            std::process::id()
        ));
        std::fs::File::create(&probe)
            .map_err(|e| format!("{flag} {shown}: cannot write in {}: {e}", dir.display()))?;
        let _ = std::fs::remove_file(&probe);
        Ok(Self {
            flag,
            target: Target::File(path.to_path_buf()),
        })
    }

    /// [`Output::new`] for an optional flag.
    pub fn optional(flag: &'static str, path: Option<&PathBuf>) -> Result<Option<Self>, String> {
        path.map(|p| Self::new(flag, p)).transpose()
    }

    /// Whether it goes to stdout.
    pub fn is_stdout(&self) -> bool {
        self.target == Target::Stdout
    }

    /// Where it goes, for messages (`-` for stdout).
    pub fn name(&self) -> String {
        match &self.target {
            Target::Stdout => "-".into(),
            Target::File(p) => p.display().to_string(),
        }
    }

    /// Write `bytes` (`what` names them in errors, e.g. "CSV").
    pub fn write(&self, bytes: &[u8], what: &str) -> std::io::Result<()> {
        match &self.target {
            Target::Stdout => {
                let mut out = std::io::stdout().lock();
                out.write_all(bytes)?;
                out.flush()
            }
            Target::File(p) => rov_oc::atomic::write_atomic(p, bytes).map_err(|e| {
                std::io::Error::new(
                    e.kind(),
                    format!("{}: cannot write {what}: {e}", p.display()),
                )
            }),
        }
    }
}

/// Check that at most one of `outputs` is stdout; if one is, the summary goes to stderr from
/// now on. `json` names a flag that prints the summary as data (`--json`), which cannot move:
/// it and an output on stdout are refused together.
pub fn claim_stdout(outputs: &[Option<&Output>], json: Option<&str>) -> Result<(), String> {
    let on_stdout: Vec<&str> = outputs
        .iter()
        .flatten()
        .filter(|o| o.is_stdout())
        .map(|o| o.flag)
        .collect();
    match (on_stdout.as_slice(), json) {
        ([], _) => Ok(()),
        ([flag], Some(json)) => Err(format!(
            "{flag} - and {json} both write to stdout: give {flag} a file"
        )),
        ([_], None) => {
            SUMMARY_TO_STDERR.store(true, Ordering::Relaxed);
            Ok(())
        }
        ([a, b], _) => Err(format!(
            "{a} and {b} both write to stdout (-): at most one output can"
        )),
        (many, _) => Err(format!(
            "{} all write to stdout (-): at most one output can",
            many.join(", ")
        )),
    }
}

/// Write summary text: to stdout, or to stderr when an output took stdout ([`claim_stdout`]).
pub fn summary(args: std::fmt::Arguments<'_>) -> std::io::Result<()> {
    if SUMMARY_TO_STDERR.load(Ordering::Relaxed) {
        std::io::stderr().lock().write_fmt(args)
    } else {
        let mut out = std::io::stdout().lock();
        out.write_fmt(args)?;
        out.flush()
    }
}

/// Whether `e` (or an error it wraps) is a write to a closed pipe.
pub fn is_broken_pipe(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut cur = Some(e);
    while let Some(err) = cur {
        if let Some(io) = err.downcast_ref::<std::io::Error>() {
            if io.kind() == std::io::ErrorKind::BrokenPipe {
                return true;
            }
        }
        cur = err.source();
    }
    false
}

/// `print!` for the summary ([`summary`]): returns an `io::Result` instead of panicking.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::cli::output::summary(format_args!($($arg)*))
    };
}

/// `println!` for the summary ([`summary`]): returns an `io::Result` instead of panicking.
macro_rules! outln {
    () => {
        $crate::cli::output::summary(format_args!("\n"))
    };
    ($($arg:tt)*) => {
        $crate::cli::output::summary(format_args!("{}\n", format_args!($($arg)*)))
    };
}

pub(crate) use {out, outln};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outputs_are_checked_before_the_work() {
        let dir = tempfile::tempdir().unwrap();
        let ok = dir.path().join("a.csv");
        assert_eq!(
            Output::new("--out", &ok).unwrap().target,
            Target::File(ok.clone())
        );
        assert!(Output::new("--out", Path::new("-")).unwrap().is_stdout());
        let e = Output::new("--plot", &dir.path().join("no/such/dir/a.svg")).unwrap_err();
        assert!(
            e.starts_with("--plot ") && e.contains("does not exist"),
            "{e}"
        );
        let e = Output::new("--out", dir.path()).unwrap_err();
        assert!(e.contains("is a directory"), "{e}");
        // The probe leaves nothing behind.
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
        let (a, b) = (
            Output::new("--out", Path::new("-")).unwrap(),
            Output::new("--plot", Path::new("-")).unwrap(),
        );
        assert!(claim_stdout(&[Some(&a), Some(&b)], None).is_err());
        assert!(claim_stdout(&[Some(&a)], Some("--json")).is_err());
    }

    #[test]
    fn broken_pipes_are_recognised_through_wrapping() {
        let e: Box<dyn std::error::Error> =
            Box::new(std::io::Error::from(std::io::ErrorKind::BrokenPipe));
        assert!(is_broken_pipe(e.as_ref()));
        let other: Box<dyn std::error::Error> = "no".into();
        assert!(!is_broken_pipe(other.as_ref()));
    }
}
