//! The planned method (`rov_oc::plan`, `--method plan`): a plan within a stated tolerance of the
//! mission bound, the re-plan's trigger, and the CLI's errors on bad `--time` and `--rung`.

mod common;

use common::bin;
use nalgebra::Vector6;
use rov_oc::control::{Measurement, YawRef};
use rov_oc::guidance::method::Method;
use rov_oc::guidance::plan::{PlanConfig, PlanGuidance};
use rov_oc::guidance::{Guidance, WaypointOutcome};
use rov_oc::ocp::mission_bound::{mission_bound, BoundSettings};
use rov_oc::ocp::problem::TrajectorySample;
use rov_oc::plan::leg::LegState;
use rov_oc::plan::replan::ReplanSettings;
use rov_oc::plan::replan::{Deviation, Thresholds, Trigger};
use rov_oc::plan::turn::TurnModel;
use rov_oc::plan::{
    plan_mission, FlownLeg, MissionPlan, MissionTime, PlanInputs, PlanSettings, Rung,
};
use rov_oc::report::energy::bound_problem;
use rov_oc::scenario::{FlySettings, MethodLog, NavMode, Scenario};
use rov_oc::vehicle::thrusters::Thrusts;
use rov_oc::vehicle::VehicleParams;

/// A short yaw-plane map: three waypoints, turns of 40-70 deg, final values.
const MAP: &str = r#"
name = "plan_test_map"
[initial]
position = [0.0, 0.0, 5.0]
heading_deg = 0.0
[route]
waypoints = [[30.0, 5.0], [50.0, 30.0], [80.0, 25.0]]
acceptance_radius = 3.0
cruise_speed = 0.65
[final]
u = 0.5
psi_deg = 0.0
[sim]
t_max = 600.0
"#;

fn map() -> Scenario {
    Scenario::from_toml_str(MAP, "plan_test_map.toml").unwrap()
}

/// The scenario's vehicle, mission and plan (embedded database's turn energies, the cruise
/// speed's time).
fn planned(
    s: &Scenario,
    settings: &PlanSettings,
) -> (VehicleParams, rov_oc::plan::Mission, MissionPlan) {
    let params = s.vehicle_params().unwrap();
    let db = rov_oc::db::embedded::default_database().unwrap();
    let turns = TurnModel::from_database(db);
    let m = s.plan_mission(&params).unwrap();
    let inputs = PlanInputs {
        turns: &turns,
        entries: None,
    };
    let plan = plan_mission(&m, &params, inputs, MissionTime::Cruise, settings).unwrap();
    (params, m, plan)
}

/// The plan within 2 % of the mission bound in its own time, and not below it by more than the
/// solver's tolerance (the bound passes on the circle of acceptance, the plan 0.1 m inside it).
fn assert_near_its_bound(s: &Scenario, params: &VehicleParams, plan: &MissionPlan) {
    let b = mission_bound(
        &bound_problem(s, plan.time()).unwrap(),
        params,
        &BoundSettings::default(),
    )
    .unwrap();
    let gap = plan.energy() / b.energy - 1.0;
    assert!(
        (-0.002..0.02).contains(&gap),
        "plan {:.1} J against the bound's {:.1} J in {:.1} s: {:+.2} %",
        plan.energy(),
        b.energy,
        plan.time(),
        100.0 * gap
    );
}

/// The top rung's plan is within 2 % of the mission bound in the plan's own time (the bound
/// passes on the circle of acceptance, the plan 0.1 m inside it: it cannot be below the bound
/// by more than the solver's tolerance), and every leg is planned.
#[test]
fn plan_within_two_percent_of_its_bound() {
    let s = map();
    let (params, _, plan) = planned(&s, &PlanSettings::default());
    assert_eq!(plan.rung, Rung::Refined);
    assert!(plan.legs.iter().all(|l| !l.samples.is_empty()));
    assert_near_its_bound(&s, &params, &plan);
}

/// A given mission time is the plan's time, to the tenth of a second.
#[test]
fn plan_takes_the_given_time() {
    let s = map();
    let params = s.vehicle_params().unwrap();
    let db = rov_oc::db::embedded::default_database().unwrap();
    let turns = TurnModel::from_database(db);
    let m = s.plan_mission(&params).unwrap();
    let inputs = PlanInputs {
        turns: &turns,
        entries: None,
    };
    let settings = PlanSettings {
        rung: Rung::Legs,
        ..Default::default()
    };
    let plan = plan_mission(&m, &params, inputs, MissionTime::Given(200.0), &settings).unwrap();
    assert!((plan.time() - 200.0).abs() < 0.1, "{} s", plan.time());
}

/// The thresholds: 0.5 m, 5 deg, 0.05 m/s; just inside each there is no trigger, just
/// outside there is, position first.
#[test]
fn replan_triggers_at_its_thresholds() {
    let s = map();
    let params = s.vehicle_params().unwrap();
    let model = s.plan_model(&params);
    let planned = LegState::steady(&model, [10.0, 0.0], 0.0, 0.6);
    let sample = rov_oc::ocp::problem::TrajectorySample {
        t: 0.0,
        pose: [10.0, 0.0, 5.0, 0.0],
        vel: [0.6, 0.0, 0.0, 0.0],
        thrust: planned.thrust,
        command: planned.thrust,
    };
    let th = Thresholds::default();
    let at = |dx: f64, dpsi_deg: f64, du: f64| {
        let st = LegState::steady(&model, [10.0 + dx, 0.0], dpsi_deg.to_radians(), 0.6 + du);
        Deviation::of(&st, &sample).trigger(&th)
    };
    assert_eq!(at(0.49, 4.9, 0.049), None);
    assert_eq!(at(0.51, 0.0, 0.0), Some(Trigger::Position));
    assert_eq!(at(0.0, -5.1, 0.0), Some(Trigger::Heading));
    assert_eq!(at(0.0, 0.0, -0.051), Some(Trigger::Speed));
    assert_eq!(at(0.6, 6.0, 0.06), Some(Trigger::Position));
}

/// The scenario's vehicle, the `Legs` rung's settings and the plan of `s` at its cruise time
/// on the default database's turns.
fn legs_plan(s: &Scenario) -> (VehicleParams, PlanSettings, MissionPlan) {
    let params = s.vehicle_params().unwrap();
    let db = rov_oc::db::embedded::default_database().unwrap();
    let turns = TurnModel::from_database(db);
    let inputs = PlanInputs {
        turns: &turns,
        entries: None,
    };
    let settings = PlanSettings {
        rung: Rung::Legs,
        ..Default::default()
    };
    let m = s.plan_mission(&params).unwrap();
    let plan = plan_mission(&m, &params, inputs, MissionTime::Cruise, &settings).unwrap();
    (params, settings, plan)
}

/// A vehicle that starts 2 m to starboard of where its plan starts is off the plan at the
/// first waypoint switch (the start): the flight re-plans from where it is (logged with its
/// trigger) and still reaches every waypoint; without the re-planner it never re-plans.
#[test]
fn a_start_off_the_plan_makes_the_flight_replan() {
    let mut s = map();
    let (params, settings, plan) = legs_plan(&s);
    s.initial.position[1] += 2.0;
    let fly = |replan: Option<ReplanSettings>| {
        let g = s.plan_guidance(&plan, &params, &settings, replan);
        rov_oc::scenario::fly_guidance(&s, &params, g, NavMode::Truth).unwrap()
    };
    let f = fly(Some(ReplanSettings::default()));
    common::all_reached("unplanned current", &f.result);
    let replans = f.guidance.replans().to_vec();
    let first = replans.first().expect("no re-plan");
    assert_eq!((first.t, first.trigger), (0.0, Trigger::WaypointSwitch));
    assert!((first.position_error - 2.0).abs() < 1e-6, "{first:?}");
    let used = replans.iter().filter(|r| r.fallback.is_none()).count();
    assert!(used >= 1, "{replans:?}");
    let log = f.guidance.into_log();
    let counted: usize = log.counts().iter().map(|c| c.1).sum();
    assert_eq!(counted, replans.len());
    // Without re-planning the same flight never re-plans.
    let g = fly(None);
    assert!(g.guidance.replans().is_empty());
}

/// Far off the plan (5 m, beyond the fresh re-plan's 3 m), the rest of the leg is planned again
/// as the plan's legs are (docs/decisions.md, D110), not re-planned on the bounded budget: the
/// first re-plan is such a solve, flown (no fallback), and the flight reaches every waypoint.
#[test]
fn far_off_the_plan_the_rest_of_the_leg_is_planned_again() {
    let mut s = map();
    let (params, settings, plan) = legs_plan(&s);
    s.initial.position[1] += 5.0;
    let g = s.plan_guidance(&plan, &params, &settings, Some(ReplanSettings::default()));
    let f = rov_oc::scenario::fly_guidance(&s, &params, g, NavMode::Truth).unwrap();
    common::all_reached("5 m off the plan", &f.result);
    let replans = f.guidance.replans();
    let first = replans.first().expect("no re-plan");
    assert_eq!((first.t, first.trigger), (0.0, Trigger::WaypointSwitch));
    assert!((first.position_error - 5.0).abs() < 1e-6, "{first:?}");
    assert!(first.rest_of_leg && first.fallback.is_none(), "{first:?}");
    // It ends where the leg ends: no later re-plan of that leg falls back to the plan it left.
    let later = replans.iter().filter(|r| r.leg == first.leg).skip(1);
    assert!(later.clone().all(|r| r.fallback.is_none()), "{replans:?}");
}

fn guide(args: &[&str]) -> (bool, String) {
    let out = bin()
        .arg("guide")
        .arg(common::scenario_path("fig5_20_map1.toml"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// A malformed `--time` or `--rung`, or the plan's flags with another method, is refused with
/// the flag's name, before anything is flown.
#[test]
fn bad_plan_flags_are_refused_by_name() {
    for t in ["-5", "0", "nan", "inf"] {
        let (ok, err) = guide(&["--method", "plan", "--time", t]);
        assert!(!ok && err.contains("--time"), "--time {t}: {err}");
    }
    let (ok, err) = guide(&["--method", "plan", "--time", "soon"]);
    assert!(!ok && err.contains("--time"), "{err}");
    let (ok, err) = guide(&["--method", "plan", "--rung", "top"]);
    assert!(
        !ok && err.contains("--rung") && err.contains("refined"),
        "{err}"
    );
    let (ok, err) = guide(&["--method", "los", "--time", "400"]);
    assert!(
        !ok && err.contains("--time") && err.contains("--method plan"),
        "{err}"
    );
}

/// Outside the yaw plane the planned method flies what `--method los` flies, to the joule,
/// and says so in its log.
#[test]
fn pitch_plane_and_3d_missions_are_flown_by_los() {
    let db = rov_oc::db::embedded::default_database().unwrap();
    for name in ["fig5_6_pitch_plane.toml", "fig5_7_3d.toml"] {
        let s = common::scenario(name);
        let params = s.vehicle_params().unwrap();
        let fly = |m: Method| {
            let how = FlySettings::new(m, &params).with_db(db);
            rov_oc::scenario::fly(&s, &how).unwrap()
        };
        let (plan, los) = (fly(Method::Plan), fly(Method::Los));
        assert_eq!(
            plan.result.final_state.energy, los.result.final_state.energy,
            "{name}"
        );
        assert_eq!(plan.result.outcomes, los.result.outcomes, "{name}");
        let MethodLog::Plan(log) = &plan.log else {
            panic!("{name}: not the plan's log")
        };
        assert!(log.time.is_none() && log.fallback.as_deref().is_some_and(|f| f.contains("LOS")));
    }
}

/// docs/decisions.md, D127: while Algorithm 3 steers, the played leg's speed has no
/// along-track correction. A vehicle 10 m behind its plan is hurried by the correction's limit
/// (`MAX_SPEED_CORRECTION`, 0.1 m/s) when it is off the plan for no obstacle, not when it is
/// behind because of a detour (the hand-back re-plans from where it is).
#[test]
fn a_detour_behind_the_plan_is_not_hurried_after_its_clock() {
    use rov_oc::guidance::plan::MAX_SPEED_CORRECTION;
    use rov_oc::guidance::Guidance;
    let s = map();
    let (params, settings, plan) = legs_plan(&s);
    let t = 20.0;
    let r = plan.legs[0].at(t);
    let chi = r.pose[3] + r.vel[1].atan2(r.vel[0]);
    let mut eta = nalgebra::Vector6::zeros();
    (eta[0], eta[1], eta[2], eta[5]) = (
        r.pose[0] - 10.0 * chi.cos(),
        r.pose[1] - 10.0 * chi.sin(),
        s.initial.position[2],
        r.pose[3],
    );
    let mut nu = nalgebra::Vector6::zeros();
    (nu[0], nu[1]) = (r.vel[0], r.vel[1]);
    let m = rov_oc::control::Measurement { eta, nu };
    let surge = |avoiding: bool| {
        let mut g = s.plan_guidance(&plan, &params, &settings, None);
        g.avoiding(avoiding);
        g.update(t, &m).refs.surge
    };
    let hurried = surge(false) - r.vel[0];
    assert!((hurried - MAX_SPEED_CORRECTION).abs() < 1e-9, "{hurried}");
    let detour = surge(true) - r.vel[0];
    assert!(detour.abs() < 1e-9, "{detour}");
}

/// docs/decisions.md, D164: a fresh re-plan's shortest time reckons the distance at the leg's
/// planned pace, with the time lost changing speed to it and from it at 0.05 m/s^2: 30 m
/// straight ahead at a pace of 0.65 m/s, from 0.65 m/s to a slow end at 0.2 m/s, takes
/// 30 / 0.65 + 0.45^2 / (2 0.05 0.65) = 49.27 s (the mean of the two speeds, D129 before it,
/// gave 70.6 s); from rest 6.5 s more; a pace below 0.3 m/s is reckoned at 0.3 m/s; a turn
/// through the bearing adds its time at the route's turn rate.
#[test]
fn a_fresh_replan_reckons_its_time_at_the_legs_pace() {
    use rov_oc::plan::replan::{fresh_time, FRESH_ACCELERATION, FRESH_MIN_SPEED};
    use rov_oc::plan::route::TURN_RATE;
    let s = map();
    let params = s.vehicle_params().unwrap();
    let model = s.plan_model(&params);
    let end = |x: f64, y: f64, psi: f64, u: f64| rov_oc::ocp::problem::TrajectorySample {
        t: 0.0,
        pose: [x, y, 5.0, psi],
        vel: [u, 0.0, 0.0, 0.0],
        thrust: LegState::steady(&model, [x, y], psi, u).thrust,
        command: LegState::steady(&model, [x, y], psi, u).thrust,
    };
    let lost = |from: f64, pace: f64| (pace - from).powi(2) / (2.0 * FRESH_ACCELERATION * pace);
    let cruising = LegState::steady(&model, [0.0, 0.0], 0.0, 0.65);
    let t = fresh_time(&cruising, &end(30.0, 0.0, 0.0, 0.2), 0.65);
    assert!((t - 49.2692).abs() < 1e-3, "{t}");
    assert!((t - (30.0 / 0.65 + lost(0.2, 0.65))).abs() < 1e-9, "{t}");
    // From rest: the acceleration to the pace as well.
    let resting = LegState::steady(&model, [0.0, 0.0], 0.0, 0.0);
    let t = fresh_time(&resting, &end(30.0, 0.0, 0.0, 0.2), 0.65);
    assert!((t - (49.2692 + 6.5)).abs() < 1e-3, "{t}");
    // A pace below the floor is reckoned at it.
    let slow = LegState::steady(&model, [0.0, 0.0], 0.0, FRESH_MIN_SPEED);
    let t = fresh_time(&slow, &end(30.0, 0.0, 0.0, FRESH_MIN_SPEED), 0.1);
    assert!((t - 30.0 / FRESH_MIN_SPEED).abs() < 1e-9, "{t}");
    // A rejoin abeam, on the heading it is reached on: 90 deg through the bearing.
    let t = fresh_time(
        &cruising,
        &end(0.0, 30.0, std::f64::consts::FRAC_PI_2, 0.65),
        0.65,
    );
    let want = 30.0 / 0.65 + std::f64::consts::FRAC_PI_2 / TURN_RATE;
    assert!((t - want).abs() < 1e-9, "{t} vs {want}");
}

/// A 4 m rock on a 70 m leg, in a 0.1 m/s cross current: the planned method plans its detour
/// round the circle it fits to the sonar's returns and flies it without Algorithm 3 steering,
/// within 3 % of the mission bound at its own time, the bound round the rock too
/// (docs/decisions.md, D162, D171), at least 0.5 m clear of the rock. Measured: 2409 J in
/// 155.5 s against 2385 J, 1.0 % above, clearance 0.98 m, two detours planned (the first round
/// the tip of the rock at the sonar's range, the second round all of it a second later). With
/// `plan_detours = false` Algorithm 3 steers round it as before D171, more than 5 % above the
/// bound: measured 2412 J in 163.9 s against 2156 J, 11.9 % (before D162-D164 14.8 %; before
/// D126 48.2 %, before D127-D129 29.2 %).
#[test]
fn a_detour_round_a_rock_is_planned_near_the_mission_bound() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = |plan_detours: bool| {
        let path = dir.path().join(format!("rock-{plan_detours}.toml"));
        std::fs::write(
            &path,
            format!(
                "name = \"rock\"\n[initial]\nposition = [0.0, 0.0, 5.0]\nheading_deg = 0.0\n\
                 [route]\nwaypoints = [[70.0, 0.0], [90.0, 30.0]]\nacceptance_radius = 2.0\n\
                 cruise_speed = 0.65\n[current]\nvelocity = [0.0, 0.1, 0.0]\n[[obstacle]]\n\
                 center = [35.0, 1.0]\nradius = 4.0\n[avoidance]\nplan_detours = {plan_detours}\n\
                 [sim]\nt_max = 900.0\n"
            ),
        )
        .unwrap();
        path
    };
    let fly = |path: &std::path::Path| {
        let flown = common::json_of(
            bin()
                .arg("guide")
                .arg(path)
                .args(["--method", "plan", "--json"]),
        );
        assert_eq!(flown["stop"]["reason"], "completed", "{}", flown["stop"]);
        assert_eq!(flown["reached"], 2);
        assert_eq!(flown["obstacles"]["collided"], false);
        flown
    };
    let planned = scenario(true);
    let flown = fly(&planned);
    let episodes = flown["obstacles"]["episodes"].as_array().unwrap();
    assert!(episodes.is_empty(), "Algorithm 3 steered: {episodes:?}");
    let detours: Vec<&serde_json::Value> = flown["plan"]["replans"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r["trigger"] == "obstacle" && r["fallback"].is_null())
        .collect();
    assert!(!detours.is_empty(), "{}", flown["plan"]["replans"]);
    let clearance = flown["obstacles"]["min_clearance_m"].as_f64().unwrap();
    assert!(clearance >= 0.5, "{clearance}");
    // The flight's energy against the bound's at the flight's own time (%).
    let above = |flown: &serde_json::Value| {
        let (t, e) = (
            flown["time_s"].as_f64().unwrap(),
            flown["energy_j"].as_f64().unwrap(),
        );
        let b = common::json_of(bin().arg("bound").arg(&planned).args([
            "--time",
            &t.to_string(),
            "--json",
        ]));
        let eb = b["bound"]["energy_j"].as_f64().unwrap();
        let text = format!("{e:.0} J in {t:.1} s against {eb:.0} J");
        (100.0 * (e / eb - 1.0), text)
    };
    let (planned_above, text) = above(&flown);
    assert!(
        (0.0..3.0).contains(&planned_above),
        "{text}: {planned_above:+.1} %"
    );
    // Left to Algorithm 3: it steers, and the flight is farther above the bound.
    let steered = fly(&scenario(false));
    assert!(!steered["obstacles"]["episodes"]
        .as_array()
        .unwrap()
        .is_empty());
    let (steered_above, text) = above(&steered);
    assert!(steered_above > 5.0, "{text}: {steered_above:+.1} %");
}

/// D145: the legs are planned whatever wrap the pass headings are written on. The route's
/// headings are continuous along its bearings while the legs may turn the other way round; on a
/// 100-waypoint survey 9 of the last 27 legs were left unplanned once the two wraps differed by
/// a full turn. Here every pass heading after the first is written a full turn up: the legs are
/// planned as before, to the same energy.
#[test]
fn legs_are_planned_whatever_wrap_the_pass_headings_are_on() {
    let s = map();
    let params = s.vehicle_params().unwrap();
    let db = rov_oc::db::embedded::default_database().unwrap();
    let turns = TurnModel::from_database(db);
    let m = s.plan_mission(&params).unwrap();
    let route = rov_oc::plan::plan_route(
        &m,
        &params,
        &turns,
        MissionTime::Cruise,
        &rov_oc::plan::route::RouteSettings::default(),
    )
    .unwrap();
    let passes = rov_oc::plan::route_passes(&m, &route);
    let settings = PlanSettings {
        rung: Rung::Legs,
        ..Default::default()
    };
    let solve = |passes: &[rov_oc::plan::PassState]| {
        rov_oc::plan::solve_legs_between(&m, &params, passes, &settings).unwrap()
    };
    let before = solve(&passes);
    let mut turned = passes.clone();
    for p in turned.iter_mut().skip(1) {
        p.heading += std::f64::consts::TAU;
    }
    let after = solve(&turned);
    for (a, b) in before.iter().zip(&after) {
        assert!(
            !a.samples.is_empty() && !b.samples.is_empty(),
            "leg {}",
            a.waypoint
        );
        assert!(
            (a.energy - b.energy).abs() <= 1e-9 * a.energy.max(1.0),
            "leg {}: {} J against {} J",
            a.waypoint,
            a.energy,
            b.energy
        );
    }
}

/// Random mission 21 of seed 3 (seven waypoints, one of them 7 m past the one before, final
/// values): three legs between the mission bound's passes came out of the SCP a few 1e-4 of
/// defect short of its tolerance with their commands ending on the pass state; they were
/// retried 1.5 and 2.5 times longer, and the plan took 464 s instead of the route's 335 s, 23 %
/// above the bound in that time. A leg is taken when its commands end on its pass state, so the
/// refined plan keeps the route's time and its energy is that of the bound (docs/decisions.md,
/// D159).
#[test]
fn the_refined_plan_keeps_the_routes_time() {
    let s = Scenario::from_toml_str(
        r#"
name = "random-3-21"
[initial]
position = [0.0, 0.0, 5.0]
heading_deg = 109.192
[route]
waypoints = [[-31.9005, 11.8389], [-39.0239, -46.9845], [-35.8770, -40.9605],
             [-72.6485, -6.6510], [-97.7498, 45.0853], [-121.6841, 61.2826],
             [-14.8484, 62.4565]]
acceptance_radius = 3.0
cruise_speed = 0.976
[final]
u = 0.31
psi_deg = -4.017
[sim]
t_max = 1000.0
"#,
        "random-3-21.toml",
    )
    .unwrap();
    let (params, _, plan) = planned(&s, &PlanSettings::default());
    assert!(
        (plan.time() - plan.route.time()).abs() < 0.1,
        "plan {:.1} s, route {:.1} s",
        plan.time(),
        plan.route.time()
    );
    assert_near_its_bound(&s, &params, &plan);
}

/// Random mission 74 of seed 3 (nine waypoints, 1538 s, refined window by window): the second
/// window's SCP converged, but its commands re-simulated over its 700 s drifted, and its last
/// leg ended 88 m short of waypoint 7 (37 J in 210 s); flown, the vehicle stopped after
/// waypoint 6 and was stuck. A window is taken only if its re-simulated commands pass through
/// every circle and end on its goal (docs/decisions.md, D161): every leg ends inside its
/// waypoint's circle.
#[test]
fn every_planned_leg_ends_at_its_waypoint() {
    let s = Scenario::from_toml_str(
        r#"
name = "random-3-74"
[initial]
position = [0.0, 0.0, 5.0]
heading_deg = -169.196
[route]
waypoints = [[-97.8435, 39.7592], [-174.0901, 75.4402], [-118.4684, 59.7407],
             [-58.6776, 71.3747], [-147.9655, 40.5471], [-165.4315, 30.3544],
             [-121.6345, 125.4827], [-70.7118, 196.0804], [-27.4924, 235.4915]]
acceptance_radius = 3.0
cruise_speed = 0.418
[final]
u = 0.689
psi_deg = 91.244
[current]
velocity = [-0.0639, 0.0205, 0.0]
[sim]
t_max = 3000.0
"#,
        "random-3-74.toml",
    )
    .unwrap();
    let (_, m, plan) = planned(&s, &PlanSettings::default());
    assert!(
        plan.time() > rov_oc::plan::PASS_BOUND_MAX_TIME,
        "{} s",
        plan.time()
    );
    assert_eq!(plan.legs.len(), m.waypoints.len());
    for (l, w) in plan.legs.iter().zip(&m.waypoints) {
        let end = l.samples.last().expect("every leg planned");
        let d = (end.pose[0] - w[0]).hypot(end.pose[1] - w[1]);
        assert!(
            d <= m.rho,
            "leg {} ends {d:.2} m from its waypoint",
            l.waypoint
        );
    }
}

/// D166: a leg flown by the line of sight (its time over before its waypoint) goes at its
/// planned pace, not at its planned end speed. A last leg with a free final speed ends at
/// 0.01 m/s; a detour that outlasted its time left the vehicle 20 m short, where it stopped and
/// a 0.26 m/s current carried it into the rock it had gone round (mission 185 of
/// `batch-missions --seed 5`). Now: the pace (0.534 m/s) far off, braking at 0.05 m/s^2 to the
/// end speed at the circle, never below 0.1 m/s.
#[test]
fn a_late_leg_goes_at_its_pace_and_brakes_to_its_circle() {
    use rov_oc::guidance::plan::{late_surge, LATE_MIN_SPEED};
    assert_eq!(late_surge(0.01, 0.534, 18.0), 0.534);
    // sqrt(0.01^2 + 2 * 0.05 * 1.0) = 0.3164
    assert!((late_surge(0.01, 0.534, 1.0) - 0.3164).abs() < 1e-4);
    assert_eq!(late_surge(0.01, 0.534, 0.0), LATE_MIN_SPEED);
    assert_eq!(late_surge(0.01, 0.534, -0.5), LATE_MIN_SPEED);
    // A leg planned to end fast keeps its end speed; an unplanned leg (pace = speed) too.
    assert_eq!(late_surge(0.8, 0.6, 10.0), 0.8);
    assert_eq!(late_surge(0.45, 0.45, 10.0), 0.45);
}

/// D166: late on the last leg, the planned final heading is flown only where its line leads
/// into the circle; else the vehicle heads for the waypoint first.
#[test]
fn a_late_last_leg_heads_for_its_waypoint_unless_the_final_heading_leads_there() {
    use rov_oc::guidance::plan::late_heading;
    let psi_f = 127f64.to_radians();
    // 20 m short, the waypoint 10 deg east of north: the bearing, not psi_f.
    let to = [
        20.0 * 10f64.to_radians().cos(),
        20.0 * 10f64.to_radians().sin(),
    ];
    assert!((late_heading(to, Some(psi_f), 2.0) - 10f64.to_radians()).abs() < 1e-12);
    // On the line along psi_f, 5 m before the waypoint (0.5 m aside): psi_f.
    let (s, c) = psi_f.sin_cos();
    let to = [5.0 * c - 0.5 * s, 5.0 * s + 0.5 * c];
    assert_eq!(late_heading(to, Some(psi_f), 2.0), psi_f);
    // Past it (the waypoint behind along psi_f): the bearing.
    let back = [-to[0], -to[1]];
    assert!((late_heading(back, Some(psi_f), 2.0) - back[1].atan2(back[0])).abs() < 1e-12);
    // Not the last leg (no psi_f): the bearing.
    assert_eq!(late_heading([3.0, 4.0], None, 2.0), 4f64.atan2(3.0));
}

/// The measurement of a vehicle on the planned sample `r` (depth 5 m, level), moved `side`
/// metres to starboard of its heading.
fn measured_on(r: &TrajectorySample, side: f64) -> Measurement {
    let (sn, cs) = r.pose[3].sin_cos();
    let (x, y) = (r.pose[0] - side * sn, r.pose[1] + side * cs);
    Measurement {
        eta: Vector6::new(x, y, 5.0, 0.0, 0.0, r.pose[3]),
        nu: Vector6::new(r.vel[0], r.vel[1], 0.0, 0.0, 0.0, r.vel[3]),
    }
}

/// A re-plan in the last seconds of a leg, 0.6 m off its reference, ends inside the pass
/// circle less nothing more than the pass radius, where the plan's legs end, though the
/// reference it rejoins ends outside the circle of acceptance (docs/decisions.md, D169): a
/// re-plan to the leg's end is drawn into the pass circle. Here the plan's end is moved 0.1 m
/// beyond the circle, as a patch ended before D169 when re-plans in a row each rejoined the
/// last one's end and walked it out a pass radius each (2.04 m from a waypoint of 2 m). The
/// vehicle is fed the played reference, so the re-plan alone moves the end.
#[test]
fn a_replan_to_a_legs_end_ends_inside_its_pass_circle() {
    let s = map();
    let (params, settings, mut plan) = legs_plan(&s);
    let w = s.waypoints_ned()[0];
    let rho = s.route.acceptance_radius;
    let last = plan.legs[0].samples.last_mut().unwrap();
    let d0 = (last.pose[0] - w[0]).hypot(last.pose[1] - w[1]);
    let f = (rho + 0.1) / d0;
    last.pose[0] = w[0] + f * (last.pose[0] - w[0]);
    last.pose[1] = w[1] + f * (last.pose[1] - w[1]);
    let mut g = s.plan_guidance(&plan, &params, &settings, Some(ReplanSettings::default()));
    let end = plan.legs[0].time;
    let bound = rho - settings.route.margin + settings.pass_radius;
    let mut t = 0.0;
    let mut off = true;
    while t < end - 0.05 {
        let r = g.reference_at(t).expect("the leg is planned");
        let side = if off && t >= end - 12.0 { 0.6 } else { 0.0 };
        off &= side == 0.0;
        g.update(t, &measured_on(&r, side));
        t = ((t + 0.1) * 10.0).round() / 10.0;
    }
    let rp = g.replans();
    assert_eq!(rp.len(), 1, "{rp:?}");
    assert_eq!((rp[0].trigger, &rp[0].fallback), (Trigger::Position, &None));
    let r = g
        .reference_at(end - 1e-3)
        .expect("the patch runs to the leg's end");
    let d = (r.pose[0] - w[0]).hypot(r.pose[1] - w[1]);
    assert!(
        d <= bound + 1e-3,
        "the re-planned leg ends {d:.4} m from waypoint 0 (> {bound:.3} m)"
    );
}

/// A planned leg at heading `psi` from `p0`, `time` s long, surge `u0 + a t`, sampled every
/// 0.1 s (no thrust: the test reads the references, it flies nothing).
fn straight_leg(
    waypoint: usize,
    p0: [f64; 2],
    psi: f64,
    (u0, a): (f64, f64),
    time: f64,
) -> FlownLeg {
    let n = VehicleParams::dst_r100_4().thrusters.all().len();
    let samples = (0..=(time * 10.0).round() as usize)
        .map(|k| {
            let t = k as f64 * 0.1;
            let s = u0 * t + 0.5 * a * t * t;
            TrajectorySample {
                t,
                pose: [p0[0] + s * psi.cos(), p0[1] + s * psi.sin(), 5.0, psi],
                vel: [u0 + a * t, 0.0, 0.0, 0.0],
                thrust: Thrusts::zeros(n),
                command: Thrusts::zeros(n),
            }
        })
        .collect::<Vec<_>>();
    let last = samples.last().unwrap().pose;
    FlownLeg {
        waypoint,
        time,
        pass: [last[0], last[1]],
        speed: u0 + a * time,
        samples,
        energy: 0.0,
    }
}

/// A vehicle 0.4 m behind its reference at the planned end of a leg, 1.218 m from a waypoint
/// of 1.2 m that the plan passes at 1.15 m, goes on along the next leg's plan (heading 0, not
/// the line of sight to the waypoint, 70 deg to starboard), reaches the circle a moment later,
/// and flies the next leg on the plan's clock; 0.1 m beside the plan's path instead (which,
/// carried on from there, passes 1.25 m from the waypoint) it is left to the line of sight
/// (docs/decisions.md, D170).
#[test]
fn a_late_leg_goes_on_along_the_next_legs_plan() {
    let legs = vec![
        straight_leg(0, [0.0, 0.0], 0.0, (0.5, 0.0), 20.0),
        straight_leg(1, [10.0, 0.0], 0.0, (0.5, 0.02), 20.0),
    ];
    let cfg = PlanConfig {
        rho: 1.2,
        rho_max: 2.4,
        hold_last: false,
        final_bound: (false, false),
        pass_radius: 0.05,
        pass_margin: 0.1,
        pass_tolerance: (0.2f64.to_radians(), 0.005),
        final_tolerance: (0.5f64.to_radians(), 0.02),
    };
    let th = *VehicleParams::dst_r100_4().thrusters.all();
    let guidance = || {
        let waypoints = vec![[10.0, 1.15, 5.0], [30.0, -12.0, 5.0]];
        PlanGuidance::new(cfg, legs.clone(), waypoints, th, 5.0, None)
    };
    let off = |t: f64, (lag, side): (f64, f64)| {
        let mut r = legs[0].at(t);
        r.pose[0] -= lag;
        measured_on(&r, -side)
    };
    let heading = |step: &rov_oc::guidance::GuidanceStep| match step.refs.yaw {
        YawRef::Heading(psi) => psi.to_degrees(),
        other => panic!("{other:?}"),
    };
    for side in [0.0, 0.1] {
        let mut g = guidance();
        for k in 0..200 {
            g.update(k as f64 * 0.1, &off(k as f64 * 0.1, (0.4, side)));
        }
        // 0.05 s past the leg's end, outside the circle.
        let step = g.update(20.05, &off(20.0, (0.375, side)));
        assert_eq!(step.active, Some(0));
        if side > 0.0 {
            let los = 1.25f64.atan2(0.375).to_degrees();
            assert!(
                (heading(&step) - los).abs() < 0.5,
                "{:.1} deg",
                heading(&step)
            );
            continue;
        }
        assert!(heading(&step).abs() < 0.5, "{:.1} deg", heading(&step));
        // Inside the circle 0.35 s later; then the next leg is flown on the plan's clock: 1 s
        // in, the surge reference is its planned 0.52 m/s (on the planned position: no
        // correction).
        let step = g.update(20.4, &off(20.0, (0.15, 0.0)));
        assert_eq!(step.active, Some(1));
        let step = g.update(21.0, &measured_on(&legs[1].at(1.0), 0.0));
        assert!(
            (step.refs.surge - 0.52).abs() < 1e-9,
            "surge ref {}",
            step.refs.surge
        );
        assert!(matches!(g.outcomes()[0], WaypointOutcome::Reached { .. }));
    }
}
