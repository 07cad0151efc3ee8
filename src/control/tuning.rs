//! Step responses, their figures of merit, and the reproducible gain-tuning procedure.
//!
//! The thesis tuned its PIDs with MATLAB's auto-tuner and the Response Optimization Toolbox on
//! the LTI model, with the requirement of no overshoot (Sec 4.4, 4.4.1). The procedure here is the
//! open equivalent, deterministic and re-runnable (`cargo test --release --test autopilots --
//! --ignored tune --nocapture` prints the gains):
//!
//! 1. Plant: the thesis' LTI model ([`crate::vehicle::linear::LinearModel::thesis`], Case 2
//!    damping) with the simulator's 0.1 s thruster lag and 22 N limits, RK4 at `dt = 0.01 s`, the
//!    autopilot sampled at the same rate.
//! 2. Steps, from rest, one loop at a time, the other loops holding zero ([`step_response`]):
//!    surge 0 -> 1 m/s, sway 0 -> 0.5 m/s, heave 0 -> 0.3 m/s, yaw rate 0 -> 5 deg/s,
//!    heading 0 -> 30 deg, depth 0 -> 10 m (the thesis' test cases, Sec 4.4).
//! 3. Cost of a gain set ([`cost`]): 2 % settling time, plus `1000 (overshoot - 1 %)` when the
//!    overshoot exceeds 1 % (the thesis' "no overshoot" made numeric; 0.1 % for depth), plus
//!    penalties for a step that never settles and for a final error above 0.05 % of the step
//!    (the thesis' "no steady-state error").
//! 4. Search: Nelder-Mead ([`nelder_mead`]) over the logarithms of the gains - PI for surge, sway
//!    and heave; PID with setpoint weight `b` and `T_f = 0.02 s` for yaw rate; PID with
//!    `T_f = 0.05 s` for heading; P for the outer depth loop, after the heave loop is tuned - from
//!    the start points of [`start_point`], two rounds of `100 x dim` iterations, no randomness.
//! 5. Constraints beyond the LTI model: the same overshoot limit must hold on the nonlinear model
//!    (its penalties are added, its settling time is not minimized), because gains tuned on the
//!    LTI model alone overshoot on the nonlinear one (heave 8.5 %, yaw rate 35 %, heading 4.1 %:
//!    the nonlinear damping is mostly quadratic and nearly vanishes at low speed, where the Case 2
//!    fit is strongly damped); and `Kp <= 2 range / |step|` ([`kp_bound`]), so no loop degenerates
//!    into a bang-bang controller (unbounded, the search drives surge to `Kp ~ 1000 N s/m`);
//!    the depth loop's gain at most the bandwidth of the navigation's depth estimate
//!    ([`DEPTH_KP_MAX`]), so that flown on the EKF it does not chase the estimate's error.
//!
//! The result is committed as [`super::AutopilotGains::default`]; docs/autopilots.md lists the
//! numbers and the measured step responses on both models.

use super::autopilot::{Autopilot, AutopilotGains, Measurement, References, VerticalRef, YawRef};
use super::pid::PidGains;
use crate::sim::{Simulator, State};
use crate::vehicle::Plant;
use nalgebra::Vector6;

/// The loop a step response exercises.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loop {
    /// Surge speed `u` (m/s).
    Surge,
    /// Sway speed `v` (m/s).
    Sway,
    /// Heave speed `w` (m/s).
    Heave,
    /// Yaw rate `r` (rad/s).
    YawRate,
    /// Heading `psi` (rad).
    Heading,
    /// Depth `z` (m).
    Depth,
}

impl Loop {
    /// All loops, in tuning order (heave before depth).
    pub const ALL: [Loop; 6] = [
        Loop::Surge,
        Loop::Sway,
        Loop::Heave,
        Loop::YawRate,
        Loop::Heading,
        Loop::Depth,
    ];

    /// The thesis' test step of this loop (Sec 4.4): `(target, simulated duration)`.
    pub fn thesis_step(self) -> (f64, f64) {
        match self {
            Loop::Surge => (1.0, 15.0),
            Loop::Sway => (0.5, 12.0),
            Loop::Heave => (0.3, 12.0),
            Loop::YawRate => (5f64.to_radians(), 8.0),
            Loop::Heading => (30f64.to_radians(), 15.0),
            Loop::Depth => (10.0, 80.0),
        }
    }

    fn references(self, target: f64) -> References {
        let mut r = References {
            yaw: YawRef::Heading(0.0),
            ..References::default()
        };
        match self {
            Loop::Surge => r.surge = target,
            Loop::Sway => r.sway = Some(target),
            Loop::Heave => r.vertical = VerticalRef::Heave(target),
            Loop::YawRate => r.yaw = YawRef::Rate(target),
            Loop::Heading => r.yaw = YawRef::Heading(target),
            Loop::Depth => r.vertical = VerticalRef::Depth(target),
        }
        r
    }

    fn measure(self, s: &State) -> f64 {
        match self {
            Loop::Surge => s.nu[0],
            Loop::Sway => s.nu[1],
            Loop::Heave => s.nu[2],
            Loop::YawRate => s.nu[5],
            Loop::Heading => s.eta[5],
            Loop::Depth => s.eta[2],
        }
    }
}

/// Simulate a step of `lp` to `target` from `state0` for `duration` s and return `(t, y)` at
/// every step (`y` the loop's measured variable; heading is unwrapped relative to the start).
pub fn step_response_from<P: Plant>(
    sim: &Simulator<P>,
    gains: &AutopilotGains,
    lp: Loop,
    state0: State,
    target: f64,
    duration: f64,
) -> Vec<(f64, f64)> {
    let mut ap = Autopilot::new(sim.plant.params(), *gains);
    let refs = lp.references(target);
    let steps = (duration / sim.dt).round() as usize;
    let mut out = Vec::with_capacity(steps + 1);
    let mut s = state0;
    out.push((s.t, lp.measure(&s)));
    for _ in 0..steps {
        let m = Measurement {
            eta: s.eta,
            nu: s.nu,
        };
        let cmd = ap.update(&refs, &m, sim.dt);
        sim.step(&mut s, &cmd);
        let y = lp.measure(&s);
        let prev = out.last().map_or(y, |p| p.1);
        let y = if lp == Loop::Heading {
            prev + crate::vehicle::kinematics::wrap_pi(y - prev)
        } else {
            y
        };
        out.push((s.t, y));
    }
    out
}

/// [`step_response_from`] from rest at the origin, heading 0.
pub fn step_response<P: Plant>(
    sim: &Simulator<P>,
    gains: &AutopilotGains,
    lp: Loop,
    target: f64,
    duration: f64,
) -> Vec<(f64, f64)> {
    step_response_from(
        sim,
        gains,
        lp,
        State::at_rest(Vector6::zeros()),
        target,
        duration,
    )
}

/// Figures of merit of a step response.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepMetrics {
    /// 2 % settling time (s): the last time the response is outside `target +- 2 % |step|`;
    /// infinite if it is outside at the end.
    pub settling_time: f64,
    /// Overshoot as a fraction of the step (0 if none).
    pub overshoot: f64,
    /// 10-90 % rise time (s); infinite if 90 % is never reached.
    pub rise_time: f64,
    /// `y(end) - target`.
    pub final_error: f64,
}

/// Figures of merit of `resp` for a step from `resp[0].1` to `target`.
pub fn metrics(resp: &[(f64, f64)], target: f64) -> StepMetrics {
    let y0 = resp.first().map_or(0.0, |p| p.1);
    let step = target - y0;
    let band = 0.02 * step.abs();
    let sign = step.signum();
    let mut settling = 0.0;
    let mut peak = 0.0f64;
    let (mut t10, mut t90) = (None, None);
    for &(t, y) in resp {
        if (y - target).abs() > band {
            settling = t;
        }
        peak = peak.max(sign * (y - target));
        let frac = (y - y0) / step;
        if t10.is_none() && frac >= 0.1 {
            t10 = Some(t);
        }
        if t90.is_none() && frac >= 0.9 {
            t90 = Some(t);
        }
    }
    let last = resp.last().map_or(y0, |p| p.1);
    if (last - target).abs() > band {
        settling = f64::INFINITY;
    }
    StepMetrics {
        settling_time: settling,
        overshoot: peak / step.abs(),
        rise_time: match (t10, t90) {
            (Some(a), Some(b)) => b - a,
            _ => f64::INFINITY,
        },
        final_error: last - target,
    }
}

/// Overshoot allowed by the tuning for `lp`: 1 % of the step, 0.1 % (1 cm) for the 10 m depth
/// step, which the thesis requires to be reached without overshoot.
pub fn overshoot_allowance(lp: Loop) -> f64 {
    match lp {
        Loop::Depth => 0.001,
        _ => 0.01,
    }
}

/// Tuning cost of a step response: settling time plus penalties for overshoot beyond
/// `allowance`, for not settling, and for a final error above 0.05 % of the step at the end of
/// the run (a slow integral tail, which the settling band alone would accept).
pub fn cost(m: &StepMetrics, duration: f64, step: f64, allowance: f64) -> f64 {
    let ts = if m.settling_time.is_finite() {
        m.settling_time
    } else {
        duration + 10.0 * (m.final_error / step).abs()
    };
    ts + 1000.0 * (m.overshoot - allowance).max(0.0)
        + 1000.0 * ((m.final_error / step).abs() - 0.0005).max(0.0)
}

/// Deterministic Nelder-Mead minimization of `f` from `x0` with initial simplex steps `step`,
/// standard coefficients (reflection 1, expansion 2, contraction 0.5, shrink 0.5).
pub fn nelder_mead(
    f: impl Fn(&[f64]) -> f64,
    x0: &[f64],
    step: f64,
    iterations: usize,
) -> (Vec<f64>, f64) {
    let n = x0.len();
    let mut pts: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    pts.push((x0.to_vec(), f(x0)));
    for i in 0..n {
        let mut x = x0.to_vec();
        x[i] += step;
        let fx = f(&x);
        pts.push((x, fx));
    }
    let lin = |a: &[f64], b: &[f64], t: f64| -> Vec<f64> {
        a.iter().zip(b).map(|(a, b)| a + t * (b - a)).collect()
    };
    for _ in 0..iterations {
        pts.sort_by(|a, b| a.1.total_cmp(&b.1));
        let mut c = vec![0.0; n];
        for p in &pts[..n] {
            for (ci, xi) in c.iter_mut().zip(&p.0) {
                *ci += xi / n as f64;
            }
        }
        let worst = pts[n].clone();
        let xr = lin(&c, &worst.0, -1.0);
        let fr = f(&xr);
        if fr < pts[0].1 {
            let xe = lin(&c, &worst.0, -2.0);
            let fe = f(&xe);
            pts[n] = if fe < fr { (xe, fe) } else { (xr, fr) };
        } else if fr < pts[n - 1].1 {
            pts[n] = (xr, fr);
        } else {
            let xc = lin(&c, &worst.0, 0.5);
            let fc = f(&xc);
            if fc < worst.1 {
                pts[n] = (xc, fc);
            } else {
                let best = pts[0].0.clone();
                for p in pts.iter_mut().skip(1) {
                    p.0 = lin(&best, &p.0, 0.5);
                    p.1 = f(&p.0);
                }
            }
        }
    }
    pts.sort_by(|a, b| a.1.total_cmp(&b.1));
    pts.swap_remove(0)
}

/// The start point of the search for `lp`, in the search coordinates of [`apply`]: log gains
/// (and, for the yaw-rate loop, `[ln Kp, ln Ki, b, ln Kd]` with `T_f = 0.02 s`). Round numbers of the right order from the
/// LTI mass and damping (Eq 2.45); a rule of thumb, not a result.
pub fn start_point(lp: Loop) -> Vec<f64> {
    match lp {
        Loop::Surge | Loop::Heave => vec![30f64.ln(), 20f64.ln()],
        Loop::Sway => vec![30f64.ln(), 30f64.ln()],
        Loop::YawRate => vec![10f64.ln(), 20f64.ln(), 0.5, 0.1f64.ln()],
        Loop::Heading => vec![4f64.ln(), 0.5f64.ln(), 2f64.ln()],
        Loop::Depth => vec![0.3f64.ln()],
    }
}

/// Largest gain of the outer depth loop (1/s): the bandwidth of the navigation filter's depth
/// estimate with the default `[nav]` ([`crate::nav::NavConfig::depth_bandwidth`], 0.42 rad/s
/// at 10 Hz). The depth estimate wanders by about 1 cm within that bandwidth; a faster loop
/// follows the wander instead of the depth (measured on map 1 flown on the EKF: 1.217 1/s,
/// the gain the settling-time search picks without this bound, costs 4.4 % more energy than
/// on the true state, 0.4 1/s 1.2 %; docs/autopilots.md).
pub const DEPTH_KP_MAX: f64 = 0.4;

/// Largest proportional gain the search accepts without penalty: the P action alone just spans
/// the loop's output range at the test step, `range / |step|`. Above it the loop behaves as a
/// bang-bang controller, which would amplify sensor noise on the real vehicle. For the depth
/// loop, whose output limit is hit on any large step anyway, [`DEPTH_KP_MAX`].
pub fn kp_bound(lp: Loop, p: &crate::vehicle::VehicleParams, depth_w_max: f64) -> Option<f64> {
    use super::distribution::{Allocator, Dof};
    let full = |dof| Allocator::new(&p.thrusters).max_force(dof);
    let (target, _) = lp.thesis_step();
    let range = match lp {
        Loop::Surge => full(Dof::Surge),
        Loop::Sway => full(Dof::Sway),
        Loop::Heave => full(Dof::Heave),
        Loop::YawRate | Loop::Heading => full(Dof::Yaw),
        Loop::Depth => {
            let _ = depth_w_max;
            return Some(DEPTH_KP_MAX);
        }
    };
    Some(2.0 * range / target.abs())
}

/// Write the search vector `x` of `lp` into `gains` (see [`start_point`]).
pub fn apply(gains: &mut AutopilotGains, lp: Loop, x: &[f64]) {
    let e = |i: usize| x[i].exp();
    match lp {
        Loop::Surge => gains.surge = PidGains::pi(e(0), e(1)),
        Loop::Sway => gains.sway = PidGains::pi(e(0), e(1)),
        Loop::Heave => gains.heave = PidGains::pi(e(0), e(1)),
        Loop::YawRate => {
            gains.yaw_rate =
                PidGains::pid(e(0), e(1), e(3), 0.02).with_setpoint_weight(x[2].clamp(0.0, 1.0))
        }
        Loop::Heading => gains.heading = PidGains::pid(e(0), e(1), e(2), 0.05),
        Loop::Depth => gains.depth = PidGains::pi(e(0), 0.0),
    }
}

fn kp_of(g: &AutopilotGains, lp: Loop) -> f64 {
    match lp {
        Loop::Surge => g.surge.kp,
        Loop::Sway => g.sway.kp,
        Loop::Heave => g.heave.kp,
        Loop::YawRate => g.yaw_rate.kp,
        Loop::Heading => g.heading.kp,
        Loop::Depth => g.depth.kp,
    }
}

/// Tune every loop on `sim` (the LTI model for the committed defaults) by the procedure of the
/// module docs, starting from `base` (whose `depth_w_max` is kept). If `check` is given (the
/// nonlinear model for the committed defaults), the overshoot and non-settling penalties of its
/// step response are added, so the gains also meet the overshoot limit there; the settling time
/// that is minimized is always `sim`'s. Returns the gains and, per loop, the cost reached.
pub fn tune<P: Plant, Q: Plant>(
    sim: &Simulator<P>,
    check: Option<&Simulator<Q>>,
    base: AutopilotGains,
) -> (AutopilotGains, Vec<f64>) {
    let mut gains = base;
    let mut costs = Vec::new();
    for lp in Loop::ALL {
        let (target, duration) = lp.thesis_step();
        let allow = overshoot_allowance(lp);
        let bound = kp_bound(lp, sim.plant.params(), base.depth_w_max);
        let eval = |x: &[f64]| {
            let mut g = gains;
            apply(&mut g, lp, x);
            let resp = step_response(sim, &g, lp, target, duration);
            let mut c = cost(&metrics(&resp, target), duration, target, allow);
            if let Some(chk) = check {
                let m = metrics(&step_response(chk, &g, lp, target, duration), target);
                let pen = cost(&m, duration, target, allow);
                // Only the penalties of the check model count, not its settling time.
                let ts = if m.settling_time.is_finite() {
                    m.settling_time
                } else {
                    0.0
                };
                c += pen - ts;
            }
            if let Some(kmax) = bound {
                c += 100.0 * (kp_of(&g, lp) / kmax - 1.0).max(0.0);
            }
            c
        };
        let x0 = start_point(lp);
        // Two rounds: Nelder-Mead restarted from its own result escapes a collapsed simplex.
        let (x, _) = nelder_mead(eval, &x0, 0.7, 100 * x0.len());
        let (x, c) = nelder_mead(eval, &x, 0.3, 100 * x0.len());
        apply(&mut gains, lp, &x);
        costs.push(c);
    }
    (gains, costs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn metrics_of_a_first_order_response() {
        let resp: Vec<(f64, f64)> = (0..=1000)
            .map(|k| {
                let t = k as f64 * 0.01;
                (t, 1.0 - (-t).exp())
            })
            .collect();
        let m = metrics(&resp, 1.0);
        assert!((m.settling_time - 3.91).abs() < 0.02, "{m:?}");
        assert_eq!(m.overshoot, 0.0);
        assert!((m.rise_time - (0.9f64.ln() - 0.1f64.ln())).abs() < 0.02);
    }

    #[test]
    fn the_depth_loop_is_no_faster_than_the_depth_estimate() {
        let bw = crate::nav::NavConfig::default().depth_bandwidth(0.1);
        assert!((bw - 0.42).abs() < 0.01, "{bw}");
        assert!(DEPTH_KP_MAX <= bw);
        assert!(AutopilotGains::default().depth.kp <= DEPTH_KP_MAX);
    }

    #[test]
    fn nelder_mead_finds_a_quadratic_minimum() {
        let (x, f) = nelder_mead(
            |x: &[f64]| (x[0] - 1.0).powi(2) + 3.0 * (x[1] + 2.0).powi(2),
            &[0.0, 0.0],
            0.5,
            200,
        );
        assert!(f < 1e-10 && (x[0] - 1.0).abs() < 1e-4 && (x[1] + 2.0).abs() < 1e-4);
    }
}
