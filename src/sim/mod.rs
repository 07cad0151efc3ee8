//! The simulator: fixed-step RK4 over the 12 rigid-body states, the thruster states (one per
//! thruster of the vehicle's layout) and the energy meter, driven by commanded thrusts held
//! constant over a step (zero-order hold).
//!
//! [`Simulator::step`] allocates nothing; [`run`] records a [`TimeSeries`].

mod series;
pub use series::{Sample, TimeSeries};

use crate::vehicle::thrusters::{ThrusterSet, Thrusts, MAX_THRUSTERS};
use crate::vehicle::{kinematics::eta_dot, Plant};
use nalgebra::{Vector3, Vector6};

/// The simulated state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Time (s).
    pub t: f64,
    /// `eta = [x y z phi theta psi]` (NED, rad).
    pub eta: Vector6<f64>,
    /// `nu = [u v w p q r]` (body, ground-relative).
    pub nu: Vector6<f64>,
    /// Actual thrusts (N), one per thruster of the layout. A simulator reads as many as its
    /// vehicle has (missing ones are off) and leaves exactly that many.
    pub thrust: Thrusts,
    /// Energy used so far by the meter `sum_i P_i(T_i)` (J), Eq 5.10.
    pub energy: f64,
}

impl State {
    /// At rest at `eta`, every thruster off (as many zeros as a layout may have), t = 0.
    pub fn at_rest(eta: Vector6<f64>) -> Self {
        Self {
            t: 0.0,
            eta,
            nu: Vector6::zeros(),
            thrust: Thrusts::zeros(MAX_THRUSTERS),
            energy: 0.0,
        }
    }

    /// Earth-frame velocity `[x_dot, y_dot, z_dot]`.
    pub fn ned_velocity(&self) -> Vector3<f64> {
        let d = eta_dot(&self.eta, &self.nu);
        Vector3::new(d[0], d[1], d[2])
    }
}

/// Fixed-step RK4 integrator for a [`Plant`] with thrusters and a current.
#[derive(Debug, Clone)]
pub struct Simulator<P: Plant> {
    /// The vehicle model.
    pub plant: P,
    /// Time step (s).
    pub dt: f64,
    /// Earth-fixed current (m/s, NED), Eq 5.34.
    pub current: Vector3<f64>,
}

#[derive(Clone, Copy)]
struct Deriv {
    eta: Vector6<f64>,
    nu: Vector6<f64>,
    thrust: Thrusts,
    energy: f64,
}

impl<P: Plant> Simulator<P> {
    /// A simulator with time step `dt` and no current.
    pub fn new(plant: P, dt: f64) -> Self {
        Self {
            plant,
            dt,
            current: Vector3::zeros(),
        }
    }

    /// The vehicle's thrusters.
    pub fn thrusters(&self) -> &ThrusterSet {
        self.plant.params().thrusters.all()
    }

    /// The actual thrusts of the state's thrust states: those of an instant thruster are its
    /// saturated command.
    fn actual_thrust(&self, thrust: &Thrusts, cmd: &[f64]) -> Thrusts {
        let tp = self.thrusters();
        let mut t = *thrust;
        for (i, ti) in t.iter_mut().enumerate() {
            if tp.is_instant(i) {
                *ti = tp.saturate_one(i, cmd[i]);
            }
        }
        t
    }

    fn deriv(&self, eta: &Vector6<f64>, nu: &Vector6<f64>, thrust: &Thrusts, cmd: &[f64]) -> Deriv {
        let tp = self.thrusters();
        let t = self.actual_thrust(thrust, cmd);
        let tau = tp.tau(&t);
        let (eta_dot, nu_dot) = self.plant.derivatives(eta, nu, &tau, &self.current);
        Deriv {
            eta: eta_dot,
            nu: nu_dot,
            thrust: tp.thrust_rate(thrust, cmd),
            energy: tp.power(&t),
        }
    }

    /// The state's thrusts, one per thruster of the vehicle (missing ones off).
    pub fn thrusts_of(&self, state: &State) -> Thrusts {
        state.thrust.resized(self.thrusters().len())
    }

    /// Advance `state` by one step `dt` with commanded thrusts `cmd` (held over the step; one
    /// per thruster, missing ones off).
    pub fn step(&self, state: &mut State, cmd: &[f64]) {
        let h = self.dt;
        let n = self.thrusters().len();
        let cmd = Thrusts::from_slice(&cmd[..cmd.len().min(n)]).resized(n);
        state.thrust = self.thrusts_of(state);
        let add = |s: &State, k: &Deriv, a: f64| -> (Vector6<f64>, Vector6<f64>, Thrusts) {
            (
                s.eta + k.eta * a,
                s.nu + k.nu * a,
                Thrusts::from_fn(n, |i| s.thrust[i] + k.thrust[i] * a),
            )
        };
        let k1 = self.deriv(&state.eta, &state.nu, &state.thrust, &cmd);
        let (e2, n2, t2) = add(state, &k1, 0.5 * h);
        let k2 = self.deriv(&e2, &n2, &t2, &cmd);
        let (e3, n3, t3) = add(state, &k2, 0.5 * h);
        let k3 = self.deriv(&e3, &n3, &t3, &cmd);
        let (e4, n4, t4) = add(state, &k3, h);
        let k4 = self.deriv(&e4, &n4, &t4, &cmd);
        let w = h / 6.0;
        state.eta += (k1.eta + (k2.eta + k3.eta) * 2.0 + k4.eta) * w;
        state.nu += (k1.nu + (k2.nu + k3.nu) * 2.0 + k4.nu) * w;
        for i in 0..n {
            state.thrust[i] +=
                (k1.thrust[i] + 2.0 * (k2.thrust[i] + k3.thrust[i]) + k4.thrust[i]) * w;
        }
        state.thrust = self.actual_thrust(&state.thrust, &cmd);
        state.energy += (k1.energy + 2.0 * (k2.energy + k3.energy) + k4.energy) * w;
        state.t += h;
    }

    /// Power drawn at `state` (W), from its actual thrusts.
    pub fn power(&self, state: &State) -> f64 {
        self.thrusters().power(&self.thrusts_of(state))
    }
}

/// Simulate for `duration` seconds from `state0`, asking `control(&state)` for the commanded
/// thrusts before each step, and record every `record_every`-th step.
pub fn run<P: Plant, C: AsRef<[f64]>>(
    sim: &Simulator<P>,
    state0: State,
    duration: f64,
    record_every: usize,
    mut control: impl FnMut(&State) -> C,
) -> TimeSeries {
    let steps = (duration / sim.dt).round() as usize;
    let mut series = TimeSeries::with_capacity(steps / record_every.max(1) + 2);
    let mut s = state0;
    series.push(Sample::of(sim, &s));
    for k in 0..steps {
        let cmd = control(&s);
        sim.step(&mut s, cmd.as_ref());
        if (k + 1) % record_every.max(1) == 0 || k + 1 == steps {
            series.push(Sample::of(sim, &s));
        }
    }
    series
}
