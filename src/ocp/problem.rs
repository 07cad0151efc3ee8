//! A posed energy-optimal control problem: boundary conditions, `t_f`, bounds and settings, and
//! the GA's view of it (Eq 5.11-5.14 in the yaw plane, Eq 5.22-5.25 in 3D) by closed-loop
//! simulation. The interior-point stage poses the same problem over the thrusts
//! ([`Problem::transcription`], [`super::transcription`]).
//!
//! For the GA, the travel time `t_f` is split into `n` equal intervals; the decision variables
//! are the reference surge speed and heading of each interval (the chromosome of Fig 5.12:
//! `[k_u,1 .. k_u,n, k_psi,1 .. k_psi,n]`), plus the reference heave speed in 3D (`3n`
//! variables). A candidate is evaluated by simulating the plant ([`super::plant`], nonlinear or
//! LTI) in closed loop with the autopilots ([`crate::control::Autopilot`]), which produce the
//! thrusts; the cost is
//!
//! `J = 0.5 dx(t_f)' S dx(t_f) + lambda * int_0^t_f sum_i |T_i|^1.5 dt` (Eq 5.11; for any power
//! law the effort `sum_i P_i(T_i) / xi`, [`crate::vehicle::thrusters::ThrusterSet::effort`]),
//!
//! with `dx = [x - x_d, y - y_d, (z - z_d), u - u_f, wrap(psi - psi_f), (w - w_f)]` and the bounds
//! `0 <= u <= 1.3 m/s`, `0 <= w <= 0.5 m/s` (Eq 5.13, 5.25) and a heading box (below).
//!
//! ## Heading bounds (docs/decisions.md, D16)
//!
//! Eq 5.13 bounds the heading references to `[-pi, pi]`. Taken literally, the reference jumps by
//! 2 pi where a manoeuvre crosses +-180 deg, and the box admits schedules whose successive
//! headings walk a full circle: the GA found such looping solutions on the Table 5.1 case (cost
//! 136 against 87). The headings are therefore continuous angles, unwrapped around the start
//! heading, bounded to [`heading_box`]: 90 deg beyond the start heading, the bearing of the target
//! and the final heading on either side. That box is never wider than 2 pi for the grid's cases,
//! so no schedule can loop, and every manoeuvre the thesis considers stays inside it.
//!
//! ## Settings the thesis does not give (docs/decisions.md, D5)
//!
//! * `n = 10` intervals: 20 (yaw plane) or 30 (3D) variables, enough to turn, cruise and settle
//!   the final speed and heading; the GA's cost grows with the number of variables.
//! * `S = diag(100 /m^2, 100 /m^2, (100 /m^2), 4000 s^2/m^2, 5000 /rad^2, (4000 s^2/m^2))`,
//!   `lambda = 0.02 /(N^1.5 s)`. The penalty trades terminal error against energy: at the optimum
//!   the marginal energy of one more metre (about `lambda * E / d`, 0.02 x 120 for a 40 m case at
//!   0.65 m/s) balances `S_pos * error`, so position errors settle near 0.02-0.05 m, far inside
//!   the 0.5 m tolerance. A heading error of 1 deg costs `0.5 x 5000 x 0.0175^2 = 0.76`, as much
//!   as 0.12 m; a speed error of 0.05 m/s costs 5.0, as much as 0.32 m.
//! * `t_f` from the boundary conditions: a cruise speed `u_c = clamp((u_i + u_f) / 2, 0.4, 1.2)`
//!   m/s (between the two boundary speeds, never slower than a useful 0.4 m/s nor faster than
//!   what the vehicle sustains while steering), a path allowance for the heading
//!   change, a floor for turning on short distances, and a time allowance for the speed change:
//!   `t_f = max(d (1 + turn_allowance |dpsi| / pi) / u_c, |dpsi| / turn_rate)
//!          + accel_time |u_f - u_i| / u_max`,
//!   with `|dpsi|` the heading change to the bearing of the target plus the one from it to
//!   `psi_f`, `turn_allowance = 0.25`, `turn_rate = 10 deg/s` (half of r_max, Eq 4.15) and
//!   `accel_time = 4 s` (the surge settling time of Sec 4.4.1 for a full-range change). The turn
//!   floor only matters for the 3 m cases: a 90 deg manoeuvre into a point 3 m away needs about
//!   9 s whatever the speed.
//! * The closed loop runs at `dt = 0.05 s` (20 Hz autopilots and RK4 step).
//! * Boundary speeds are clipped to what the plant can reach (docs/decisions.md, D22): to its
//!   top speed under full forward thrust less half the speed tolerance ([`reachable_surge`]:
//!   1.278 m/s on the nonlinear plant, whose top speed is 1.303 m/s; 1.247 m/s on the LTI model,
//!   whose top speed `2 x 22 / 34.58 = 1.272 m/s` is below `u_max`), and a final speed to what
//!   full thrust reaches over half the straight-line distance ([`accelerate_over`]; from rest,
//!   1.10 m/s after 1.5 m on the nonlinear plant). A `u_f = 1.3` entry still counts as reaching
//!   1.3 m/s. The solution reports the clipped boundary conditions. Full forward thrust is the
//!   largest pure surge force of the layout ([`crate::control::distribution::Allocator::max_force`],
//!   `2 T_max` on the DST-R-100-4).
//! * Bounded work (docs/decisions.md, D27): [`ranges`] documents what [`Problem::new`] accepts.
//!
//! All of them are stored in the database header and reported by `rov-oc db info`.
//!
//! ## Reference schedule between intervals (docs/decisions.md, D17)
//!
//! The chromosome holds one value per interval (Fig 5.12). Played as steps, every interval
//! boundary is a heading step that the heading loop answers with up to 22 N of differential
//! thrust for a second; on waypoint map 1 the steps cost about 1 % of the mission's energy on the
//! nonlinear plant. The schedule is therefore played as a piecewise-linear reference through the
//! interval centres ([`schedule_at`]).

use super::plant::{for_thruster_count, idx, ReducedModel, NQ};
pub use super::plant::{PlantKind, Space};
use super::transcription::{ShootingSettings, TerminalBox};
use super::{Evaluation, Objective};
use crate::control::distribution::{Allocator, Dof};
use crate::control::{Autopilot, AutopilotGains, Measurement, References, VerticalRef, YawRef};
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::limits::{U_MAX, W_MAX};
use crate::vehicle::thrusters::{ThrusterSet, Thrusts, MAX_THRUSTERS};
use crate::vehicle::VehicleParams;
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Errors of posing a problem.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OcpError {
    /// A setting is out of range.
    #[error("OCP setting `{field}`: {reason}")]
    Setting {
        /// The field.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// A boundary condition is not finite or out of the vehicle's range.
    #[error("boundary condition `{field}`: {reason}")]
    Boundary {
        /// The field, e.g. `to.u`.
        field: String,
        /// What is wrong.
        reason: String,
    },
}

/// Terminal weights, the diagonal of `S` in Eq 5.11.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Weights {
    /// On each position error (1/m^2).
    pub position: f64,
    /// On the surge and heave speed errors (s^2/m^2).
    pub speed: f64,
    /// On the heading error (1/rad^2).
    pub heading: f64,
}

/// The rule that sets `t_f` from the boundary conditions (module docs).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeRule {
    /// Slowest cruise speed (m/s).
    pub cruise_min: f64,
    /// Fastest cruise speed (m/s).
    pub cruise_max: f64,
    /// Extra path per pi of heading change, as a fraction of the distance.
    pub turn_allowance: f64,
    /// Time added for a full-range (0 to u_max) speed change (s), pro rata for smaller ones.
    pub accel_time: f64,
    /// Yaw rate that sets the floor `|dpsi| / turn_rate` of the travel time (rad/s).
    pub turn_rate: f64,
}

/// When a solution counts as reaching its target (0.5 m, 1 deg, 0.05 m/s; docs/decisions.md, D5).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Tolerance {
    /// Terminal position error (m).
    pub position: f64,
    /// Terminal heading error (deg).
    pub heading_deg: f64,
    /// Terminal surge and heave speed errors (m/s).
    pub speed: f64,
}

impl Tolerance {
    /// The terminal box of a retry: 0.6 of the position tolerance on each axis (0.85 of it as a
    /// distance), 0.8 of the heading and speed tolerances; the yaw rate as by default.
    pub fn relaxed_box(&self) -> TerminalBox {
        TerminalBox {
            position: 0.6 * self.position,
            heading_deg: 0.8 * self.heading_deg,
            speed: 0.8 * self.speed,
            yaw_rate_deg: TerminalBox::default().yaw_rate_deg,
        }
    }
}

/// The OCP settings (module docs for the defaults and their reasons).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OcpSettings {
    /// Number of intervals `n`.
    pub intervals: usize,
    /// Closed-loop time step (s).
    pub dt: f64,
    /// Energy weight `lambda` (1/(N^1.5 s)).
    pub lambda: f64,
    /// Terminal weights `S`.
    pub weights: Weights,
    /// How `t_f` is chosen.
    pub time: TimeRule,
    /// When a solution reaches its target.
    pub tolerance: Tolerance,
    /// Trajectory sampling interval stored with a solution (s).
    pub sample_interval: f64,
    /// The plant the OCP is posed on.
    #[serde(default)]
    pub plant: PlantKind,
    /// The multiple-shooting mesh.
    #[serde(default)]
    pub shooting: ShootingSettings,
    /// The terminal constraints of the transcribed problem.
    #[serde(default)]
    pub terminal: TerminalBox,
}

impl Default for OcpSettings {
    fn default() -> Self {
        Self {
            intervals: 10,
            dt: 0.05,
            lambda: 0.02,
            weights: Weights {
                position: 100.0,
                speed: 4000.0,
                heading: 5000.0,
            },
            time: TimeRule {
                cruise_min: 0.4,
                cruise_max: 1.2,
                turn_allowance: 0.25,
                accel_time: 4.0,
                turn_rate: 10f64.to_radians(),
            },
            tolerance: Tolerance {
                position: 0.5,
                heading_deg: 1.0,
                speed: 0.05,
            },
            sample_interval: 0.2,
            plant: PlantKind::Nonlinear,
            shooting: ShootingSettings::default(),
            terminal: TerminalBox::default(),
        }
    }
}

impl OcpSettings {
    /// Check every field; the error names it.
    pub fn validate(&self) -> Result<(), OcpError> {
        let bad = |field: &'static str, reason: &str| OcpError::Setting {
            field,
            reason: reason.into(),
        };
        if !(1..=200).contains(&self.intervals) {
            return Err(bad("intervals", "must be between 1 and 200"));
        }
        let positive: [(&'static str, f64); 11] = [
            ("dt", self.dt),
            ("lambda", self.lambda),
            ("weights.position", self.weights.position),
            ("weights.speed", self.weights.speed),
            ("weights.heading", self.weights.heading),
            ("time.cruise_min", self.time.cruise_min),
            ("time.cruise_max", self.time.cruise_max),
            ("time.turn_rate", self.time.turn_rate),
            ("tolerance.position", self.tolerance.position),
            ("tolerance.heading_deg", self.tolerance.heading_deg),
            ("sample_interval", self.sample_interval),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(field, "must be a positive finite number"));
            }
        }
        for (field, v) in [
            ("time.turn_allowance", self.time.turn_allowance),
            ("time.accel_time", self.time.accel_time),
            ("tolerance.speed", self.tolerance.speed),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, "must be a finite number >= 0"));
            }
        }
        if self.dt > 1.0 {
            return Err(bad("dt", "must not exceed 1 s"));
        }
        if self.time.cruise_min > self.time.cruise_max || self.time.cruise_max > U_MAX {
            return Err(bad(
                "time.cruise_max",
                "need cruise_min <= cruise_max <= u_max (1.3 m/s)",
            ));
        }
        self.validate_transcription()
    }

    fn validate_transcription(&self) -> Result<(), OcpError> {
        let bad = |field: &'static str, reason: &str| OcpError::Setting {
            field,
            reason: reason.into(),
        };
        let sh = &self.shooting;
        if !(sh.max_interval.is_finite() && sh.max_interval > 0.0 && sh.max_interval <= 10.0) {
            return Err(bad("shooting.max_interval", "must be in (0, 10] s"));
        }
        if !(1..=2000).contains(&sh.min_intervals) {
            return Err(bad("shooting.min_intervals", "must be in [1, 2000]"));
        }
        if !(sh.max_substep > 0.0 && sh.max_substep <= sh.max_interval) {
            return Err(bad("shooting.max_substep", "must be in (0, max_interval]"));
        }
        let tb = &self.terminal;
        for (field, v, tol) in [
            ("terminal.position", tb.position, self.tolerance.position),
            (
                "terminal.heading_deg",
                tb.heading_deg,
                self.tolerance.heading_deg,
            ),
            ("terminal.speed", tb.speed, self.tolerance.speed.max(1e-9)),
            ("terminal.yaw_rate_deg", tb.yaw_rate_deg, f64::INFINITY),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= tol) {
                return Err(bad(field, "must be positive and within the tolerance"));
            }
        }
        Ok(())
    }
}

/// A boundary state (Eq 5.14 and 5.23): position, surge speed, heading, heave speed.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Endpoint {
    /// North (m).
    pub x: f64,
    /// East (m).
    pub y: f64,
    /// Down (m); ignored in the yaw plane.
    pub z: f64,
    /// Surge speed (m/s).
    pub u: f64,
    /// Heading (rad).
    pub psi: f64,
    /// Heave speed (m/s); ignored in the yaw plane.
    pub w: f64,
}

/// One sample of a simulated trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectorySample {
    /// Time (s).
    pub t: f64,
    /// `[x, y, z, psi]` (m, rad).
    pub pose: [f64; 4],
    /// `[u, v, w, r]`.
    pub vel: [f64; 4],
    /// Actual thrusts (N), one per thruster of the vehicle's layout.
    pub thrust: Thrusts,
    /// Commanded thrusts (N) held from this sample on, one per thruster of the layout.
    pub command: Thrusts,
}

/// The closed loop's state: time, mechanical state, actual thrusts and effort.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LoopState {
    /// Time (s).
    pub t: f64,
    /// Mechanical state `[x, y, z, psi, u, v, w, r]` ([`idx`]).
    pub q: [f64; NQ],
    /// Actual thrusts (N), one per thruster of the plant ([`ReducedModel::thrusters`]).
    pub thrust: Thrusts,
    /// The effort integral `int sum_i P_i(T_i) / xi dt` (`int sum |T_i|^1.5 dt`, N^1.5 s, for
    /// the thesis' law), Eq 5.11.
    pub effort: f64,
}

impl LoopState {
    /// The full `eta` with roll and pitch zero.
    pub fn eta(&self) -> Vector6<f64> {
        let q = &self.q;
        Vector6::new(q[idx::X], q[idx::Y], q[idx::Z], 0.0, 0.0, q[idx::PSI])
    }

    /// The full `nu` with roll and pitch rates zero.
    pub fn nu(&self) -> Vector6<f64> {
        let q = &self.q;
        Vector6::new(q[idx::U], q[idx::V], q[idx::W], 0.0, 0.0, q[idx::R])
    }
}

/// A posed problem: boundary conditions, settings, vehicle and autopilots.
#[derive(Debug, Clone)]
pub struct Problem {
    /// Start state.
    pub from: Endpoint,
    /// Target state.
    pub to: Endpoint,
    /// Yaw plane or 3D.
    pub space: Space,
    /// Settings.
    pub settings: OcpSettings,
    /// Final time `t_f` (s), from [`TimeRule`].
    pub t_f: f64,
    /// The plant (reduced model of [`OcpSettings::plant`]).
    pub plant: ReducedModel,
    autopilot: Autopilot,
    lb: Vec<f64>,
    ub: Vec<f64>,
    weights: Vec<f64>,
    steps: usize,
    trim_force: f64,
    /// The thrusters' lag weights at `0`, `dt / 2` and `dt` into a closed-loop step.
    step_lag: [[f64; MAX_THRUSTERS]; 3],
}

/// The documented ranges of a boundary condition (`rov-oc solve` refuses anything outside).
pub mod ranges {
    /// Largest `|x|`, `|y|` (m).
    pub const POSITION: f64 = 10_000.0;
    /// Largest horizontal distance between start and target (m): it bounds `t_f`, hence the
    /// work of a solve.
    pub const DISTANCE: f64 = 200.0;
    /// Depth range `[0, DEPTH]` (m, NED: positive down; the vehicle's rating).
    pub const DEPTH: f64 = 100.0;
    /// Largest `|psi|` (deg).
    pub const HEADING_DEG: f64 = 360.0;
    /// Most shooting intervals `n` of a horizon (the largest `shooting.min_intervals`).
    pub const INTERVALS: f64 = 2000.0;
    /// Most RK4 substeps per shooting interval.
    pub const SUBSTEPS: f64 = 1000.0;
    /// Most stored trajectory samples of a solution.
    pub const SAMPLES: f64 = 100_000.0;
    /// Most closed-loop GA steps `t_f / dt` of one evaluation.
    pub const GA_STEPS: f64 = 1_000_000.0;
}

/// The work a horizon `t_f` makes is bounded ([`ranges`]): settings valid one by one can still
/// combine into a horizon of `1e300` intervals (a tiny `time.cruise_min`) or samples (a tiny
/// `sample_interval`), which would exhaust memory. The error names the setting that sets the
/// count.
fn check_work(settings: &OcpSettings, t_f: f64) -> Result<(), OcpError> {
    let sh = &settings.shooting;
    let n = (t_f / sh.max_interval).ceil().max(sh.min_intervals as f64);
    let h = t_f / n;
    let counts = [
        (
            "shooting.max_interval",
            n,
            ranges::INTERVALS,
            "shooting intervals",
        ),
        (
            "shooting.max_substep",
            (h / sh.max_substep).ceil(),
            ranges::SUBSTEPS,
            "RK4 substeps per interval",
        ),
        (
            "sample_interval",
            n * (h / settings.sample_interval).ceil(),
            ranges::SAMPLES,
            "trajectory samples",
        ),
        ("dt", t_f / settings.dt, ranges::GA_STEPS, "GA steps"),
    ];
    for (field, count, limit, what) in counts {
        if count.is_nan() || count > limit {
            let reason = format!(
                "t_f = {} s gives {} {what}, above {limit} (check time.cruise_min, time.turn_rate and {field})",
                num(t_f),
                num(count)
            );
            return Err(OcpError::Setting { field, reason });
        }
    }
    Ok(())
}

/// A number for an error message: plain, or in scientific notation when huge (`1e308`).
/// `v` for an error message: 12 significant digits, so that a value converted between degrees
/// and radians prints as it was given (`1e6`, not `999999.9999999999`).
fn num(v: f64) -> String {
    let v = format!("{v:.11e}").parse::<f64>().unwrap_or(v);
    if v.abs() >= 1e6 {
        format!("{v:e}")
    } else {
        format!("{v}")
    }
}

fn boundary(field: String, reason: String) -> OcpError {
    OcpError::Boundary { field, reason }
}

/// Checks one boundary state against Eq 5.13, 5.25 and [`ranges`].
fn check_endpoint(side: &str, e: &Endpoint, space: Space) -> Result<(), OcpError> {
    let fields = [
        ("x", e.x),
        ("y", e.y),
        ("z", e.z),
        ("u", e.u),
        ("psi", e.psi),
        ("w", e.w),
    ];
    for (name, v) in fields {
        if !v.is_finite() {
            return Err(boundary(
                format!("{side}.{name}"),
                "must be a finite number".into(),
            ));
        }
    }
    for (name, v) in [("x", e.x), ("y", e.y)] {
        if v.abs() > ranges::POSITION {
            let r = format!("{} m is outside [-{1}, {1}] m", num(v), ranges::POSITION);
            return Err(boundary(format!("{side}.{name}"), r));
        }
    }
    if e.psi.to_degrees().abs() > ranges::HEADING_DEG {
        let r = format!("{} deg is outside [-360, 360] deg", num(e.psi.to_degrees()));
        return Err(boundary(format!("{side}.psi"), r));
    }
    if !(0.0..=U_MAX).contains(&e.u) {
        let r = format!("{} m/s is outside [0, {U_MAX}] (Eq 5.13)", num(e.u));
        return Err(boundary(format!("{side}.u"), r));
    }
    if space == Space::ThreeD {
        if !(0.0..=ranges::DEPTH).contains(&e.z) {
            let r = format!(
                "{} m is outside [0, {}] m (NED, 0 is the surface)",
                e.z,
                ranges::DEPTH
            );
            return Err(boundary(format!("{side}.z"), r));
        }
        if !(0.0..=W_MAX).contains(&e.w) {
            let r = format!("{} m/s is outside [0, {W_MAX}] (Eq 5.25)", num(e.w));
            return Err(boundary(format!("{side}.w"), r));
        }
    }
    Ok(())
}

impl Problem {
    /// Pose a problem; checks settings and boundary conditions (module docs, [`ranges`]).
    pub fn new(
        from: Endpoint,
        to: Endpoint,
        space: Space,
        settings: OcpSettings,
        params: &VehicleParams,
        gains: AutopilotGains,
    ) -> Result<Self, OcpError> {
        settings.validate()?;
        check_endpoint("from", &from, space)?;
        check_endpoint("to", &to, space)?;
        let d = (to.x - from.x).hypot(to.y - from.y);
        if d > ranges::DISTANCE {
            let r = format!("{d:.1} m from the start; at most {} m", ranges::DISTANCE);
            return Err(boundary("to".into(), r));
        }
        let plant = ReducedModel::new(settings.plant, space, params, [0.0; 3]);
        if plant.thrusters.is_empty() {
            return Err(boundary(
                "space".into(),
                "the vehicle has no thruster that acts in the horizontal plane".into(),
            ));
        }
        let (from, to) = reachable_boundaries(params, &settings, from, to);
        let (lb, ub) = schedule_bounds(settings.intervals, space, &from, &to);
        let s = &settings.weights;
        let weights = match space {
            Space::YawPlane => vec![s.position, s.position, s.speed, s.heading],
            Space::ThreeD => vec![
                s.position, s.position, s.position, s.speed, s.heading, s.speed,
            ],
        };
        let t_f = horizon(&settings, &from, &to, space);
        check_work(&settings, t_f)?;
        let steps = (t_f / settings.dt).round() as usize;
        let step_lag = [0.0, 0.5 * settings.dt, settings.dt]
            .map(|t| plant.thrusters.lag_weights::<MAX_THRUSTERS>(t));
        Ok(Self {
            step_lag,
            from,
            to,
            space,
            trim_force: surge_drag(params, settings.plant, from.u),
            plant,
            autopilot: Autopilot::new(params, gains),
            settings,
            t_f,
            lb,
            ub,
            weights,
            steps,
        })
    }

    /// The same problem in a constant earth-fixed current (NED, m/s), through the relative
    /// velocity of the plant.
    pub fn with_current(mut self, current: [f64; 3]) -> Result<Self, OcpError> {
        if let Some(i) = current
            .iter()
            .position(|v| !(v.is_finite() && v.abs() <= 1.0))
        {
            let r = format!("{} m/s: need a finite value within 1 m/s", current[i]);
            return Err(boundary(format!("current[{i}]"), r));
        }
        self.plant.current = current;
        Ok(self)
    }

    /// The power scale `xi` of the effort (W per unit of effort; the power coefficient of the
    /// thesis' law, W/N^1.5): energy = `xi` times effort.
    pub fn xi(&self) -> f64 {
        self.plant.thrusters.xi()
    }

    /// Number of schedule intervals `n` of the GA stage.
    pub fn intervals(&self) -> usize {
        self.settings.intervals
    }

    /// The surge force that holds the start speed (N): the surge drag.
    pub fn trim_force(&self) -> f64 {
        self.trim_force
    }

    /// The references of schedule `x` at time `t` into the run.
    fn references(&self, x: &[f64], t: f64) -> References {
        let n = self.settings.intervals;
        let [u, psi, w] = schedule_at(x, n, t / self.t_f);
        References {
            surge: u,
            sway: None,
            yaw: YawRef::Heading(psi),
            vertical: match self.space {
                Space::YawPlane => VerticalRef::Heave(0.0),
                Space::ThreeD => VerticalRef::Heave(w),
            },
        }
    }

    /// The start state: moving at `u_i` (and `w_i`) in steady state, at the trim thrust.
    pub fn initial_state(&self) -> LoopState {
        let mut q = [0.0; NQ];
        q[idx::X] = self.from.x;
        q[idx::Y] = self.from.y;
        q[idx::Z] = self.from.z;
        q[idx::PSI] = self.from.psi;
        q[idx::U] = self.from.u;
        if self.space == Space::ThreeD {
            q[idx::W] = self.from.w;
        }
        LoopState {
            q,
            thrust: self.plant.surge_trim(self.from.u),
            ..LoopState::default()
        }
    }

    /// One closed-loop step of `dt` with the autopilots' commands `cmd` (one per thruster of
    /// the vehicle's layout; those the plant does not use are ignored), saturated, the effort
    /// by Simpson's rule on the lag's exact thrusts.
    pub fn plant_step(&self, s: &mut LoopState, cmd: &[f64]) {
        for_thruster_count!(self.plant.thrusters.len(), NT => self.plant_step_n::<NT>(s, cmd))
    }

    /// [`Self::plant_step`] for `NT` thrusters.
    fn plant_step_n<const NT: usize>(&self, s: &mut LoopState, cmd: &[f64]) {
        let th = &self.plant.thrusters;
        let cmd: [f64; NT] = std::array::from_fn(|i| th.saturate_one(i, cmd[th.index(i)]));
        let t0: [f64; NT] = s.thrust.array();
        let dt = self.settings.dt;
        // The thrusts at the step's start, middle and end, from the weights computed once
        // (the same values as `advance_n(.., dt, 1)` computes each time).
        let thrusts: [[f64; NT]; 3] = std::array::from_fn(|j| {
            let mut out = [0.0; NT];
            let l: [f64; NT] = std::array::from_fn(|i| self.step_lag[j][i]);
            ThrusterSet::lagged(&t0, &cmd, &l, &mut out);
            out
        });
        let q = self.plant.rk4_step(&s.q, &thrusts, dt);
        let [_, mid, t] = thrusts;
        s.effort += dt / 6.0 * (th.effort(&t0) + 4.0 * th.effort(&mid) + th.effort(&t));
        s.q = q;
        s.thrust = Thrusts::from(t);
        s.t += dt;
    }

    /// Simulate schedule `x` in closed loop; call `record` with the state and the command
    /// of every step (the autopilots', one per thruster of the vehicle's layout), and once
    /// with the start state and no command.
    pub fn simulate(
        &self,
        x: &[f64],
        mut record: impl FnMut(&LoopState, Option<&Thrusts>),
    ) -> LoopState {
        let mut ap = self.autopilot;
        ap.reset();
        ap.start_cruising(self.from.u, self.trim_force);
        let mut s = self.initial_state();
        record(&s, None);
        for _ in 0..self.steps {
            let refs = self.references(x, s.t);
            let m = Measurement {
                eta: s.eta(),
                nu: s.nu(),
            };
            let cmd = ap.update(&refs, &m, self.settings.dt);
            self.plant_step(&mut s, &cmd);
            record(&s, Some(&cmd));
        }
        s
    }

    /// The terminal residuals `dx(t_f)` of a final state.
    pub fn residuals(&self, s: &LoopState) -> ([f64; 6], usize) {
        let (t, q) = (&self.to, &s.q);
        let (dx, dy, dz) = (q[idx::X] - t.x, q[idx::Y] - t.y, q[idx::Z] - t.z);
        let (du, dpsi, dw) = (
            q[idx::U] - t.u,
            wrap_pi(q[idx::PSI] - t.psi),
            q[idx::W] - t.w,
        );
        match self.space {
            Space::YawPlane => ([dx, dy, du, dpsi, 0.0, 0.0], 4),
            Space::ThreeD => ([dx, dy, dz, du, dpsi, dw], 6),
        }
    }

    /// A straight-line guess for the GA's initial population: head for the target at the
    /// cruise speed, turn to the final heading and speed over the last two intervals.
    pub fn heuristic_guesses(&self) -> Vec<Vec<f64>> {
        let n = self.settings.intervals;
        let (bearing, psi_f) = unwrapped_headings(&self.from, &self.to);
        let tr = &self.settings.time;
        let cruise = ((self.from.u + self.to.u) / 2.0).clamp(tr.cruise_min, tr.cruise_max);
        let depth_rate = if self.space == Space::ThreeD {
            ((self.to.z - self.from.z) / self.t_f * 1.2).clamp(0.0, W_MAX)
        } else {
            0.0
        };
        let mut out = Vec::new();
        for (scale, last) in [(1.0, 2), (0.9, 3), (1.1, 1)] {
            let mut x = Vec::with_capacity(self.lb.len());
            x.extend((0..n).map(|k| {
                if k + last >= n {
                    self.to.u
                } else {
                    cruise * scale
                }
            }));
            x.extend((0..n).map(|k| if k + last >= n { psi_f } else { bearing }));
            if self.space == Space::ThreeD {
                x.extend((0..n).map(|k| if k + 1 >= n { self.to.w } else { depth_rate }));
            }
            for (v, (lo, hi)) in x.iter_mut().zip(self.lb.iter().zip(&self.ub)) {
                *v = v.clamp(*lo, *hi);
            }
            out.push(x);
        }
        out
    }
}

/// The GA's box: `0 <= u <= u_max`, the heading box, `0 <= w <= w_max` (Eq 5.13, 5.25).
fn schedule_bounds(n: usize, space: Space, from: &Endpoint, to: &Endpoint) -> (Vec<f64>, Vec<f64>) {
    let vars = match space {
        Space::YawPlane => 2,
        Space::ThreeD => 3,
    };
    let mut lb = vec![0.0; vars * n];
    let mut ub = vec![U_MAX; vars * n];
    let (psi_lo, psi_hi) = heading_box(from, to);
    for k in 0..n {
        lb[n + k] = psi_lo;
        ub[n + k] = psi_hi;
        if vars == 3 {
            ub[2 * n + k] = W_MAX;
        }
    }
    (lb, ub)
}

/// The references `[u, psi, w]` of a schedule with `n` intervals at `fraction` (0 to 1) of `t_f`:
/// linear between the interval centres, held before the first centre and after the last (`w` is
/// 0 for a 2n schedule). Headings are continuous angles inside [`heading_box`], so they are
/// interpolated as numbers. See the module docs.
pub fn schedule_at(x: &[f64], n: usize, fraction: f64) -> [f64; 3] {
    let tau = fraction * n as f64 - 0.5;
    let k0 = tau.floor().clamp(0.0, (n - 1) as f64) as usize;
    let k1 = (k0 + 1).min(n - 1);
    let f = (tau - k0 as f64).clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64| a + f * (b - a);
    let u = lerp(x[k0], x[k1]);
    let psi = lerp(x[n + k0], x[n + k1]);
    let w = if x.len() >= 3 * n {
        lerp(x[2 * n + k0], x[2 * n + k1])
    } else {
        0.0
    };
    [u, psi, w]
}

/// Surge drag (N) at speed `u` on the plant `kind`: `-(X_u u + X_|u|u |u| u)` (Case 1) or
/// `-X_u u` (Case 2, LTI).
pub fn surge_drag(params: &VehicleParams, kind: PlantKind, u: f64) -> f64 {
    let d = &params.damping;
    match kind {
        PlantKind::Nonlinear => -(d.linear[0] * u + d.quadratic[0] * u.abs() * u),
        PlantKind::Lti => -d.lti[0] * u,
    }
}

/// The largest pure surge force of the vehicle (N): `2 T_max` on the DST-R-100-4.
pub fn full_surge_force(params: &VehicleParams) -> f64 {
    Allocator::new(&params.thrusters).max_force(Dof::Surge)
}

/// Top speed under full forward thrust, `surge_drag(u) =` [`full_surge_force`], by bisection on
/// [0, 10].
pub fn top_speed(params: &VehicleParams, kind: PlantKind) -> f64 {
    let f = full_surge_force(params);
    let (mut lo, mut hi) = (0.0, 10.0);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if surge_drag(params, kind, mid) < f {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// Surge speed after `d` metres of straight travel at full forward thrust from `u0`, on the
/// surge dynamics `(m - X_udot) u_dot = F - drag(u)` with `F` the [`full_surge_force`], by RK4
/// in time steps of 10 ms.
pub fn accelerate_over(params: &VehicleParams, kind: PlantKind, u0: f64, d: f64) -> f64 {
    let m = params.mass - params.added_mass.diagonal[0];
    let f = full_surge_force(params);
    let acc = |u: f64| (f - surge_drag(params, kind, u)) / m;
    let (mut u, mut x, h) = (u0, 0.0, 0.01);
    for _ in 0..100_000 {
        if x >= d {
            break;
        }
        let k1 = acc(u);
        let k2 = acc(u + 0.5 * h * k1);
        let k3 = acc(u + 0.5 * h * k2);
        let k4 = acc(u + h * k3);
        x += h * u + h * h / 6.0 * (k1 + k2 + k3);
        u += h / 6.0 * (k1 + 2.0 * (k2 + k3) + k4);
    }
    u
}

/// The highest boundary speed the OCP aims at: the plant's top speed under full forward thrust
/// less half the speed tolerance, `top - tol / 2` (1.278 m/s on the nonlinear plant, whose top
/// speed is 1.303 m/s; 1.247 m/s on the LTI model, whose top speed 1.272 m/s is below
/// `u_max`). At the top speed itself the forward pair has no thrust left to steer with, so a
/// target there could only be met in a straight line; half the tolerance below it, a
/// `u_f = 1.3 m/s` entry still counts as reaching 1.3 m/s.
pub fn reachable_surge(params: &VehicleParams, kind: PlantKind, speed_tolerance: f64) -> f64 {
    U_MAX.min(top_speed(params, kind)) - 0.5 * speed_tolerance
}

/// The boundary conditions the OCP aims at (module docs): speeds clipped to
/// [`reachable_surge`], and a final speed clipped to what full thrust reaches over half the
/// straight-line distance (the other half is left for turning), which only bites on the short
/// cases (from rest, 1.10 m/s after 1.5 m on the nonlinear plant).
pub fn reachable_boundaries(
    params: &VehicleParams,
    settings: &OcpSettings,
    from: Endpoint,
    to: Endpoint,
) -> (Endpoint, Endpoint) {
    let kind = settings.plant;
    let u_top = reachable_surge(params, kind, settings.tolerance.speed);
    let from = Endpoint {
        u: from.u.min(u_top),
        ..from
    };
    let d = (to.x - from.x).hypot(to.y - from.y);
    let reach = accelerate_over(params, kind, from.u, 0.5 * d);
    let to = Endpoint {
        u: to.u.min(u_top).min(reach.max(from.u)),
        ..to
    };
    (from, to)
}

/// The bearing of the target and the final heading, unwrapped to within pi of the start heading.
fn unwrapped_headings(from: &Endpoint, to: &Endpoint) -> (f64, f64) {
    let bearing = (to.y - from.y).atan2(to.x - from.x);
    (
        from.psi + wrap_pi(bearing - from.psi),
        from.psi + wrap_pi(to.psi - from.psi),
    )
}

/// The heading bounds (module docs): from 90 deg below to 90 deg above the start heading, the
/// bearing of the target and the final heading, unwrapped around the start heading.
pub fn heading_box(from: &Endpoint, to: &Endpoint) -> (f64, f64) {
    let (b, f) = unwrapped_headings(from, to);
    let lo = from.psi.min(b).min(f) - PI / 2.0;
    let hi = from.psi.max(b).max(f) + PI / 2.0;
    (lo, hi)
}

/// `t_f` from the boundary conditions (module docs).
pub fn final_time(rule: &TimeRule, from: &Endpoint, to: &Endpoint, space: Space) -> f64 {
    let dz = if space == Space::ThreeD {
        to.z - from.z
    } else {
        0.0
    };
    let d = ((to.x - from.x).powi(2) + (to.y - from.y).powi(2) + dz * dz).sqrt();
    let bearing = (to.y - from.y).atan2(to.x - from.x);
    let turn = wrap_pi(bearing - from.psi).abs() + wrap_pi(to.psi - bearing).abs();
    let cruise = ((from.u + to.u) / 2.0).clamp(rule.cruise_min, rule.cruise_max);
    let path_time = d * (1.0 + rule.turn_allowance * turn / PI) / cruise;
    path_time.max(turn / rule.turn_rate) + rule.accel_time * (to.u - from.u).abs() / U_MAX
}

/// The horizon `t_f` of a problem: [`final_time`] rounded to a whole number of GA steps `dt`
/// (at least one).
pub fn horizon(settings: &OcpSettings, from: &Endpoint, to: &Endpoint, space: Space) -> f64 {
    let t = final_time(&settings.time, from, to, space);
    (t / settings.dt).round().max(1.0) * settings.dt
}

/// An upper bound of [`horizon`] over every problem whose start and target are at most `d_max`
/// apart: [`final_time`] at its slowest, the mean speed at `time.cruise_min`, turns of `2 pi`
/// (two headings changes of at most `pi` each) and a speed change of `u_max`, rounded up to a
/// whole GA step.
pub fn max_horizon(settings: &OcpSettings, d_max: f64) -> f64 {
    let r = &settings.time;
    let path_time = d_max * (1.0 + 2.0 * r.turn_allowance) / r.cruise_min;
    let t = path_time.max(2.0 * PI / r.turn_rate) + r.accel_time;
    (t / settings.dt).ceil().max(1.0) * settings.dt
}

/// Whether every problem at most `d_max` long has bounded work ([`ranges`]) under `settings`,
/// checked at [`max_horizon`], in constant time: the check of a settings file against a whole
/// grid, before any case is posed. The error names the setting, as [`Problem::new`]'s does.
pub fn check_max_work(settings: &OcpSettings, d_max: f64) -> Result<(), OcpError> {
    check_work(settings, max_horizon(settings, d_max))
}

impl Objective for Problem {
    fn dim(&self) -> usize {
        self.lb.len()
    }

    fn bounds(&self) -> (&[f64], &[f64]) {
        (&self.lb, &self.ub)
    }

    fn weights(&self) -> &[f64] {
        &self.weights
    }

    fn evaluate(&self, x: &[f64]) -> Evaluation {
        let s = self.simulate(x, |_, _| {});
        let (r, m) = self.residuals(&s);
        Evaluation::new(&r[..m], self.settings.lambda * s.effort)
    }
}
