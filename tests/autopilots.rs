//! Step responses of the Sec 4.4 autopilots on both models (thesis settling time + 25 %,
//! overshoot <= 2 %), and the gain-tuning routine (ignored by default).

use rov_oc::control::tuning::{metrics, step_response, tune, Loop, StepMetrics};
use rov_oc::control::AutopilotGains;
use rov_oc::sim::Simulator;
use rov_oc::vehicle::linear::LinearModel;
use rov_oc::vehicle::{NonlinearModel, Plant, VehicleParams};

const DT: f64 = 0.01;

fn lti() -> Simulator<LinearModel> {
    Simulator::new(LinearModel::thesis(VehicleParams::dst_r100_4()), DT)
}

fn nonlinear() -> Simulator<NonlinearModel> {
    Simulator::new(NonlinearModel::new(VehicleParams::dst_r100_4()), DT)
}

fn measure<P: Plant>(sim: &Simulator<P>, lp: Loop) -> StepMetrics {
    let (target, duration) = lp.thesis_step();
    metrics(
        &step_response(sim, &AutopilotGains::default(), lp, target, duration),
        target,
    )
}

#[test]
#[ignore = "tuning routine: cargo test --release --test autopilots -- --ignored tune --nocapture"]
fn tune_gains_on_the_lti_model() {
    let (g, costs) = tune(&lti(), Some(&nonlinear()), AutopilotGains::default());
    println!("{}", toml::to_string(&g).unwrap());
    println!("costs {costs:?}");
    for lp in Loop::ALL {
        let (target, duration) = lp.thesis_step();
        for (name, m) in [
            (
                "LTI",
                metrics(&step_response(&lti(), &g, lp, target, duration), target),
            ),
            (
                "NL ",
                metrics(
                    &step_response(&nonlinear(), &g, lp, target, duration),
                    target,
                ),
            ),
        ] {
            println!(
                "{lp:?} {name}: ts {:.2} s, overshoot {:.2} %, rise {:.2} s, final error {:.2e}",
                m.settling_time,
                m.overshoot * 100.0,
                m.rise_time,
                m.final_error
            );
        }
    }
}

#[test]
#[ignore]
fn print_default_metrics() {
    for lp in Loop::ALL {
        println!("{lp:?} LTI {:?}", measure(&lti(), lp));
        println!("{lp:?} NL  {:?}", measure(&nonlinear(), lp));
    }
}

/// Thesis settling times (Sec 4.4.1-4.4.2) for (LTI, nonlinear), s.
fn thesis_settling(lp: Loop) -> (f64, f64) {
    match lp {
        Loop::Surge => (4.0, 4.0),
        Loop::Sway => (3.0, 3.0),
        Loop::Heave => (3.5, 3.5),
        Loop::YawRate => (0.5, 3.0),
        Loop::Heading => (4.0, 4.0),
        // Sec 4.4.3: 40 s for the depth step (limited by w_max).
        Loop::Depth => (40.0, 40.0),
    }
}

fn check(lp: Loop) {
    let (t_lti, t_nl) = thesis_settling(lp);
    for (model, m, t) in [
        ("LTI", measure(&lti(), lp), t_lti),
        ("nonlinear", measure(&nonlinear(), lp), t_nl),
    ] {
        assert!(
            m.settling_time <= 1.25 * t,
            "{lp:?} {model}: settling {:.2} s > {:.2} s",
            m.settling_time,
            1.25 * t
        );
        assert!(
            m.overshoot <= 0.02,
            "{lp:?} {model}: overshoot {:.2} %",
            m.overshoot * 100.0
        );
    }
}

#[test]
fn surge_0_to_1_m_s_within_4_s() {
    check(Loop::Surge);
}

#[test]
fn sway_0_to_0_5_m_s_within_3_s() {
    check(Loop::Sway);
}

#[test]
fn heave_0_to_0_3_m_s_within_3_5_s() {
    check(Loop::Heave);
}

#[test]
fn yaw_rate_5_deg_s_within_0_5_s_lti_and_3_s_nonlinear() {
    check(Loop::YawRate);
}

#[test]
fn heading_30_deg_within_4_s_without_steady_state_error() {
    check(Loop::Heading);
    let target = 30f64.to_radians();
    for resp in [
        step_response(
            &lti(),
            &AutopilotGains::default(),
            Loop::Heading,
            target,
            30.0,
        ),
        step_response(
            &nonlinear(),
            &AutopilotGains::default(),
            Loop::Heading,
            target,
            30.0,
        ),
    ] {
        let e = resp.last().unwrap().1 - target;
        // Measured 0.013 deg (0.04 % of the step) after 30 s: the slow tail of the small
        // integral gain (docs/autopilots.md).
        assert!(
            e.abs() < 0.02f64.to_radians(),
            "steady-state error {:.4} deg",
            e.to_degrees()
        );
    }
}

#[test]
fn depth_step_of_10_m_without_overshoot() {
    check(Loop::Depth);
    for (model, m) in [
        ("LTI", measure(&lti(), Loop::Depth)),
        ("nonlinear", measure(&nonlinear(), Loop::Depth)),
    ] {
        // "Without overshoot": at most 2 cm past 10 m.
        assert!(
            m.overshoot * 10.0 <= 0.02,
            "{model}: {:.3} m past the target",
            m.overshoot * 10.0
        );
    }
    // The cascade limits the heave speed to depth_w_max < w_max = 0.5 m/s (Eq 4.15).
    let sim = nonlinear();
    let g = AutopilotGains::default();
    let mut ap = rov_oc::control::Autopilot::new(sim.plant.params(), g);
    let mut s = rov_oc::sim::State::at_rest(nalgebra::Vector6::zeros());
    let r = rov_oc::control::References {
        vertical: rov_oc::control::VerticalRef::Depth(10.0),
        ..Default::default()
    };
    let mut w_peak: f64 = 0.0;
    for _ in 0..4000 {
        let m = rov_oc::control::Measurement {
            eta: s.eta,
            nu: s.nu,
        };
        let cmd = ap.update(&r, &m, DT);
        sim.step(&mut s, &cmd);
        w_peak = w_peak.max(s.nu[2]);
    }
    assert!(w_peak <= g.depth_w_max * 1.02, "w peak {w_peak}");
}

fn heading_step_from(psi0: f64, target: f64) -> Vec<(f64, f64)> {
    let mut s0 = rov_oc::sim::State::at_rest(nalgebra::Vector6::zeros());
    s0.eta[5] = psi0;
    rov_oc::control::tuning::step_response_from(
        &nonlinear(),
        &AutopilotGains::default(),
        Loop::Heading,
        s0,
        target,
        10.0,
    )
}

#[test]
fn heading_steps_across_180_take_the_short_way() {
    for (from, to) in [(170.0f64, -170.0f64), (-170.0, 170.0), (179.0, -150.0)] {
        let resp = heading_step_from(from.to_radians(), to.to_radians());
        // The unwrapped heading moves monotonically the short way: by +-20 (or 31) deg.
        let short = rov_oc::vehicle::kinematics::wrap_pi((to - from).to_radians());
        let end = resp.last().unwrap().1 - from.to_radians();
        assert!(
            (end - short).abs() < 0.5f64.to_radians(),
            "{from} -> {to}: turned {:.1} deg",
            end.to_degrees()
        );
        let max_dev = resp
            .iter()
            .map(|p| (p.1 - from.to_radians()) * short.signum())
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            max_dev <= short.abs() * 1.02 + 1e-9,
            "{from} -> {to}: went past"
        );
        let min_dev = resp
            .iter()
            .map(|p| (p.1 - from.to_radians()) * short.signum())
            .fold(f64::INFINITY, f64::min);
        assert!(
            min_dev > -0.5f64.to_radians(),
            "{from} -> {to}: started the long way"
        );
    }
}

/// Fly the nonlinear model at 0.6 m/s for `t1` s on the heading reference `first`, then for
/// `t2` s on `second`, each `(planned, psi_ref)`: in planned-heading mode or not. The heading
/// (rad) at the end.
fn heading_after_a_change(first: (bool, f64), second: (bool, f64), t1: f64, t2: f64) -> f64 {
    use rov_oc::control::{Autopilot, Feedforward, Measurement, References, VerticalRef, YawRef};
    let sim = nonlinear();
    let mut ap = Autopilot::new(sim.plant.params(), AutopilotGains::default());
    let mut s = rov_oc::sim::State::at_rest(nalgebra::Vector6::zeros());
    s.nu[0] = 0.6;
    let steps = |t: f64| (t / DT).round() as usize;
    for (k, (planned, psi)) in std::iter::repeat_n(first, steps(t1))
        .chain(std::iter::repeat_n(second, steps(t2)))
        .enumerate()
    {
        let r = References {
            surge: 0.6,
            sway: None,
            yaw: YawRef::Heading(psi),
            vertical: VerticalRef::Depth(0.0),
        };
        let ff = Feedforward {
            planned,
            ..Feedforward::default()
        };
        let m = Measurement {
            eta: s.eta,
            nu: s.nu,
        };
        let cmd = ap.update_with_feedforward(&r, &m, DT, &ff);
        sim.step(&mut s, &cmd);
        assert!(s.eta[5].is_finite(), "step {k}");
    }
    s.eta[5]
}

/// docs/decisions.md, D126: a heading reference that jumps where the heading loop changes
/// between heading and planned-heading mode (Algorithm 3 handing back to a played trajectory,
/// or a trajectory ending into a line of sight) is followed like any heading step. The loop
/// used to load the jump's proportional moment into its integrator (`ki` 0.0126): -5.5 N m,
/// clamped to the loop's -4.2 N m, which holds the heading 15 deg short of a 20 deg jump for
/// minutes.
#[test]
fn a_heading_jump_at_a_change_of_yaw_mode_is_followed_without_an_offset() {
    let jump = 20f64.to_radians();
    for (from, to) in [(false, true), (true, false)] {
        let psi = heading_after_a_change((from, 0.0), (to, jump), 20.0, 30.0);
        assert!(
            (psi - jump).abs() < 0.5f64.to_radians(),
            "planned {from} -> {to}: {:.2} deg for 20",
            psi.to_degrees()
        );
    }
}
