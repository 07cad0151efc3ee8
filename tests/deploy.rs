//! The cluster recipes of deploy/, run locally on a tiny grid in three shards; the merged file
//! must be byte-identical to a single build. The shard and merge scripts are run directly;
//! the Slurm recipe through `submit.sh` with a stand-in `sbatch` that runs each array task and
//! then the dependent merge job; the Kubernetes Indexed Job and merge Job by reading their
//! manifests (as YAML) and running each container's command with the variables Kubernetes
//! sets (`JOB_COMPLETION_INDEX`, the `env` list) and its volumes mapped to local folders.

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

/// Write the grid and settings into `dir` and build `dir/single.rovdb` in one go.
fn single_build(dir: &Path) {
    std::fs::write(dir.join("grid.toml"), GRID).unwrap();
    std::fs::write(dir.join("small.toml"), SMALL).unwrap();
    let o = Command::new(BIN)
        .args(["build-db", "--quiet", "--out"])
        .arg(dir.join("single.rovdb"))
        .arg("--grid")
        .arg(dir.join("grid.toml"))
        .arg("--settings")
        .arg(dir.join("small.toml"))
        .output()
        .unwrap();
    ok(o, "single build");
}

/// `merged` is byte-identical to `dir/single.rovdb`.
fn same_as_single(dir: &Path, merged: &Path) {
    let a = std::fs::read(dir.join("single.rovdb")).unwrap();
    let b = std::fs::read(merged).unwrap_or_else(|e| panic!("{}: {e}", merged.display()));
    assert!(
        a == b,
        "{} ({} bytes) differs from the single build ({} bytes)",
        merged.display(),
        b.len(),
        a.len()
    );
}

#[test]
fn three_shards_merged_by_the_deploy_scripts_equal_a_single_build() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).display().to_string();
    single_build(dir.path());
    let opts = ["--grid", &p("grid.toml"), "--settings", &p("small.toml")];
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
    same_as_single(dir.path(), &dir.path().join("merged.rovdb"));
    // A missing shard is named and nothing is written.
    std::fs::remove_file(dir.path().join("parts/part-1.rovdb")).unwrap();
    let o = sh("merge.sh", &["3", &p("parts"), &p("partial.rovdb")]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("shard 1 of 3 is missing"));
    assert!(!dir.path().join("partial.rovdb").exists());
}

/// A stand-in for Slurm's `sbatch`: logs its arguments, refuses an `afterok` dependency on a
/// job that did not succeed, runs an `--array=A-B` script once per index with
/// `SLURM_ARRAY_TASK_ID` (and `SLURM_CPUS_PER_TASK` from the script's `#SBATCH` line), and
/// prints the job id (`--parsable`).
const FAKE_SBATCH: &str = r#"#!/bin/sh
set -eu
echo "$*" >> "$SBATCH_LOG"
array= dep= script=
for a in "$@"; do
    case $a in
        --array=*) array=${a#--array=} ;;
        --dependency=*) dep=${a#--dependency=} ;;
        --*) ;;
        *) script=$a ;;
    esac
done
id=$((1000 + $(wc -l < "$SBATCH_LOG")))
if [ -n "$dep" ] && ! grep -qx "ok ${dep#afterok:}" "$SBATCH_DONE"; then
    echo "sbatch: dependency $dep not satisfied" >&2
    exit 1
fi
SLURM_CPUS_PER_TASK=$(sed -n 's/^#SBATCH --cpus-per-task=//p' "$script")
export SLURM_CPUS_PER_TASK
if [ -n "$array" ]; then
    i=${array%-*}
    while [ "$i" -le "${array#*-}" ]; do
        SLURM_ARRAY_TASK_ID=$i sh "$script" > /dev/null
        i=$((i + 1))
    done
else
    sh "$script" > /dev/null
fi
echo "ok $id" >> "$SBATCH_DONE"
echo "$id"
"#;

#[test]
fn the_slurm_array_and_its_merge_job_equal_a_single_build() {
    let dir = tempfile::tempdir().unwrap();
    single_build(dir.path());
    let bin = dir.path().join("bin");
    std::fs::create_dir(&bin).unwrap();
    std::fs::write(bin.join("sbatch"), FAKE_SBATCH).unwrap();
    let mut perm = std::fs::metadata(bin.join("sbatch")).unwrap().permissions();
    std::os::unix::fs::PermissionsExt::set_mode(&mut perm, 0o755);
    std::fs::set_permissions(bin.join("sbatch"), perm).unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let log = dir.path().join("sbatch.log");
    let o = Command::new("sh")
        .arg(deploy("slurm/submit.sh"))
        .arg(dir.path().join("grid.toml"))
        .arg("3")
        .arg(dir.path().join("work"))
        .arg("db.rovdb")
        .arg(dir.path().join("small.toml"))
        .env("PATH", path)
        .env("ROV_OC", BIN)
        .env("SBATCH_LOG", &log)
        .env("SBATCH_DONE", dir.path().join("sbatch.done"))
        .output()
        .unwrap();
    ok(o, "submit.sh");
    same_as_single(dir.path(), &dir.path().join("work/db.rovdb"));
    let calls = std::fs::read_to_string(&log).unwrap();
    let calls: Vec<&str> = calls.lines().collect();
    assert_eq!(calls.len(), 2, "{calls:?}");
    assert!(calls[0].contains("--array=0-2"), "{calls:?}");
    assert!(calls[1].contains("--dependency=afterok:1001"), "{calls:?}");
    // A shard count that is not a number is refused before anything is queued.
    let o = Command::new("sh")
        .arg(deploy("slurm/submit.sh"))
        .args(["grid.toml", "x", "work"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("SHARDS must be a positive integer"));
}

/// A manifest (one YAML document).
fn manifest(name: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(deploy(name)).unwrap();
    serde_saphyr::from_str(&text).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// `s` with every `$(NAME)` of `vars` replaced, as Kubernetes expands a container's
/// command and arguments.
fn expand(s: &str, vars: &[(String, String)]) -> String {
    vars.iter()
        .fold(s.to_string(), |s, (k, v)| s.replace(&format!("$({k})"), v))
}

/// Run the one container of Job manifest `job` as completion `index` would: its `env` (with
/// `SHARDS` set to `shards`) and `JOB_COMPLETION_INDEX` expanded in its command and
/// arguments, each volume's mount path replaced by the local folder `local` gives for the
/// volume's source (a ConfigMap or a claim name). `extra` is appended to the arguments.
fn run_container(
    job: &serde_json::Value,
    index: Option<usize>,
    shards: usize,
    local: &dyn Fn(&str) -> PathBuf,
    extra: &[String],
) -> std::process::Output {
    let pod = &job["spec"]["template"]["spec"];
    let c = &pod["containers"][0];
    let mut vars: Vec<(String, String)> = c["env"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            let name = e["name"].as_str().unwrap().to_string();
            let value = if name == "SHARDS" {
                shards.to_string()
            } else {
                e["value"].as_str().unwrap().to_string()
            };
            (name, value)
        })
        .collect();
    if let Some(i) = index {
        vars.push(("JOB_COMPLETION_INDEX".into(), i.to_string()));
    }
    let source = |volume: &str| -> String {
        let v = pod["volumes"]
            .as_array()
            .unwrap()
            .iter()
            .find(|v| v["name"] == volume)
            .unwrap_or_else(|| panic!("no volume {volume}"));
        let cm = v["configMap"]["name"].as_str();
        let pvc = v["persistentVolumeClaim"]["claimName"].as_str();
        cm.or(pvc).unwrap().to_string()
    };
    let mounts: Vec<(String, PathBuf)> = c["volumeMounts"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| {
            let from = m["mountPath"].as_str().unwrap().to_string();
            (from, local(&source(m["name"].as_str().unwrap())))
        })
        .collect();
    let localise = |s: &str| -> String {
        let s = expand(s, &vars);
        for (from, to) in &mounts {
            if let Some(rest) = s.strip_prefix(from.as_str()) {
                return format!("{}{rest}", to.display());
            }
        }
        s
    };
    let words: Vec<String> = c["command"]
        .as_array()
        .unwrap()
        .iter()
        .chain(c["args"].as_array().unwrap())
        .map(|w| localise(w.as_str().unwrap()))
        .chain(extra.iter().cloned())
        .collect();
    Command::new(&words[0])
        .args(&words[1..])
        .env("ROV_OC", BIN)
        .output()
        .unwrap()
}

#[test]
fn the_kubernetes_indexed_job_and_its_merge_job_equal_a_single_build() {
    let job = manifest("kubernetes/build-db.yaml");
    let merge = manifest("kubernetes/merge.yaml");
    let pvc = manifest("kubernetes/pvc.yaml");
    assert_eq!(job["spec"]["completionMode"], "Indexed");
    let completions = job["spec"]["completions"].as_u64().unwrap();
    let shards_of = |j: &serde_json::Value| -> u64 {
        let env = j["spec"]["template"]["spec"]["containers"][0]["env"]
            .as_array()
            .unwrap();
        let e = env.iter().find(|e| e["name"] == "SHARDS").expect("SHARDS");
        e["value"].as_str().unwrap().parse().unwrap()
    };
    assert_eq!(shards_of(&job), completions, "SHARDS of the Indexed Job");
    assert_eq!(shards_of(&merge), completions, "SHARDS of the merge Job");
    assert_eq!(pvc["spec"]["accessModes"][0], "ReadWriteMany");
    for j in [&job, &merge] {
        assert_eq!(j["spec"]["template"]["spec"]["restartPolicy"], "Never");
    }

    // Three completions here (SHARDS and completions changed together, as the manifest says),
    // with the small settings appended to the shards' build-db options.
    let dir = tempfile::tempdir().unwrap();
    single_build(dir.path());
    let grid_cm = dir.path().join("configmap-grid");
    std::fs::create_dir(&grid_cm).unwrap();
    std::fs::copy(dir.path().join("grid.toml"), grid_cm.join("grid.toml")).unwrap();
    let data = dir.path().join("pvc");
    std::fs::create_dir(&data).unwrap();
    let local = |source: &str| -> PathBuf {
        match source {
            "rov-oc-deploy" => deploy(""),
            "rov-oc-grid" => grid_cm.clone(),
            s if s == pvc["metadata"]["name"] => data.clone(),
            other => panic!("no local folder for the volume source {other}"),
        }
    };
    let extra = vec![
        "--settings".to_string(),
        dir.path().join("small.toml").display().to_string(),
    ];
    for i in 0..3 {
        let o = run_container(&job, Some(i), 3, &local, &extra);
        ok(o, &format!("completion index {i}"));
    }
    ok(run_container(&merge, None, 3, &local, &[]), "merge Job");
    same_as_single(dir.path(), &data.join("database.rovdb"));
}
