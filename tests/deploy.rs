//! The cluster recipes of deploy/: the shard and merge scripts that the Slurm job array and the
//! Kubernetes Indexed Job both run, run here locally on a tiny grid in three shards; the merged
//! file must be byte-identical to a single build. The recipes' shard counts must agree.

use std::path::{Path, PathBuf};
use std::process::Command;

const BIN: &str = env!("CARGO_BIN_EXE_rov-oc");

/// Three 3 m cases and a small GA and SCP budget (as in tests/db_cli.rs: each well under 1 s).
const GRID: &str = "distances_m = [3.0]\nheadings_deg = [10.0, 5.0, 1.0]\n\
                    initial_speeds_mps = [0.65]\nfinal_speeds_mps = [0.65]\n";
const SMALL: &str = "[ga]\npopulation_size = 20\nelite_count = 2\nmax_generations = 8\n\
                     stall_generations = 4\n\n[scp]\nmax_iterations = 25\n\n[retry]\nattempts = 2\n";

fn deploy(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("deploy")
        .join(name)
}

fn sh(script: &str, args: &[&str]) -> std::process::Output {
    Command::new("sh")
        .arg(deploy(script))
        .args(args)
        .env("ROV_OC", BIN)
        .output()
        .expect("run sh")
}

fn ok(o: std::process::Output, what: &str) {
    assert!(
        o.status.success(),
        "{what}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn three_shards_merged_by_the_deploy_scripts_equal_a_single_build() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).display().to_string();
    std::fs::write(p("grid.toml"), GRID).unwrap();
    std::fs::write(p("small.toml"), SMALL).unwrap();
    let opts = ["--grid", &p("grid.toml"), "--settings", &p("small.toml")];
    let single = Command::new(BIN)
        .args(["build-db", "--quiet", "--out", &p("single.rovdb")])
        .args(opts)
        .output()
        .unwrap();
    ok(single, "single build");
    let parts = p("parts");
    for k in ["0", "1", "2"] {
        let mut args = vec![k, "3", parts.as_str()];
        args.extend(opts);
        ok(sh("shard.sh", &args), &format!("shard {k}"));
    }
    ok(
        sh("merge.sh", &["3", &p("parts"), &p("merged.rovdb")]),
        "merge",
    );
    let (a, b) = (
        std::fs::read(p("single.rovdb")).unwrap(),
        std::fs::read(p("merged.rovdb")).unwrap(),
    );
    assert!(
        a == b,
        "merged file ({} bytes) differs from the single build ({} bytes)",
        b.len(),
        a.len()
    );
    // A missing shard is named and nothing is written.
    std::fs::remove_file(dir.path().join("parts/part-1.rovdb")).unwrap();
    let o = sh("merge.sh", &["3", &p("parts"), &p("partial.rovdb")]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard 1 of 3 is missing"));
    assert!(!dir.path().join("partial.rovdb").exists());
}

/// The value of `key: value` or `- name: KEY / value: "V"` lines in a manifest.
fn yaml_value(text: &str, key: &str) -> Option<String> {
    text.lines()
        .map(str::trim)
        .find_map(|l| l.strip_prefix(&format!("{key}:")))
        .map(|v| v.trim().trim_matches('"').to_string())
}

#[test]
fn the_recipes_agree_on_the_shard_count_and_call_the_scripts() {
    let job = std::fs::read_to_string(deploy("kubernetes/build-db.yaml")).unwrap();
    let merge = std::fs::read_to_string(deploy("kubernetes/merge.yaml")).unwrap();
    assert_eq!(
        yaml_value(&job, "completionMode").as_deref(),
        Some("Indexed")
    );
    let completions = yaml_value(&job, "completions").unwrap();
    let env = |t: &str| {
        let i = t.find("name: SHARDS").expect("a SHARDS variable");
        yaml_value(&t[i..], "value").unwrap()
    };
    assert_eq!(
        env(&job),
        completions,
        "SHARDS and completions of the Indexed Job"
    );
    assert_eq!(env(&merge), completions, "the merge Job's SHARDS");
    assert!(job.contains("/deploy/shard.sh") && job.contains("$(JOB_COMPLETION_INDEX)"));
    assert!(merge.contains("/deploy/merge.sh"));
    let submit = std::fs::read_to_string(deploy("slurm/submit.sh")).unwrap();
    assert!(
        submit.contains("--array=\"0-$((SHARDS - 1))\""),
        "the array covers 0..N-1"
    );
    assert!(submit.contains("--dependency=\"afterok:$array\""));
    let task = std::fs::read_to_string(deploy("slurm/build-db.sbatch")).unwrap();
    assert!(task.contains("shard.sh\" \"$SLURM_ARRAY_TASK_ID\" \"$SHARDS\""));
    let m = std::fs::read_to_string(deploy("slurm/merge.sbatch")).unwrap();
    assert!(m.contains("merge.sh\" \"$SHARDS\""));
}
