//! The command line under pipes and bad paths, through the binary: a closed stdout ends the
//! command quietly (status 141, no panic message), input that would exhaust memory or block is
//! refused at once with an error naming the file and the field, and flags are checked before
//! any work.

mod common;

use common::{bin, scenario_path};
use std::io::Read;
use std::process::{Child, Output, Stdio};
use std::time::{Duration, Instant};

/// The exit status of a command ended by a closed stdout (128 + SIGPIPE).
const BROKEN_PIPE: i32 = 141;

fn scenario(name: &str) -> String {
    scenario_path(name).display().to_string()
}

/// `child`'s output, or a failure if it has not ended within `limit` (it is then killed): a
/// read that blocks must not hang the test suite.
fn wait_within(mut child: Child, limit: Duration) -> Output {
    let start = Instant::now();
    while child.try_wait().unwrap().is_none() {
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!("still running after {limit:?}: blocked");
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// No panic and no raw I/O error on stderr.
fn assert_quiet(o: &Output, what: &str) {
    let e = stderr(o);
    assert!(
        !e.contains("panicked") && !e.contains("Broken pipe") && !e.contains("failed printing"),
        "{what}: {e}"
    );
}

/// Run `args` with stdout closed once `keep` bytes were read from it.
fn closed_after(args: &[&str], keep: usize) -> Output {
    let mut child = bin()
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut out = child.stdout.take().unwrap();
    let mut got = vec![0; keep];
    if keep > 0 {
        out.read_exact(&mut got).unwrap();
    }
    drop(out);
    wait_within(child, Duration::from_secs(300))
}

#[test]
fn guide_oc_piped_into_head_ends_without_a_panic() {
    // What a user types: `rov-oc guide scenarios/fig5_20_map1.toml --method oc | head -1`.
    let exe = env!("CARGO_BIN_EXE_rov-oc");
    let line = format!(
        "'{exe}' guide '{}' --method oc | head -1",
        scenario("fig5_20_map1.toml")
    );
    let o = std::process::Command::new("sh")
        .args(["-c", &line])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(String::from_utf8_lossy(&o.stdout).lines().count(), 1);
    assert_quiet(&o, "guide --method oc | head -1");
}

#[test]
fn a_stdout_closed_before_the_summary_gives_status_141() {
    let args = ["guide", &scenario("fig5_4_yaw_final_values.toml")];
    let o = closed_after(&args, 0);
    assert_eq!(o.status.code(), Some(BROKEN_PIPE), "{}", stderr(&o));
    assert_quiet(&o, "guide into a closed pipe");
}

#[test]
fn a_stdout_closed_in_the_middle_of_a_long_output_gives_status_141() {
    // The CSV of a 130 s run (1300 rows) and the JSON of a database entry (its trajectory) are
    // far longer than a pipe's buffer: a write after the close fails mid-stream.
    let csv = [
        "guide",
        &scenario("fig5_4_yaw_final_values.toml"),
        "--out",
        "-",
    ];
    let json = ["db", "show", "--case", "d=40,psi=90,ui=0,uf=0", "--json"];
    for (args, keep) in [(&csv[..], 20), (&json[..], 10)] {
        let o = closed_after(args, keep);
        assert_eq!(
            o.status.code(),
            Some(BROKEN_PIPE),
            "{args:?}: {}",
            stderr(&o)
        );
        assert_quiet(&o, &args.join(" "));
    }
}

#[test]
fn a_scenario_that_would_record_too_many_samples_is_refused_at_once() {
    // t_max = 1e6 s at dt = record_dt = 1e-4 s would be 1e10 samples (it once tried to
    // allocate 5.6 GB and aborted): a clean error naming the file and the field.
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/malformed/scenario/sim_extreme_records.toml"
    );
    let child = bin()
        .args(["guide", file])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let o = wait_within(child, Duration::from_secs(60));
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("sim_extreme_records.toml:6:") && e.contains("`sim.record_dt`"),
        "{e}"
    );
    assert!(o.stdout.is_empty());
}

#[cfg(unix)]
#[test]
fn a_named_pipe_or_a_device_is_refused_without_blocking() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("db.fifo");
    let made = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(made.success());
    let fifo = fifo.display().to_string();
    let fig = scenario("fig5_20_map1.toml");
    let cases: [(&[&str], &str); 5] = [
        (&["db", "verify", &fifo], "named pipe"),
        (&["db", "info", &fifo], "named pipe"),
        (
            &["guide", &fig, "--method", "oc", "--db", &fifo],
            "named pipe",
        ),
        (&["guide", &fifo], "named pipe"),
        (&["db", "verify", "/dev/zero"], "/dev/zero"),
    ];
    for (args, expect) in cases {
        let child = bin()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let o = wait_within(child, Duration::from_secs(60));
        assert_eq!(o.status.code(), Some(1), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
    }
}

#[test]
fn output_paths_and_flags_are_checked_before_the_run() {
    let fig = scenario("fig5_4_yaw_final_values.toml");
    let cases: [(&[&str], &str); 4] = [
        // An unwritable --plot: refused before the run, not after it.
        (
            &["guide", &fig, "--plot", "/nonexistent-dir/fig.svg"],
            "/nonexistent-dir",
        ),
        // Flags of the other method.
        (
            &["guide", &fig, "--method", "los", "--db", "x.rovdb"],
            "--db",
        ),
        (
            &["guide", &fig, "--method", "los", "--kappa", "2.0"],
            "--kappa",
        ),
        // A negative value after a space reaches its option's check.
        (
            &["guide", &fig, "--method", "oc", "--kappa", "-1"],
            "--kappa",
        ),
    ];
    for (args, expect) in cases {
        let child = bin()
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let start = Instant::now();
        let o = wait_within(child, Duration::from_secs(60));
        assert!(!o.status.success(), "{args:?} accepted");
        assert!(stderr(&o).contains(expect), "{args:?}: {}", stderr(&o));
        assert!(o.stdout.is_empty(), "{args:?}: the run went ahead");
        // Refused from the arguments: no mission flown first (generous bound for a
        // loaded machine; the mission itself takes seconds).
        assert!(start.elapsed() < Duration::from_secs(30), "{args:?}");
    }
}
