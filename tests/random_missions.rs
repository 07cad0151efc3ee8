//! The path-following methods on the seeded random missions (`rov-oc batch-missions`; yaw
//! plane, pitch plane and 3D, with and without currents, some with obstacles): none ends
//! `stuck`, and the last waypoint is reached with the requested final values in at least 95 %
//! of the missions whose last leg is longer than four acceptance radii. Measured on 200
//! missions of seed 1 (`rov-oc batch-missions --missions 200 --seed 1 --methods los,ilos,alos`):
//! 0 stuck for each; final values met in 140/143 (LOS), 141/143 (ILOS, ALOS).

use rov_oc::batch::missions::{run_batch, run_one, BatchReport, Ending, MissionSettings};
use rov_oc::batch::random_mission::MissionSpec;
use rov_oc::db::embedded::default_database;
use rov_oc::guidance::method::Method;
use rov_oc::guidance::Plane;

fn batch(missions: usize) -> BatchReport {
    let methods = [Method::Los, Method::Ilos, Method::Alos];
    run_batch(
        &MissionSettings::default(),
        1,
        missions,
        &methods,
        None,
        &|| {},
    )
}

fn check(report: &BatchReport) {
    for (m, t) in &report.tallies {
        println!(
            "{m}: {} runs, {} completed, {} missed, {} stuck, {} collisions, final values {}/{}",
            t.runs, t.completed, t.missed, t.stuck, t.collision, t.final_ok, t.final_eligible
        );
        assert_eq!(t.stuck, 0, "{m}: stuck runs\n{}", report.to_text());
        assert_eq!(
            t.panic + t.failed + t.diverged,
            0,
            "{m}\n{}",
            report.to_text()
        );
        assert!(t.final_eligible > 0);
        assert!(
            t.final_rate() >= 0.95,
            "{m}: final values met in {}/{}\n{}",
            t.final_ok,
            t.final_eligible,
            report.to_text()
        );
    }
}

#[test]
fn path_following_never_stalls_and_arrives_with_the_final_values_on_40_missions() {
    check(&batch(40));
}

/// The full suite: `cargo test --release --test random_missions -- --ignored --nocapture`.
#[test]
#[ignore]
fn path_following_never_stalls_and_arrives_with_the_final_values_on_200_missions() {
    check(&batch(200));
}

/// WPG-OC on the same missions as LOS (obstacles in 3D missions too): wherever LOS completes
/// (every waypoint reached or missed), OC neither collides nor stalls nor panics nor runs out
/// of time, and the final values are met at about LOS's rate. Measured on 200 missions of seed 1 (`rov-oc batch-missions --missions 200
/// --seed 1 --methods los,oc`): OC 0 stuck, 1 collision, final values 140/143 (LOS 140/143);
/// on these 50: OC 50 completed, final values 30/31 (LOS 30/31); before the look-up's shortest
/// turn for waypoints behind (docs/decisions.md, D50) and the planned final approach (D51), 12
/// of the 200 stopped `stuck` and 48/143 met the final values.
fn check_oc(report: &BatchReport) {
    let tally = |m: Method| &report.tallies.iter().find(|(x, _)| *x == m).unwrap().1;
    let (los, oc) = (tally(Method::Los), tally(Method::Oc));
    println!("{}", report.to_text());
    println!(
        "LOS final values {}/{}, OC {}/{}; OC {} completed, {} missed, {} collisions",
        los.final_ok,
        los.final_eligible,
        oc.final_ok,
        oc.final_eligible,
        oc.completed,
        oc.missed,
        oc.collision
    );
    for r in report.runs.iter().filter(|r| r.method == Method::Oc) {
        let los_run = report
            .runs
            .iter()
            .find(|l| l.mission == r.mission && l.method == Method::Los)
            .unwrap();
        let los_completes = matches!(
            los_run.ending,
            Ending::Completed | Ending::MissedWaypoints { .. }
        );
        let bad = matches!(
            r.ending,
            Ending::Stuck { .. }
                | Ending::Collision
                | Ending::Panic { .. }
                | Ending::Failed { .. }
                | Ending::TimeLimit
                | Ending::Diverged
        );
        assert!(
            !(los_completes && bad),
            "{}\n{}",
            r.diagnosis(),
            report.to_text()
        );
    }
    assert!(oc.final_eligible > 0);
    assert!(
        oc.final_rate() >= 0.9 && oc.final_ok + 2 >= los.final_ok,
        "OC final values met in {}/{} (LOS {}/{})\n{}",
        oc.final_ok,
        oc.final_eligible,
        los.final_ok,
        los.final_eligible,
        report.to_text()
    );
}

/// Missions with obstacles in the yaw plane and in 3D (`batch-missions --obstacles-3d`), in
/// half of them rather than a quarter, so that 50 missions hold a dozen.
fn with_3d_obstacles() -> MissionSettings {
    MissionSettings {
        spec: MissionSpec {
            obstacles_in_3d: true,
            obstacle_probability: 0.5,
            ..MissionSpec::default()
        },
        ..MissionSettings::default()
    }
}

fn oc_batch(missions: usize) -> BatchReport {
    let db = default_database().unwrap();
    let report = run_batch(
        &with_3d_obstacles(),
        1,
        missions,
        &[Method::Los, Method::Oc],
        Some(db),
        &|| {},
    );
    let los = report.runs.iter().filter(|r| r.method == Method::Los);
    let count = |plane: Option<Plane>| {
        los.clone()
            .filter(|r| r.obstacles > 0 && plane.is_none_or(|p| r.plane == p))
            .count()
    };
    let in_3d = los.clone().filter(|r| r.plane == Plane::ThreeD).count();
    let (yaw, three_d) = (count(Some(Plane::Yaw)), count(Some(Plane::ThreeD)));
    println!("{yaw} yaw-plane and {three_d} 3D missions with obstacles, {in_3d} in 3D");
    assert!(yaw >= 3 && three_d >= 3 && in_3d >= 10);
    report
}

#[test]
fn oc_completes_wherever_los_does_and_arrives_with_the_final_values_on_50_missions() {
    check_oc(&oc_batch(50));
}

/// `cargo test --release --test random_missions -- --ignored --nocapture`.
#[test]
#[ignore]
fn oc_completes_wherever_los_does_on_200_missions() {
    check_oc(&oc_batch(200));
}

/// The runs of seed 4242 traced to WPG-OC's collisions (an entry's sway speed and thrusts
/// played on while Algorithm 3 steered, docs/decisions.md, D65) and stalls (a final leg that
/// ended off the final straight, D66): each completes now, as LOS does.
#[test]
fn the_traced_oc_collisions_and_stalls_of_seed_4242_complete() {
    let db = default_database().unwrap();
    let settings = MissionSettings::default();
    for i in [91, 149, 304, 476, 489, 493, 760, 761, 860] {
        let r = run_one(&settings, 4242, i, Method::Oc, Some(db));
        assert!(
            matches!(r.ending, Ending::Completed | Ending::MissedWaypoints { .. }),
            "{}",
            r.diagnosis()
        );
    }
}
