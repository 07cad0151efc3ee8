//! The path-following methods on the seeded random missions (`rov-oc batch-missions`; yaw
//! plane, pitch plane and 3D, with and without currents, some with obstacles): none ends
//! `stuck`, and the last waypoint is reached with the requested final values in at least 95 %
//! of the missions whose last leg is longer than four acceptance radii. Measured on 200
//! missions of seed 1 (`rov-oc batch-missions --missions 200 --seed 1 --methods los,ilos,alos`):
//! 0 stuck for each; final values met in 140/143 (LOS), 141/143 (ILOS, ALOS).

use rov_oc::batch::missions::{run_batch, BatchReport, MissionSettings};
use rov_oc::guidance::method::Method;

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
