//! `rov-oc guide` end to end: each shipped scenario exits 0 and writes a CSV whose last row
//! matches the printed summary; a bad scenario exits non-zero naming the file and the field.

mod common;

use common::{bin, shipped_scenarios as scenarios};

fn num(v: &serde_json::Value, path: &[&str]) -> f64 {
    let mut x = v;
    for k in path {
        x = &x[*k];
    }
    x.as_f64().unwrap_or_else(|| panic!("{path:?} in {v}"))
}

#[test]
fn every_shipped_scenario_runs_and_its_csv_matches_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    for sc in scenarios() {
        let stem = sc.file_stem().unwrap().to_string_lossy().to_string();
        let csv = dir.path().join(format!("{stem}.csv"));
        let svg = dir.path().join(format!("{stem}.svg"));
        let out = bin()
            .arg("guide")
            .arg(&sc)
            .args(["--method", "los", "--json", "--csv"])
            .arg(&csv)
            .arg("--plot")
            .arg(&svg)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{stem}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let j: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(j["stop"]["reason"], "completed", "{stem}: {j}");
        let text = std::fs::read_to_string(&csv).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            format!(
                "{},{}",
                rov_oc::report::CSV_HEADER,
                rov_oc::report::CSV_TRACK_COLUMNS
            )
        );
        let last: Vec<&str> = text.lines().last().unwrap().split(',').collect();
        let f = |i: usize| last[i].parse::<f64>().unwrap();
        let close = |a: f64, b: f64, what: &str| {
            assert!(
                (a - b).abs() <= 1e-9 * (1.0 + b.abs()),
                "{stem} {what}: csv {a} vs summary {b}"
            )
        };
        close(f(0), num(&j, &["time_s"]), "time");
        close(f(18), num(&j, &["energy_j"]), "energy");
        close(f(1), j["position_m"][0].as_f64().unwrap(), "x");
        close(f(7), num(&j, &["final_u_mps", "reached"]), "u");
        close(f(9), num(&j, &["final_w_mps", "reached"]), "w");
        let psi = rov_oc::vehicle::kinematics::wrap_pi(f(6).to_radians()).to_degrees();
        close(psi, num(&j, &["final_psi_deg", "reached"]), "psi");
        assert_eq!(
            last[19], "",
            "{stem}: the last row is after the last waypoint"
        );
        let plot = std::fs::read_to_string(&svg).unwrap();
        assert!(
            plot.starts_with("<svg") && plot.contains("<polyline"),
            "{stem}"
        );
        assert!(
            plot.matches("<circle").count() >= 2,
            "{stem}: acceptance circles"
        );
    }
}

#[test]
fn text_summary_names_stop_reason_energy_and_final_values() {
    let sc = scenarios()
        .into_iter()
        .find(|p| p.to_string_lossy().contains("fig5_4"))
        .unwrap();
    let out = bin().arg("guide").arg(&sc).output().unwrap();
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    for word in [
        "stopped    completed",
        "waypoints  4 reached, 0 missed",
        "energy",
        "final u",
        "(requested 0.200)",
        "(requested -160.000)",
    ] {
        assert!(s.contains(word), "missing {word:?} in\n{s}");
    }
}

#[test]
fn a_bad_scenario_exits_non_zero_naming_file_and_field() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.toml");
    std::fs::write(
        &p,
        "[route]\nwaypoints = [[10.0, 0.0]]\nacceptance_radius = -2.0\n",
    )
    .unwrap();
    let out = bin().arg("guide").arg(&p).output().unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("bad.toml") && e.contains("route.acceptance_radius"),
        "{e}"
    );
    std::fs::write(
        &p,
        "[route]\nwaypoints = [[10.0, 0.0]]\ncruise_speed = \"fast\"\n",
    )
    .unwrap();
    let out = bin().arg("guide").arg(&p).output().unwrap();
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(
        e.contains("bad.toml:3:") && e.contains("route.cruise_speed"),
        "{e}"
    );
    let out = bin().args(["guide", "/nonexistent.toml"]).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("/nonexistent.toml"));
}

#[test]
fn an_unknown_method_is_rejected() {
    let sc = &scenarios()[0];
    let out = bin()
        .arg("guide")
        .arg(sc)
        .args(["--method", "magic"])
        .output()
        .unwrap();
    assert!(!out.status.success());
}

/// The subcommands listed under `Commands:` in `help` (without `help` itself).
fn subcommands(help: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| !l.starts_with("Commands:"))
        .skip(1)
        .take_while(|l| !l.trim().is_empty())
        .filter_map(|l| l.split_whitespace().next().map(str::to_string))
        .filter(|c| c != "help")
        .collect()
}

#[test]
fn every_subcommand_help_shows_examples_and_no_repository_paths() {
    let help = |args: &[String]| {
        let out = bin().args(args).arg("--help").output().unwrap();
        assert!(out.status.success(), "{args:?}");
        String::from_utf8(out.stdout).unwrap()
    };
    let mut todo: Vec<Vec<String>> = vec![Vec::new()];
    let mut seen = 0;
    while let Some(args) = todo.pop() {
        let text = help(&args);
        assert!(
            text.contains("Examples:\n  rov-oc"),
            "{args:?}: no examples"
        );
        // An installed binary has no repository beside it.
        for path in ["docs/", "src/", "tests/", "scenarios/"] {
            assert!(!text.contains(path), "{args:?}: help points to {path}");
        }
        for sub in subcommands(&text) {
            let mut next = args.clone();
            next.push(sub);
            todo.push(next);
        }
        seen += 1;
    }
    // rov-oc, its twelve commands, and db's five.
    assert_eq!(seen, 18);
}

#[test]
fn outputs_are_checked_first_and_dash_is_stdout() {
    let sc = common::scenario_path("fig5_4_yaw_final_values.toml");
    let run = |args: &[&str]| bin().arg("guide").arg(&sc).args(args).output().unwrap();
    let err = |o: &std::process::Output| String::from_utf8_lossy(&o.stderr).to_string();
    // Flags of --method oc refused with LOS, under their names.
    let o = run(&["--kappa", "3", "--entries-csv", "e.csv"]);
    assert!(!o.status.success());
    assert!(
        err(&o).contains("--kappa, --entries-csv apply to --method oc|plan only"),
        "{}",
        err(&o)
    );
    // A folder that does not exist: refused at once, nothing flown.
    let o = run(&["--plot", "/nonexistent/dir/run.svg"]);
    assert!(!o.status.success());
    assert!(
        err(&o).contains(
            "--plot /nonexistent/dir/run.svg: the folder /nonexistent/dir does not exist"
        ),
        "{}",
        err(&o)
    );
    // `--csv -`: the CSV alone on stdout, the summary on stderr.
    let o = run(&["--csv", "-"]);
    assert!(o.status.success(), "{}", err(&o));
    let csv = String::from_utf8(o.stdout.clone()).unwrap();
    assert!(csv.starts_with("t_s,x_m,y_m,z_m,"), "{}", &csv[..80]);
    assert!(err(&o).contains("stopped    completed"), "{}", err(&o));
    let o = run(&["--csv", "-", "--json"]);
    assert!(err(&o).contains("--csv - and --json both write to stdout"));
}

#[test]
fn a_closed_stdout_ends_the_command_with_status_141() {
    use std::io::Read;
    let sc = common::scenario_path("fig5_4_yaw_final_values.toml");
    // The CSV (about 400 kB) is more than a pipe holds: the write meets the closed end.
    let mut child = bin()
        .arg("guide")
        .arg(&sc)
        .args(["--csv", "-"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut first = [0u8; 16];
    child.stdout.take().unwrap().read_exact(&mut first).unwrap();
    // The read end is dropped here.
    let out = child.wait_with_output().unwrap();
    assert_eq!(&first[..4], b"t_s,");
    assert_eq!(
        out.status.code(),
        Some(141),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        !String::from_utf8_lossy(&out.stderr).contains("panicked"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
