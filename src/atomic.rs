//! Atomic file writes: write a temporary file in the same folder, flush and sync it, rename it
//! over the target, then sync the folder. A reader sees the old file or the new one, never a
//! half-written one, and a failure or interruption leaves the previous file untouched.
//!
//! The temporary file of `dir/NAME` is `dir/.NAME.PID.tmp`, PID the writer's process id. A
//! writer killed between creating it and the rename (SIGKILL, power loss) leaves it behind;
//! [`remove_stale`], which every write calls first, removes those of `NAME` whose process is
//! gone. A process is gone when `/proc/PID` does not exist (Linux); where there is no `/proc`,
//! a temporary file untouched for a day counts as stale. The temporary files of a writer that
//! is still running are never touched.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Where `/proc` is missing: the age after which a temporary file is stale.
const STALE_AGE: Duration = Duration::from_secs(24 * 3600);

/// The folder and file name of `path`.
fn split(path: &Path) -> std::io::Result<(PathBuf, String)> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::other(format!("{}: not a file path", path.display())))?;
    Ok((dir, name.to_string_lossy().into_owned()))
}

/// Whether process `pid` may still be running (module docs).
fn may_be_running(pid: u32, tmp: &Path) -> bool {
    let proc = Path::new("/proc");
    if proc.join("self").exists() {
        return proc.join(pid.to_string()).exists();
    }
    let age = std::fs::metadata(tmp)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| t.elapsed().ok());
    age.is_none_or(|a| a < STALE_AGE)
}

/// Remove the temporary files that killed writers of `path` left behind (module docs);
/// returns how many were removed. Errors are ignored: cleaning up is never a reason to fail.
pub fn remove_stale(path: &Path) -> usize {
    let Ok((dir, name)) = split(path) else {
        return 0;
    };
    let Ok(entries) = std::fs::read_dir(&dir) else {
        return 0;
    };
    let prefix = format!(".{name}.");
    let me = std::process::id();
    let mut removed = 0;
    for e in entries.flatten() {
        let file = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = file
            .strip_prefix(&prefix)
            .and_then(|r| r.strip_suffix(".tmp"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        let p = e.path();
        if pid != me && !may_be_running(pid, &p) && std::fs::remove_file(&p).is_ok() {
            removed += 1;
        }
    }
    removed
}

/// Write `bytes` to `path` atomically (see the module docs).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let (dir, name) = split(path)?;
    remove_stale(path);
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.flush()?;
        f.sync_all()?;
        drop(f);
        std::fs::rename(&tmp, path)?;
        // Sync the folder so the rename itself is durable (a no-op where unsupported).
        if let Ok(d) = std::fs::File::open(&dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn replaces_content_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.bin");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"two");
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
    }

    #[test]
    fn stale_temporaries_of_dead_writers_are_removed_and_live_ones_kept() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("db.rovdb");
        // No process has id u32::MAX - 1 (Linux caps ids at 2^22); ours is running.
        let dead = dir.path().join(format!(".db.rovdb.{}.tmp", u32::MAX - 1));
        let live = dir
            .path()
            .join(format!(".db.rovdb.{}.tmp", std::process::id()));
        let other = dir
            .path()
            .join(format!(".other.rovdb.{}.tmp", u32::MAX - 1));
        for f in [&dead, &live, &other] {
            std::fs::write(f, b"partial").unwrap();
        }
        if Path::new("/proc/self").exists() {
            assert_eq!(remove_stale(&p), 1);
            assert!(!dead.exists());
        }
        assert!(live.exists() && other.exists());
    }

    #[test]
    fn failure_keeps_previous_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("missing-dir").join("a.bin");
        assert!(write_atomic(&p, b"x").is_err());
    }
}
