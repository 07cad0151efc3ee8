//! A PID controller (Eq 4.16) fit for a real vehicle.
//!
//! Eq 4.16 is the textbook `u = Kp e + Ki int(e) + Kd de/dt`. A sampled controller on a real
//! vehicle needs more, and each addition is explicit here:
//!
//! * **Sample time**: every [`Pid::update`] takes `dt` (s); the integral is advanced by forward
//!   Euler, `I += Ki e dt`. A non-finite or non-positive `dt`, or a non-finite input, holds the
//!   previous output and leaves the state untouched (a dead sensor must not wind the loop up).
//! * **Derivative on a filtered measurement, not on the error**: a step in the reference does
//!   not kick the actuators ("derivative kick"), and sensor noise is attenuated. The measurement
//!   `y` passes a first-order low-pass `y_f' = (y - y_f) / T_f`, discretized as the backward-Euler
//!   recursion `y_f += dt / (T_f + dt) (y - y_f)`; the derivative term is `-Kd (y_f[k] - y_f[k-1]) / dt`.
//! * **Anti-windup by conditional integration (clamping)**: the integral is advanced only if the
//!   resulting output is inside the limits, or if the error drives it back inside. Limits may
//!   change at every sample ([`Pid::set_limits`]); the autopilot uses that to tell each loop the
//!   authority the force distribution law leaves it, so the integral never winds up against a
//!   thruster that is already saturated by a higher-priority loop.
//! * **Output limits**: the output is clamped to `[lo, hi]`.
//! * **Reset and bumpless transfer**: [`Pid::reset`] clears the state; [`Pid::initialize`] sets
//!   the integral so that the next output equals a given value (the output of the loop that was
//!   in charge before), which makes mode switches (yaw rate -> heading, heave speed -> depth)
//!   bumpless.
//! * **Angles**: [`Pid::angular`] wraps the error to `(-pi, pi]` and differentiates the measurement
//!   across the +-pi seam, so a heading step from 170 deg to -170 deg turns 20 deg, not 340 deg.
//!
//! `update` allocates nothing; [`Pid`] is `Copy`.

use crate::vehicle::kinematics::wrap_pi;
use serde::{Deserialize, Serialize};

/// Gains of one PID loop (Eq 4.16) and its derivative filter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PidGains {
    /// Proportional gain `Kp` (output units per error unit).
    pub kp: f64,
    /// Integral gain `Ki` (output units per error unit and second).
    pub ki: f64,
    /// Derivative gain `Kd` (output units per error unit per second), applied to the filtered
    /// measurement.
    pub kd: f64,
    /// Time constant `T_f` of the derivative's measurement filter (s); 0 means no filter.
    pub tf: f64,
    /// Setpoint weight `b` of the proportional term, `Kp (b r - y)` (ISA two-degree-of-freedom
    /// form; the integral always acts on the full error `r - y`). `b = 1` is Eq 4.16; `b < 1`
    /// softens the response to reference steps without changing disturbance rejection.
    #[serde(default = "one")]
    pub b: f64,
}

fn one() -> f64 {
    1.0
}

impl PidGains {
    /// A PI controller (no derivative).
    pub const fn pi(kp: f64, ki: f64) -> Self {
        Self {
            kp,
            ki,
            kd: 0.0,
            tf: 0.0,
            b: 1.0,
        }
    }

    /// A PID controller with derivative filter `tf`.
    pub const fn pid(kp: f64, ki: f64, kd: f64, tf: f64) -> Self {
        Self {
            kp,
            ki,
            kd,
            tf,
            b: 1.0,
        }
    }

    /// The same gains with setpoint weight `b` on the proportional term.
    pub const fn with_setpoint_weight(mut self, b: f64) -> Self {
        self.b = b;
        self
    }

    /// `Some(name)` of the first gain that is not finite or negative.
    pub fn invalid_field(&self) -> Option<&'static str> {
        [
            ("kp", self.kp),
            ("ki", self.ki),
            ("kd", self.kd),
            ("tf", self.tf),
            ("b", self.b),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite() || *v < 0.0)
        .map(|(n, _)| n)
    }
}

/// A sampled PID controller; see the module docs for its structure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pid {
    /// The gains.
    pub gains: PidGains,
    lo: f64,
    hi: f64,
    angular: bool,
    /// Integral term, already multiplied by `Ki` (output units), so gain changes are bumpless.
    integral: f64,
    /// Filtered measurement `y_f`.
    y_f: f64,
    /// Whether `y_f` holds a measurement (false after a reset).
    primed: bool,
    /// The last output.
    last: f64,
}

impl Pid {
    /// A controller with output limits `[lo, hi]` (swapped if given the wrong way round).
    pub fn new(gains: PidGains, lo: f64, hi: f64) -> Self {
        let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        Self {
            gains,
            lo,
            hi,
            angular: false,
            integral: 0.0,
            y_f: 0.0,
            primed: false,
            last: 0.0,
        }
    }

    /// Treat setpoint and measurement as angles (rad): the error is wrapped to `(-pi, pi]`.
    pub fn angular(mut self) -> Self {
        self.angular = true;
        self
    }

    /// Change the output limits (takes effect at the next update).
    pub fn set_limits(&mut self, lo: f64, hi: f64) {
        let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
        self.lo = lo;
        self.hi = hi;
    }

    /// The output limits `(lo, hi)`.
    pub fn limits(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// Clear integral, filter and last output.
    pub fn reset(&mut self) {
        self.integral = 0.0;
        self.y_f = 0.0;
        self.primed = false;
        self.last = 0.0;
    }

    /// The last output.
    pub fn output(&self) -> f64 {
        self.last
    }

    /// The integral term (output units).
    pub fn integral(&self) -> f64 {
        self.integral
    }

    fn diff(&self, a: f64, b: f64) -> f64 {
        if self.angular {
            wrap_pi(a - b)
        } else {
            a - b
        }
    }

    /// The error seen by the proportional term, `b r - y`; angular loops use the wrapped error
    /// and ignore `b` (a weighted angle has no meaning across the +-pi seam).
    fn p_error(&self, setpoint: f64, measurement: f64) -> f64 {
        if self.angular {
            self.diff(setpoint, measurement)
        } else {
            self.gains.b * setpoint - measurement
        }
    }

    /// Bumpless transfer: prime the filter with `measurement` and set the integral so that the
    /// output for `(setpoint, measurement)` equals `output` (clamped to the limits).
    pub fn initialize(&mut self, setpoint: f64, measurement: f64, output: f64) {
        if !(setpoint.is_finite() && measurement.is_finite() && output.is_finite()) {
            return;
        }
        let ep = self.p_error(setpoint, measurement);
        let out = output.clamp(self.lo, self.hi);
        self.y_f = measurement;
        self.primed = true;
        self.integral = if self.gains.ki > 0.0 {
            out - self.gains.kp * ep
        } else {
            0.0
        };
        self.last = out;
    }

    /// Clear the integral alone (the loop's estimate of a steady disturbance), keeping its
    /// filter and last output.
    pub fn clear_integral(&mut self) {
        self.integral = 0.0;
    }

    /// The same loop on a new frame of its measurement (a heading loop moving between the
    /// heading and the deviation from a planned heading): prime the derivative's filter with
    /// `measurement`, so its change of frame is no derivative kick, and keep the integral, the
    /// loop's estimate of the steady disturbance. A non-finite `measurement` changes nothing.
    pub fn rebase(&mut self, measurement: f64) {
        if measurement.is_finite() {
            self.y_f = measurement;
            self.primed = true;
        }
    }

    /// One sample: error `setpoint - measurement` (wrapped for angular loops), sample time `dt`.
    pub fn update(&mut self, setpoint: f64, measurement: f64, dt: f64) -> f64 {
        if !(dt.is_finite() && dt > 0.0 && setpoint.is_finite() && measurement.is_finite()) {
            return self.last;
        }
        let g = self.gains;
        let e = self.diff(setpoint, measurement);
        if !self.primed {
            self.y_f = measurement;
            self.primed = true;
        }
        // Derivative on the filtered measurement (backward-Euler low-pass).
        let y_old = self.y_f;
        let a = dt / (g.tf + dt);
        self.y_f += a * self.diff(measurement, self.y_f);
        if self.angular {
            self.y_f = wrap_pi(self.y_f);
        }
        let d = -g.kd * self.diff(self.y_f, y_old) / dt;
        let p = g.kp * self.p_error(setpoint, measurement);
        // Conditional integration: integrate unless that pushes a saturated output further out.
        let i_new = self.integral + g.ki * e * dt;
        let u_new = p + i_new + d;
        let integrate = if u_new > self.hi {
            e < 0.0
        } else if u_new < self.lo {
            e > 0.0
        } else {
            true
        };
        if integrate {
            self.integral = i_new;
        }
        // The integral alone never needs to exceed the output range.
        self.integral = self.integral.clamp(self.lo, self.hi);
        self.last = (p + self.integral + d).clamp(self.lo, self.hi);
        self.last
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn proportional_only_is_kp_times_error_clamped() {
        let mut c = Pid::new(PidGains::pi(2.0, 0.0), -5.0, 5.0);
        assert_eq!(c.update(1.0, 0.0, 0.1), 2.0);
        assert_eq!(c.update(10.0, 0.0, 0.1), 5.0);
        assert_eq!(c.update(-10.0, 0.0, 0.1), -5.0);
    }

    #[test]
    fn integral_accumulates_with_sample_time() {
        let mut c = Pid::new(PidGains::pi(0.0, 1.0), -100.0, 100.0);
        for _ in 0..10 {
            c.update(1.0, 0.0, 0.1);
        }
        assert!((c.output() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn anti_windup_stops_integration_in_saturation() {
        let mut c = Pid::new(PidGains::pi(1.0, 10.0), -1.0, 1.0);
        for _ in 0..1000 {
            c.update(5.0, 0.0, 0.01);
        }
        assert!(c.integral() <= 1.0);
        // As soon as the error changes sign the output leaves saturation.
        let u = c.update(0.0, 0.5, 0.01);
        assert!(u < 1.0, "u = {u}");
    }

    #[test]
    fn no_derivative_kick_on_setpoint_step() {
        let mut c = Pid::new(PidGains::pid(0.0, 0.0, 10.0, 0.05), -100.0, 100.0);
        c.update(0.0, 0.0, 0.01);
        assert_eq!(c.update(100.0, 0.0, 0.01), 0.0);
        // A measurement change does produce derivative action, opposing it.
        assert!(c.update(100.0, 1.0, 0.01) < 0.0);
    }

    #[test]
    fn angular_error_takes_the_short_way() {
        let mut c = Pid::new(PidGains::pi(1.0, 0.0), -10.0, 10.0).angular();
        let u = c.update((-170.0f64).to_radians(), 170.0f64.to_radians(), 0.1);
        assert!((u - 20.0f64.to_radians()).abs() < 1e-12);
    }

    #[test]
    fn angular_derivative_is_continuous_across_the_seam() {
        let mut c = Pid::new(PidGains::pid(0.0, 0.0, 1.0, 0.0), -100.0, 100.0).angular();
        c.update(0.0, 179.0f64.to_radians(), 0.1);
        let u = c.update(0.0, (-179.0f64).to_radians(), 0.1);
        // +2 deg in 0.1 s: derivative term -Kd * 2 deg / 0.1 s.
        assert!((u + 2.0f64.to_radians() / 0.1).abs() < 1e-9, "u = {u}");
    }

    #[test]
    fn bumpless_initialize_reproduces_the_output() {
        let mut c = Pid::new(PidGains::pi(2.0, 1.0), -10.0, 10.0);
        c.initialize(1.0, 0.5, 3.0);
        let u = c.update(1.0, 0.5, 1e-6);
        assert!((u - 3.0).abs() < 1e-5, "u = {u}");
    }

    #[test]
    fn bad_input_holds_the_output() {
        let mut c = Pid::new(PidGains::pi(1.0, 1.0), -10.0, 10.0);
        let u = c.update(1.0, 0.0, 0.1);
        assert_eq!(c.update(f64::NAN, 0.0, 0.1), u);
        assert_eq!(c.update(1.0, 0.0, -1.0), u);
        assert_eq!(c.update(1.0, f64::INFINITY, 0.1), u);
    }
}
