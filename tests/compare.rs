//! `rov-oc compare` is fair: every method flies the same wrapping (Algorithm 3 where the
//! scenario has obstacles), and runs that end differently get no percentage.

#![cfg(feature = "cli")]

mod common;

use serde_json::Value;

fn compare(scenario: &std::path::Path, extra: &[&str]) -> (Value, String) {
    let run = |json: bool| {
        let mut c = common::bin();
        c.arg("compare").arg(scenario).args(extra);
        if json {
            c.arg("--json");
        }
        let out = c.output().unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        String::from_utf8(out.stdout).unwrap()
    };
    (serde_json::from_str(&run(true)).unwrap(), run(false))
}

/// The two-obstacle scenario with `t_max` replaced.
fn two_obstacles_with_t_max(dir: &std::path::Path, t_max: f64) -> std::path::PathBuf {
    let text =
        std::fs::read_to_string(common::scenario_path("fig5_37_two_obstacles.toml")).unwrap();
    let mut s: toml::Value = toml::from_str(&text).unwrap();
    s["sim"]["t_max"] = toml::Value::Float(t_max);
    let p = dir.join("short.toml");
    std::fs::write(&p, toml::to_string(&s).unwrap()).unwrap();
    p
}

#[test]
fn every_method_flies_through_algorithm_3_and_alike_endings_get_percentages() {
    let (v, text) = compare(
        &common::scenario_path("fig5_37_two_obstacles.toml"),
        &["--methods", "los,oc"],
    );
    assert_eq!(v["obstacle_avoidance"], true);
    assert_eq!(v["nav"], "truth");
    for r in v["runs"].as_array().unwrap() {
        let o = &r["obstacles"];
        // Algorithm 3 steered each run around the obstacles: episodes, no collision.
        assert!(
            !o["episodes"].as_array().unwrap().is_empty(),
            "{}: no avoidance episode",
            r["method"]
        );
        assert_eq!(o["collided"], false, "{}", r["method"]);
        assert_eq!(r["stop"]["reason"], "completed");
    }
    assert!(v["endings"]["mismatch"].is_null());
    let e = |i: usize| v["runs"][i]["energy_j"].as_f64().unwrap();
    let change = v["energy_change_percent"]["oc"].as_f64().unwrap();
    assert!((change - 100.0 * (e(1) - e(0)) / e(0)).abs() < 1e-9);
    assert!(
        text.contains("every method wrapped in Algorithm 3"),
        "{text}"
    );
    assert!(text.contains("oc vs los: energy"), "{text}");
}

#[test]
fn runs_that_end_differently_are_flagged_and_get_no_percentage() {
    // LOS arrives at 153.95 s, OC at 157.0 s (measured with D165, Algorithm 3 remembering the
    // returns it has seen; with D163 alone LOS 161.2 s; before it LOS 158.0 s and OC 168.9 s,
    // and OC 235.6 s while it still played entries under Algorithm 3's heading,
    // docs/decisions.md, D65): a 155.5 s limit, between the two arrivals, stops OC only.
    let dir = tempfile::tempdir().unwrap();
    let short = two_obstacles_with_t_max(dir.path(), 155.5);
    let (v, text) = compare(&short, &["--methods", "los,oc"]);
    assert_eq!(v["runs"][0]["stop"]["reason"], "completed");
    assert_eq!(v["runs"][1]["stop"]["reason"], "time_limit");
    let why = v["endings"]["mismatch"].as_str().unwrap();
    assert!(
        why.contains("oc time limit at 155.5 s, 0 of 1 waypoints reached")
            && why.contains("los completed, 1 of 1 waypoints reached"),
        "{why}"
    );
    assert!(v["energy_change_percent"]["oc"].is_null());
    assert!(v["time_change_percent"]["oc"].is_null());
    assert!(text.contains("not comparable"), "{text}");
    assert!(!text.contains("saving"), "{text}");
    assert!(!text.contains("saves"), "{text}");
}

#[test]
fn compare_needs_two_methods_and_takes_the_navigation() {
    let out = common::bin()
        .args(["compare", "--methods", "los,los"])
        .arg(common::scenario_path("fig5_24_current_x.toml"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("at least two"));
    let (v, _) = compare(
        &common::scenario_path("fig5_24_current_x.toml"),
        &["--methods", "los,ilos,alos", "--nav", "ekf"],
    );
    assert_eq!(v["nav"], "ekf");
    assert_eq!(v["runs"].as_array().unwrap().len(), 3);
    assert!(v["runs"][1]["nav"].is_object(), "EKF figures in each run");
    assert!(v["oc"].is_null());
    // On the true state path following saves energy against LOS in this cross current
    // (measured -6.1 %; on the EKF +6.4 %, docs/guidance.md).
    let (t, _) = compare(
        &common::scenario_path("fig5_24_current_x.toml"),
        &["--methods", "los,ilos"],
    );
    assert_eq!(t["nav"], "truth");
    let change = t["energy_change_percent"]["ilos"].as_f64().unwrap();
    assert!(
        (-10.0..-3.0).contains(&change),
        "ILOS vs LOS {change:+.2} %"
    );
}
