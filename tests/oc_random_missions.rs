//! An ad-hoc seeded experiment on random yaw-plane missions (until the project's batch-mission
//! harness lands): LOS and WPG-OC on the same missions, counted by how they stop. Legs are
//! entered with heading changes up to 180 deg, the case that stopped WPG-OC `stuck`.
//! `ROV_MISSIONS=50 cargo test --release --test oc_random_missions -- --ignored --nocapture`

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rov_oc::db::embedded::default_database;
use rov_oc::db::lookup::Lookup;
use rov_oc::guidance::mission::StopReason;
use rov_oc::guidance::WaypointOutcome;
use rov_oc::scenario::Scenario;

fn mission(rng: &mut ChaCha8Rng, k: usize) -> Scenario {
    let n = rng.random_range(2..=5);
    let (mut x, mut y) = (0.0f64, 0.0f64);
    let mut heading: f64 = rng.random_range(-180.0..180.0);
    let mut wps = Vec::new();
    for _ in 0..n {
        heading += rng.random_range(-180.0f64..180.0);
        let d = rng.random_range(15.0..80.0);
        x += d * heading.to_radians().cos();
        y += d * heading.to_radians().sin();
        wps.push(format!("[{x:.1}, {y:.1}]"));
    }
    let psi0: f64 = rng.random_range(-180.0..180.0);
    let psi_f: f64 = rng.random_range(-180.0..180.0);
    let u_f = [0.0, 0.4, 0.65][rng.random_range(0..3)];
    let text = format!(
        "name = \"random_{k}\"\ndescription = \"random\"\n[initial]\nposition = [0.0, 0.0, 5.0]\n\
         heading_deg = {psi0:.1}\n[route]\nwaypoints = [{}]\nacceptance_radius = 3.0\n\
         cruise_speed = 0.65\n[final]\nu = {u_f}\npsi_deg = {psi_f:.1}\n[sim]\nt_max = 3000.0\n",
        wps.join(", ")
    );
    Scenario::from_toml_str(&text, "random.toml").unwrap_or_else(|e| panic!("{e}\n{text}"))
}

fn label(s: &StopReason) -> &'static str {
    match s {
        StopReason::Completed => "completed",
        StopReason::TimeLimit => "time limit",
        StopReason::Stuck { .. } => "stuck",
        StopReason::Diverged => "diverged",
        StopReason::Collision { .. } => "collision",
    }
}

/// On the first ten missions of the report, WPG-OC completes wherever LOS completes (it used
/// to stop `stuck` short of the last circle of acceptance when the final values cut the final
/// entry, mission 1 here) and reaches every waypoint LOS reaches. (Mission 1's `psi_f` points
/// back along its last leg: both LOS and WPG-OC pass by the last circle on the way round and
/// Eq 5.4 counts it missed.)
#[test]
fn oc_completes_wherever_los_does_on_ten_random_missions() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let db = default_database().unwrap();
    for k in 0..10 {
        let s = mission(&mut rng, k);
        let los = common::fly_los(&s);
        let mut g = s.oc_guidance(Lookup::new(db).unwrap(), 2.2);
        let oc = common::fly(&s, &mut g);
        if los.stop != StopReason::Completed {
            continue;
        }
        common::all_done(&format!("random mission {k}"), &oc);
        let reached = |o: &WaypointOutcome| matches!(o, WaypointOutcome::Reached { .. });
        for (j, (l, o)) in los.outcomes.iter().zip(&oc.outcomes).enumerate() {
            assert!(
                !reached(l) || reached(o),
                "random mission {k}, waypoint {j}: LOS {l:?}, OC {o:?}"
            );
        }
    }
}

#[test]
#[ignore]
fn random_missions_report() {
    let n: usize = std::env::var("ROV_MISSIONS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(50);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let db = default_database().unwrap();
    let (mut los_stuck, mut oc_stuck, mut missed) = (0, 0, 0);
    for k in 0..n {
        let s = mission(&mut rng, k);
        let los = common::fly_los(&s);
        let mut g = s.oc_guidance(Lookup::new(db).unwrap(), 2.2);
        let oc = common::fly(&s, &mut g);
        let missed_oc = oc
            .outcomes
            .iter()
            .filter(|o| !matches!(o, rov_oc::guidance::WaypointOutcome::Reached { .. }))
            .count();
        missed += missed_oc;
        if std::env::var("ROV_TRACE")
            .ok()
            .and_then(|v| v.parse::<usize>().ok())
            == Some(k)
        {
            println!(
                "{:?}\nLOS {:?} {:?}\nOC {:?} {:?}",
                s.route.waypoints, los.stop, los.outcomes, oc.stop, oc.outcomes
            );
            for u in g.uses() {
                println!("  {u:?}");
            }
            println!("  fallbacks {:?}", g.fallbacks());
            if let Some(f) = g.final_leg() {
                println!(
                    "  final leg: from {:?} to {:?} t_f {:.1} {:?}; mission ends at {:.1} s",
                    f.from, f.to, f.t_f, f.outcome, oc.final_state.t
                );
            }
        }
        los_stuck += usize::from(label(&los.stop) != "completed");
        oc_stuck += usize::from(label(&oc.stop) != "completed");
        let f = &s.final_values;
        let err = |r: &rov_oc::guidance::mission::MissionResult| {
            let e = &r.final_state;
            let du = f.u.map_or(0.0, |u| e.nu[0] - u);
            let dpsi = f.psi_deg.map_or(0.0, |p| {
                rov_oc::vehicle::kinematics::wrap_pi(e.eta[5] - p.to_radians()).to_degrees()
            });
            format!("u {du:+.2} psi {dpsi:+6.1}")
        };
        println!(
            "{k:3}: LOS {:10} {:7.0} J {} | OC {:10} {:7.0} J {}, {} entries, {missed_oc} not reached, fallbacks {}",
            label(&los.stop),
            los.final_state.energy,
            err(&los),
            label(&oc.stop),
            oc.final_state.energy,
            err(&oc),
            g.uses().len(),
            g.fallbacks().len()
        );
    }
    println!("{n} missions: LOS not completed {los_stuck}, OC not completed {oc_stuck}, OC waypoints not reached {missed}");
}
