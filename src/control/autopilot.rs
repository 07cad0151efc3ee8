//! The autopilots of Sec 4.4: surge, sway and heave speed, yaw rate (Sec 4.4.1), the single-loop
//! heading controller (Sec 4.4.2) and the cascaded depth controller (Sec 4.4.3), feeding the force
//! distribution law ([`super::distribution`]).
//!
//! Loop structure (one [`Pid`] each, Eq 4.16):
//!
//! | loop | reference | measurement | output |
//! |------|-----------|-------------|--------|
//! | surge speed | `u_ref` | `u` | surge force `X` |
//! | sway speed | `v_ref` | `v` | sway force `Y` (T3) |
//! | heave speed | `w_ref` | `w` | heave force `Z` (T4) |
//! | yaw rate | `r_ref` | `r` | yaw moment `N` |
//! | heading (single loop, Fig 4.19) | `psi_ref` | `psi` (error wrapped to `(-pi, pi]`) | yaw moment `N` |
//! | depth (outer, Fig 4.21) | `z_ref` | `z` | `w_ref`, limited to `+-w_max` |
//!
//! The thesis chose the single-loop heading controller because the cascade over the yaw-rate loop
//! left a steady-state error and overshot for large steps (Sec 4.4.2); the same choice is made here.
//!
//! ## Order of evaluation and anti-windup
//!
//! Each sample runs sway, heave/depth, then yaw, then surge, and each loop's limits are the range
//! of its force that the thrusters still give after the loops before it
//! ([`super::distribution::Distribution::range`]). On the DST-R-100-4 the yaw loop's limits are the
//! yaw authority left by the thruster weight (`d Gamma T_max`, Eq 4.17-4.18) shifted by the
//! lateral thruster's yaw moment `h T3`, which the forward pair cancels; the surge loop's limits
//! are what the forward pair has left after the yaw differential (`2 (T_max - |delta|)`). Each
//! loop therefore knows its true output limit, and conditional integration prevents windup when
//! a higher-priority loop uses the thrust (yaw before surge, see [`super::distribution`]).
//!
//! ## Mode switches
//!
//! [`YawRef`] selects heading or yaw-rate control and [`VerticalRef`] depth or heave-speed
//! control at every sample. Switching between loops is bumpless: the loop taking over is
//! initialized so that its first output equals the last output of the loop it replaces
//! ([`Pid::initialize`]), without the feed-forward of a planned trajectory that starts or ends
//! (docs/decisions.md, D52).
//!
//! A heading and a planned heading ([`Feedforward::planned`]) are one loop, the heading loop,
//! on two frames of its measurement: a change between them keeps the loop's integral (its
//! estimate of the steady yaw disturbance) and re-primes only its derivative's filter
//! ([`Pid::rebase`]; docs/decisions.md, D126). Loading the last output instead would load the
//! proportional term of the old error into the integrator whenever the heading reference jumps
//! at the change (Algorithm 3 handing back to a played trajectory, an entry that starts off the
//! heading flown), and with the heading loop's `ki` of about 0.01 the integrator holds such a
//! moment as a heading offset for minutes (12-14 deg after a detour in the traced missions).
//! Where a planned trajectory starts whose feed-forward is the plant's own
//! ([`Feedforward::restart`], WPG-OC's final leg), the integral is cleared instead: what it
//! gathered before is the sum of earlier transients, not a disturbance of that plant, and held
//! the final leg 3.5 deg off its plan (docs/decisions.md, D155).
//!
//! ## Cost
//!
//! [`Autopilot::update`] allocates nothing; the autopilot is `Copy` (hence `Clone + Send + Sync`)
//! and [`Autopilot::reset`] only clears a few numbers, so an optimal-control solver can simulate it
//! in closed loop thousands of times.

use super::distribution::{
    valid_gamma, with_distribution, Allocator, Distribution, Dof, Forces, GAMMA_UNRESTRICTED,
};
use super::pid::{Pid, PidGains};
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::thrusters::Thrusts;
use crate::vehicle::VehicleParams;
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

/// Gains of every autopilot loop, serde-serializable with tuned defaults.
///
/// The defaults come from the reproducible tuning procedure of [`super::tuning`] on the LTI model
/// (docs/autopilots.md gives the procedure and the measured step responses on both models).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct AutopilotGains {
    /// Surge speed loop: `u` (m/s) -> `X` (N).
    pub surge: PidGains,
    /// Sway speed loop: `v` (m/s) -> `Y` (N).
    pub sway: PidGains,
    /// Heave speed loop: `w` (m/s) -> `Z` (N).
    pub heave: PidGains,
    /// Yaw rate loop: `r` (rad/s) -> `N` (N m).
    pub yaw_rate: PidGains,
    /// Single-loop heading controller: `psi` (rad) -> `N` (N m).
    pub heading: PidGains,
    /// Outer depth loop of the cascade: `z` (m) -> `w_ref` (m/s).
    pub depth: PidGains,
    /// Limit of the depth loop's heave-speed reference (m/s), below `w_max = 0.5` (Eq 4.15) so the
    /// heave loop keeps some authority.
    pub depth_w_max: f64,
}

impl Default for AutopilotGains {
    /// The tuned gains (procedure: [`super::tuning`]; figures: docs/autopilots.md), rounded to
    /// four significant digits; the depth loop's at its bound [`super::tuning::DEPTH_KP_MAX`].
    fn default() -> Self {
        Self {
            surge: PidGains::pi(86.72, 97.05),
            sway: PidGains::pi(85.29, 191.4),
            heave: PidGains::pi(145.4, 161.1),
            yaw_rate: PidGains::pid(33.61, 221.6, 1.115, 0.02).with_setpoint_weight(0.0),
            heading: PidGains::pid(15.76, 0.01255, 3.618, 0.05),
            depth: PidGains::pi(0.4, 0.0),
            depth_w_max: 0.4,
        }
    }
}

impl AutopilotGains {
    /// `Some(field)` naming the first invalid gain (negative or not finite), else `None`.
    pub fn invalid_field(&self) -> Option<String> {
        for (name, g) in [
            ("surge", &self.surge),
            ("sway", &self.sway),
            ("heave", &self.heave),
            ("yaw_rate", &self.yaw_rate),
            ("heading", &self.heading),
            ("depth", &self.depth),
        ] {
            if let Some(f) = g.invalid_field() {
                return Some(format!("{name}.{f}"));
            }
        }
        if !(self.depth_w_max.is_finite() && self.depth_w_max > 0.0) {
            return Some("depth_w_max".into());
        }
        None
    }
}

/// Yaw reference: a heading (single-loop heading controller) or a yaw rate.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum YawRef {
    /// Heading `psi_ref` (rad, NED; any value, the error is wrapped).
    Heading(f64),
    /// Yaw rate `r_ref` (rad/s).
    Rate(f64),
}

/// Vertical reference: a depth (cascaded depth controller) or a heave speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum VerticalRef {
    /// Depth `z_ref` (m, NED, positive down).
    Depth(f64),
    /// Heave speed `w_ref` (m/s, body, positive down).
    Heave(f64),
}

/// References for one control step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct References {
    /// Surge speed `u_ref` (m/s).
    pub surge: f64,
    /// Sway speed `v_ref` (m/s), or `None` to leave the lateral thruster idle (T3 = 0).
    ///
    /// The thesis' guidance uses only the forward thrusters and the vertical one: the lateral
    /// thruster is "combined with forward thrusters only for producing sway speed" (Sec 4.4.1).
    /// Holding `v_ref = 0` instead would cancel every sideslip, including the drift of an ocean
    /// current that Figs 5.24-5.28 show, and spend energy doing so.
    pub sway: Option<f64>,
    /// Heading or yaw rate.
    pub yaw: YawRef,
    /// Depth or heave speed.
    pub vertical: VerticalRef,
}

impl Default for References {
    /// At rest: zero surge speed, lateral thruster idle, zero yaw rate, zero heave speed.
    fn default() -> Self {
        Self {
            surge: 0.0,
            sway: None,
            yaw: YawRef::Rate(0.0),
            vertical: VerticalRef::Heave(0.0),
        }
    }
}

/// What the autopilot measures: `eta = [x y z phi theta psi]` and `nu = [u v w p q r]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measurement {
    /// Position and attitude (NED, rad).
    pub eta: Vector6<f64>,
    /// Body velocities.
    pub nu: Vector6<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum YawMode {
    Heading,
    /// Heading along a planned trajectory: the loop acts on `psi - psi_ref(t)`.
    Planned,
    Rate,
}

/// The feed-forward of a planned trajectory ([`Autopilot::update_with_feedforward`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Feedforward {
    /// Forces added to the loops' outputs.
    pub forces: Forces,
    /// The heading reference is a planned, smooth `psi_ref(t)`: the heading loop then acts on
    /// the deviation `psi - psi_ref` (setpoint 0), so its derivative term, which acts on the
    /// measurement, damps `r - r_ref` instead of fighting the planned turn rate with `-Kd r`.
    pub planned: bool,
    /// A planned trajectory whose feed-forward is the plant's own starts at this sample (WPG-OC's
    /// final leg): the heading loop's integral, gathered on what was flown before, is cleared
    /// (module docs, "Mode switches"; docs/decisions.md, D155).
    pub restart: bool,
}

/// The autopilots of Sec 4.4 with the force distribution law.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Autopilot {
    loops: Loops,
    alloc: Allocator,
}

/// The loops and their state: everything of the autopilots but the distribution, so that
/// [`Loops::run`] is compiled for each kind of [`Distribution`].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Loops {
    gains: AutopilotGains,
    gamma: f64,
    surge: Pid,
    sway: Pid,
    heave: Pid,
    yaw_rate: Pid,
    heading: Pid,
    depth: Pid,
    yaw_mode: Option<YawMode>,
    depth_active: bool,
    forces: Forces,
    /// The yaw moment of the last update's feed-forward (N m): not the yaw loop's own output.
    feedforward_n: f64,
    w_ref: f64,
}

impl Autopilot {
    /// Autopilots for the vehicle `p` (its thruster layout) with `gains`, thruster weight
    /// `Gamma = 2` (unrestricted, Eq 4.18).
    pub fn new(p: &VehicleParams, gains: AutopilotGains) -> Self {
        let alloc = Allocator::new(&p.thrusters);
        let pid = |g, dof| {
            let (lo, hi) = alloc.range_alone(dof, GAMMA_UNRESTRICTED);
            Pid::new(g, lo, hi)
        };
        let loops = Loops {
            gains,
            gamma: GAMMA_UNRESTRICTED,
            surge: pid(gains.surge, Dof::Surge),
            sway: pid(gains.sway, Dof::Sway),
            heave: pid(gains.heave, Dof::Heave),
            yaw_rate: pid(gains.yaw_rate, Dof::Yaw),
            heading: pid(gains.heading, Dof::Yaw).angular(),
            depth: Pid::new(gains.depth, -gains.depth_w_max, gains.depth_w_max),
            yaw_mode: None,
            depth_active: false,
            forces: Forces::default(),
            feedforward_n: 0.0,
            w_ref: 0.0,
        };
        Self { loops, alloc }
    }

    /// The same autopilot with thruster weight `gamma` (Eq 4.17-4.18); invalid values
    /// (outside `0 < Gamma <= 2`) are rejected with `None`.
    pub fn with_thruster_weight(mut self, gamma: f64) -> Option<Self> {
        if !valid_gamma(gamma) {
            return None;
        }
        self.loops.gamma = gamma;
        Some(self)
    }

    /// The thruster weight `Gamma`.
    pub fn thruster_weight(&self) -> f64 {
        self.loops.gamma
    }

    /// The force distribution.
    pub fn allocator(&self) -> &Allocator {
        &self.alloc
    }

    /// The gains.
    pub fn gains(&self) -> &AutopilotGains {
        &self.loops.gains
    }

    /// The forces commanded at the last update (after the distribution limits).
    pub fn forces(&self) -> Forces {
        self.loops.forces
    }

    /// The heave-speed reference used at the last update (from the depth loop in depth mode).
    pub fn heave_reference(&self) -> f64 {
        self.loops.w_ref
    }

    /// Start as if already cruising at surge speed `u` with surge force `x_trim` (N): the surge
    /// loop's integral is set so that its first output for `u_ref = u` is `x_trim` (bumpless,
    /// [`Pid::initialize`]). Without it a fresh autopilot commands no thrust at the first step
    /// and a vehicle that starts at speed decelerates.
    pub fn start_cruising(&mut self, u: f64, x_trim: f64) {
        self.loops.surge.initialize(u, u, x_trim);
    }

    /// Clear every loop's state (integrals, filters, modes).
    pub fn reset(&mut self) {
        let l = &mut self.loops;
        for c in [
            &mut l.surge,
            &mut l.sway,
            &mut l.heave,
            &mut l.yaw_rate,
            &mut l.heading,
            &mut l.depth,
        ] {
            c.reset();
        }
        l.yaw_mode = None;
        l.depth_active = false;
        l.forces = Forces::default();
        l.feedforward_n = 0.0;
        l.w_ref = 0.0;
    }

    /// One control step of length `dt` (s): references and measurement to thrust commands
    /// (N, one per thruster of the layout), each within its thruster's limits.
    pub fn update(&mut self, r: &References, m: &Measurement, dt: f64) -> Thrusts {
        self.update_with_feedforward(r, m, dt, &Feedforward::default())
    }

    /// [`Self::update`] with feed-forward forces `ff` added to each loop's feedback output
    /// (the forces of a planned thrust trajectory, so the loops only correct deviations from
    /// it). Each loop's output limits are shifted by its feed-forward, so the total stays
    /// within the thruster limits and conditional integration still prevents windup.
    pub fn update_with_feedforward(
        &mut self,
        r: &References,
        m: &Measurement,
        dt: f64,
        feedforward: &Feedforward,
    ) -> Thrusts {
        let loops = &mut self.loops;
        with_distribution!(&self.alloc, d => loops.run(d, r, m, dt, feedforward))
    }
}

impl Loops {
    /// [`Autopilot::update_with_feedforward`] with the distribution `d`.
    fn run<D: Distribution>(
        &mut self,
        d: &D,
        r: &References,
        m: &Measurement,
        dt: f64,
        feedforward: &Feedforward,
    ) -> Thrusts {
        let ff = &feedforward.forces;
        let (eta, nu) = (&m.eta, &m.nu);
        let mut a = d.start();
        // Sway: the sway force, or the lateral thrusters idle.
        let y = match r.sway {
            Some(v) => {
                let (lo, hi) = d.range(&a, Dof::Sway, self.gamma);
                self.sway.set_limits(lo - ff.y, hi - ff.y);
                self.sway.update(v, nu[1], dt) + ff.y
            }
            None => {
                self.sway.reset();
                0.0
            }
        };
        d.set(&mut a, Dof::Sway, y);
        // Vertical: heave speed, or depth cascade -> heave speed.
        let w_ref = match r.vertical {
            VerticalRef::Heave(w) => {
                self.depth_active = false;
                w
            }
            VerticalRef::Depth(z) => {
                if !self.depth_active {
                    self.depth.initialize(z, eta[2], nu[2]);
                    self.depth_active = true;
                }
                self.depth.update(z, eta[2], dt)
            }
        };
        self.w_ref = w_ref;
        let (lo, hi) = d.range(&a, Dof::Heave, self.gamma);
        self.heave.set_limits(lo - ff.z, hi - ff.z);
        let z = self.heave.update(w_ref, nu[2], dt) + ff.z;
        d.set(&mut a, Dof::Heave, z);
        // Yaw: what the thrusters have left after sway (on the DST-R-100-4 the forward pair's
        // authority, shifted by the lateral thruster's moment).
        let (lo, hi) = d.range(&a, Dof::Yaw, self.gamma);
        let (mode, pid, sp, meas) = match r.yaw {
            YawRef::Heading(psi) if feedforward.planned => (
                YawMode::Planned,
                &mut self.heading,
                0.0,
                wrap_pi(eta[5] - psi),
            ),
            YawRef::Heading(psi) => (YawMode::Heading, &mut self.heading, psi, eta[5]),
            YawRef::Rate(rr) => (YawMode::Rate, &mut self.yaw_rate, rr, nu[5]),
        };
        pid.set_limits(lo - ff.n, hi - ff.n);
        let last = self.forces.n - self.feedforward_n;
        enter_yaw_mode(
            pid,
            (self.yaw_mode, mode),
            (sp, meas),
            last,
            feedforward.restart,
        );
        self.yaw_mode = Some(mode);
        let n = pid.update(sp, meas, dt) + ff.n;
        d.set(&mut a, Dof::Yaw, n);
        // Surge: what the thrusters have left after the yaw moment.
        let (lo, hi) = d.range(&a, Dof::Surge, self.gamma);
        self.surge.set_limits(lo - ff.x, hi - ff.x);
        let x = self.surge.update(r.surge, nu[0], dt) + ff.x;
        d.set(&mut a, Dof::Surge, x);
        self.forces = Forces { x, y, z, n };
        self.feedforward_n = ff.n;
        d.thrusts(&a, self.gamma)
    }
}

/// The yaw loop `pid` entering `mode` from `old` (module docs, "Mode switches"), at its setpoint
/// and measurement `(sp, meas)`, the loops' last yaw moment without feed-forward `last`: between
/// a heading and a planned heading the loop stays the same and keeps its integral; from the
/// yaw-rate loop the heading loop takes over bumplessly, the feed-forward not loaded into it;
/// and where a `restart`ed planned trajectory starts, the integral is cleared
/// (docs/decisions.md, D155).
fn enter_yaw_mode(
    pid: &mut Pid,
    (old, mode): (Option<YawMode>, YawMode),
    (sp, meas): (f64, f64),
    last: f64,
    restart: bool,
) {
    if old != Some(mode) {
        match old {
            Some(old) if (old == YawMode::Rate) == (mode == YawMode::Rate) => pid.rebase(meas),
            Some(_) => pid.initialize(sp, meas, last),
            None => pid.reset(),
        }
    }
    if restart && mode == YawMode::Planned {
        pid.clear_integral();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_send_sync_clone<T: Send + Sync + Clone>() {}

    #[test]
    fn autopilot_is_send_sync_clone() {
        assert_send_sync_clone::<Autopilot>();
    }

    #[test]
    fn at_rest_with_zero_references_commands_nothing() {
        let p = VehicleParams::dst_r100_4();
        let mut a = Autopilot::new(&p, AutopilotGains::default());
        let m = Measurement {
            eta: Vector6::zeros(),
            nu: Vector6::zeros(),
        };
        assert_eq!(*a.update(&References::default(), &m, 0.01), [0.0; 4]);
    }

    /// D52: a planned trajectory that ends with a yaw moment in its feed-forward leaves none in
    /// the heading loop: on the heading with no error the loop then commands nothing (it used
    /// to hold the feed-forward's 2 N m in its integrator, a heading offset of about 7 deg).
    #[test]
    fn a_planned_trajectory_that_ends_leaves_no_yaw_moment_in_the_heading_loop() {
        let p = VehicleParams::dst_r100_4();
        let mut a = Autopilot::new(&p, AutopilotGains::default());
        let m = Measurement {
            eta: Vector6::zeros(),
            nu: Vector6::zeros(),
        };
        let r = References {
            surge: 0.0,
            sway: None,
            yaw: YawRef::Heading(0.0),
            vertical: VerticalRef::Depth(0.0),
        };
        let ff = Feedforward {
            forces: Forces {
                n: 2.0,
                ..Forces::default()
            },
            planned: true,
            restart: false,
        };
        a.update_with_feedforward(&r, &m, 0.01, &ff);
        assert!((a.forces().n - 2.0).abs() < 1e-9, "{:?}", a.forces());
        a.update(&r, &m, 0.01);
        assert!(a.forces().n.abs() < 1e-9, "{:?}", a.forces());
    }

    /// D155: a planned trajectory that starts with `restart` clears the heading loop's integral
    /// (here 0.13 N m gathered over 100 s at 0.1 rad of heading error); without it the
    /// integral is kept into the planned heading (D126).
    #[test]
    fn a_restarted_planned_trajectory_starts_with_no_heading_integral() {
        let p = VehicleParams::dst_r100_4();
        let at_rest = Measurement {
            eta: Vector6::zeros(),
            nu: Vector6::zeros(),
        };
        let heading = |psi| References {
            surge: 0.0,
            sway: None,
            yaw: YawRef::Heading(psi),
            vertical: VerticalRef::Depth(0.0),
        };
        let planned_n = |restart| {
            let mut a = Autopilot::new(&p, AutopilotGains::default());
            for _ in 0..10_000 {
                a.update(&heading(0.1), &at_rest, 0.01);
            }
            let ff = Feedforward {
                planned: true,
                restart,
                ..Feedforward::default()
            };
            a.update_with_feedforward(&heading(0.0), &at_rest, 0.01, &ff);
            let first = a.forces().n;
            let ff = Feedforward {
                restart: false,
                ..ff
            };
            a.update_with_feedforward(&heading(0.0), &at_rest, 0.01, &ff);
            (first, a.forces().n)
        };
        let ki = AutopilotGains::default().heading.ki;
        let (kept, _) = planned_n(false);
        assert!((kept - ki * 0.1 * 100.0).abs() < 0.01, "{kept} N m kept");
        let (first, next) = planned_n(true);
        assert!(
            first.abs() < 1e-9 && next.abs() < 1e-9,
            "{first}, {next} N m"
        );
    }

    #[test]
    fn commands_stay_within_thrust_limits() {
        let p = VehicleParams::dst_r100_4();
        let mut a = Autopilot::new(&p, AutopilotGains::default());
        let m = Measurement {
            eta: Vector6::zeros(),
            nu: Vector6::zeros(),
        };
        let r = References {
            surge: 5.0,
            sway: Some(-3.0),
            yaw: YawRef::Heading(3.0),
            vertical: VerticalRef::Depth(50.0),
        };
        for _ in 0..100 {
            let t = a.update(&r, &m, 0.01);
            assert!(t.iter().all(|v| v.abs() <= 22.0 + 1e-9), "{t:?}");
        }
    }

    #[test]
    fn feedforward_passes_through_when_the_references_are_met() {
        let p = VehicleParams::dst_r100_4();
        let mut a = Autopilot::new(&p, AutopilotGains::default());
        let m = Measurement {
            eta: Vector6::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.3),
            nu: Vector6::new(0.6, 0.05, 0.0, 0.0, 0.0, 0.0),
        };
        let r = References {
            surge: 0.6,
            sway: Some(0.05),
            yaw: YawRef::Heading(0.3),
            vertical: VerticalRef::Heave(0.0),
        };
        let ff = Forces {
            x: 18.0,
            y: 2.0,
            z: -1.0,
            n: 0.4,
        };
        let mut planned = |forces| {
            a.update_with_feedforward(
                &r,
                &m,
                0.05,
                &Feedforward {
                    forces,
                    planned: true,
                    restart: false,
                },
            )
        };
        let t = planned(ff);
        let tau = p.thrusters.all().tau(&t);
        for (got, want) in [
            (tau[0], ff.x),
            (tau[1], ff.y),
            (tau[2], ff.z),
            (tau[5], ff.n),
        ] {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        // Saturated feed-forward stays within the thruster limits.
        let t = planned(Forces {
            x: 60.0,
            y: 30.0,
            z: -30.0,
            n: 5.0,
        });
        assert!(t.iter().all(|v| v.abs() <= 22.0 + 1e-9), "{t:?}");
    }

    /// The same loops drive any layout: on a layout whose lateral thruster is split in two
    /// alike halves (the general distribution), the commands stay within the limits and make
    /// the forces the loops asked for.
    #[test]
    fn the_loops_drive_a_layout_of_another_count() {
        let mut p = VehicleParams::dst_r100_4();
        let mut units = p.thrusters.units().to_vec();
        let mut half = units[2].clone();
        half.forward_max = 11.0;
        half.reverse_max = 11.0;
        units.splice(2..3, [half.clone(), half]);
        p.thrusters =
            crate::vehicle::thrusters::ThrusterLayout::new(units, p.thrusters.xi()).unwrap();
        let mut a = Autopilot::new(&p, AutopilotGains::default());
        assert!(matches!(a.allocator(), Allocator::General(_)));
        let m = Measurement {
            eta: Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.3),
            nu: Vector6::new(0.4, 0.02, 0.0, 0.0, 0.0, 0.05),
        };
        let r = References {
            surge: 0.9,
            sway: Some(-0.1),
            yaw: YawRef::Heading(-0.4),
            vertical: VerticalRef::Depth(4.0),
        };
        for _ in 0..50 {
            let t = a.update(&r, &m, 0.05);
            assert_eq!(t.len(), 5);
            let tau = p.thrusters.all().tau(&t);
            let f = a.forces();
            for (got, want) in [(tau[0], f.x), (tau[1], f.y), (tau[2], f.z), (tau[5], f.n)] {
                assert!((got - want).abs() < 1e-9, "{got} vs {want}");
            }
            for (i, v) in t.iter().enumerate() {
                let (lo, hi) = p.thrusters.all().limits(i);
                assert!(*v >= lo - 1e-9 && *v <= hi + 1e-9, "T{} = {v}", i + 1);
            }
        }
    }

    #[test]
    fn gains_round_trip_through_toml() {
        let g = AutopilotGains::default();
        let s = toml::to_string(&g).unwrap();
        let back: AutopilotGains = toml::from_str(&s).unwrap();
        assert_eq!(g, back);
    }

    #[test]
    fn gamma_outside_range_is_rejected() {
        let p = VehicleParams::dst_r100_4();
        let a = Autopilot::new(&p, AutopilotGains::default());
        assert!(a.with_thruster_weight(0.0).is_none());
        assert!(a.with_thruster_weight(2.5).is_none());
        assert!(a.with_thruster_weight(f64::NAN).is_none());
        assert!(a.with_thruster_weight(1.0).is_some());
    }
}
