//! The thesis' navigation simulations (Sec 6.4) on the 6-DOF plant, and a filter replay harness.
//!
//! The thesis does not give its trajectories (Figs 6.2 and 6.6 only show them). Ours are
//! open-loop thrust schedules on [`NonlinearModel`] with the preset parameters (there are no
//! autopilots in the crate yet), 90 s each, RK4 at 0.01 s:
//!
//! - [`Simulation::YawPlane`] (simulation 1, Fig 6.2): T1 = T2 = 12 N straight runs alternating
//!   with 14/6 N and 6/14 N differential turns (about +-9 deg/s); T4 = 0, so the depth stays 0.
//! - [`Simulation::ThreeD`] (simulation 2, Fig 6.6): the same kind of turns, with T4 = +8 N
//!   (diving at about 0.33 m/s) on two straight legs and T4 = -8 N (climbing) on a third. Dives
//!   and turns are not combined: diving while turning makes this plant roll to about 0.6 rad
//!   (measured), which Eq 6.1 (`phi = 0`) cannot represent.
//!
//! [`replay`] runs a filter over a recorded [`Truth`] with simulated [`SensorSuite`] readings:
//! at every tick `k` it predicts from tick `k-1` with the inputs read there (Eq 6.5), then
//! applies every measurement due at tick `k`, and records the error and covariance.

use super::consistency::{nees, state_error};
use super::ekf::Ekf;
use super::model::StateVector;
use super::sensors::{standard_normal, SensorSuite};
use super::{NavConfig, NavError};
use crate::sim::{Simulator, State};
use crate::vehicle::{NonlinearModel, VehicleParams};
use nalgebra::{Vector4, Vector6};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

/// The thesis' two navigation simulations (Sec 6.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Simulation {
    /// Simulation 1: a path with turns in the yaw plane (Fig 6.2).
    YawPlane,
    /// Simulation 2: a 3D path with dives and a climb (Fig 6.6).
    ThreeD,
}

impl Simulation {
    /// Length of the run (s).
    pub fn duration(self) -> f64 {
        90.0
    }

    /// When the thesis' tenfold noise jump happens (s): after 15 s in simulation 1 (Fig 6.5),
    /// after 20 s in simulation 2 (Fig 6.9).
    pub fn jump_time(self) -> f64 {
        match self {
            Simulation::YawPlane => 15.0,
            Simulation::ThreeD => 20.0,
        }
    }

    /// The commanded thrusts `[T1, T2, T3, T4]` (N) of the DST-R-100-4 preset at time `t` (s).
    pub fn thrust(self, t: f64) -> [f64; 4] {
        const STRAIGHT: [f64; 2] = [12.0, 12.0];
        const STBD: [f64; 2] = [14.0, 6.0];
        const PORT: [f64; 2] = [6.0, 14.0];
        // (end time, forward pair, T4)
        let legs: &[(f64, [f64; 2], f64)] = match self {
            Simulation::YawPlane => &[
                (10.0, STRAIGHT, 0.0),
                (25.0, STBD, 0.0),
                (40.0, STRAIGHT, 0.0),
                (60.0, PORT, 0.0),
                (75.0, STRAIGHT, 0.0),
                (f64::INFINITY, STBD, 0.0),
            ],
            Simulation::ThreeD => &[
                (15.0, STRAIGHT, 8.0),
                (30.0, STBD, 0.0),
                (45.0, STRAIGHT, 8.0),
                (60.0, PORT, 0.0),
                (75.0, STRAIGHT, -8.0),
                (f64::INFINITY, STBD, 0.0),
            ],
        };
        let (_, fwd, t4) = legs
            .iter()
            .find(|(end, _, _)| t < *end)
            .copied()
            .unwrap_or(legs[legs.len() - 1]);
        [fwd[0], fwd[1], 0.0, t4]
    }
}

/// A recorded truth at the filter's ticks.
#[derive(Debug, Clone)]
pub struct Truth {
    /// Tick length (s).
    pub dt: f64,
    /// Tick times (s).
    pub t: Vec<f64>,
    /// `eta` at each tick.
    pub eta: Vec<Vector6<f64>>,
    /// `nu` at each tick.
    pub nu: Vec<Vector6<f64>>,
}

impl Truth {
    /// The true filter state `[x, y, z, psi]` at tick `k`.
    pub fn state(&self, k: usize) -> StateVector {
        let e = &self.eta[k];
        Vector4::new(e[0], e[1], e[2], e[5])
    }
}

/// Simulate `sim` on the 6-DOF plant (preset parameters, RK4 with steps of at most 0.01 s)
/// and record the truth every `dt` seconds.
pub fn truth(sim: Simulation, dt: f64) -> Truth {
    let sub = (dt / 0.01).ceil().max(1.0) as usize;
    let plant = Simulator::new(
        NonlinearModel::new(VehicleParams::dst_r100_4()),
        dt / sub as f64,
    );
    let ticks = (sim.duration() / dt).round() as usize;
    let mut s = State::at_rest(Vector6::zeros());
    let mut out = Truth {
        dt,
        t: Vec::with_capacity(ticks + 1),
        eta: Vec::with_capacity(ticks + 1),
        nu: Vec::with_capacity(ticks + 1),
    };
    for k in 0..=ticks {
        out.t.push(k as f64 * dt);
        out.eta.push(s.eta);
        out.nu.push(s.nu);
        for _ in 0..sub {
            let cmd = sim.thrust(s.t);
            plant.step(&mut s, &cmd);
        }
    }
    out
}

/// A change of the measurement noise during a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoiseJump {
    /// From this time on (s).
    pub at: f64,
    /// Factor on every measurement standard deviation (10 for the thesis' jump).
    pub scale: f64,
}

/// The record of one filter run.
#[derive(Debug, Clone, Default)]
pub struct Run {
    /// Tick times (s).
    pub t: Vec<f64>,
    /// Error `x_true - x_hat` (heading wrapped) after the tick's updates.
    pub error: Vec<Vector4<f64>>,
    /// Standard deviations `sqrt(diag P)` after the tick's updates.
    pub std: Vec<Vector4<f64>>,
    /// Full-state NEES after the tick's updates.
    pub nees: Vec<f64>,
}

/// Run a filter configured by `cfg` from `x0` over `truth`, with sensor noise stream `seed` and
/// an optional noise jump.
pub fn replay(
    truth: &Truth,
    cfg: &NavConfig,
    x0: StateVector,
    seed: u64,
    jump: Option<NoiseJump>,
) -> Result<Run, NavError> {
    let mut ekf = Ekf::new(cfg, x0)?;
    let mut sensors = SensorSuite::new(cfg, seed)?;
    let n = truth.t.len();
    let mut run = Run {
        t: truth.t.clone(),
        error: Vec::with_capacity(n),
        std: Vec::with_capacity(n),
        nees: Vec::with_capacity(n),
    };
    for k in 0..n {
        if k > 0 {
            let inputs = sensors.inputs(&truth.eta[k - 1], &truth.nu[k - 1]);
            ekf.predict(&inputs, truth.t[k] - truth.t[k - 1])?;
        }
        if let Some(j) = jump {
            if truth.t[k] >= j.at - 1e-9 {
                sensors.set_measurement_noise_scale(j.scale);
            }
        }
        for m in sensors
            .measurements(truth.t[k], &truth.eta[k])
            .iter()
            .flatten()
        {
            ekf.update(m)?;
        }
        let e = state_error(&truth.state(k), ekf.estimate());
        run.nees.push(nees(&e, ekf.covariance()));
        run.error.push(e);
        run.std.push(ekf.std_devs());
    }
    Ok(run)
}

/// An initial estimate drawn from `N(x_true(0), P0)` of `cfg` with stream `seed`, as a NEES
/// Monte Carlo needs.
pub fn sampled_initial_estimate(truth: &Truth, cfg: &NavConfig, seed: u64) -> StateVector {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(1);
    let var = cfg.initial_variances();
    let mut x = truth.state(0);
    for i in 0..4 {
        x[i] += var[i].sqrt() * standard_normal(&mut rng);
    }
    x
}

/// `runs` seeded replays (run `i` uses seed `seed + i` for its initial estimate, drawn from
/// `P0`, and its sensors), in parallel; the result does not depend on the number of threads.
pub fn monte_carlo(
    truth: &Truth,
    cfg: &NavConfig,
    runs: usize,
    seed: u64,
    jump: Option<NoiseJump>,
) -> Result<Vec<Run>, NavError> {
    (0..runs)
        .into_par_iter()
        .map(|i| {
            let s = seed.wrapping_add(i as u64);
            replay(truth, cfg, sampled_initial_estimate(truth, cfg, s), s, jump)
        })
        .collect()
}

/// Average NEES over the runs at every tick.
pub fn anees(runs: &[Run]) -> Vec<f64> {
    let n = runs.first().map_or(0, |r| r.nees.len());
    (0..n)
        .map(|k| runs.iter().map(|r| r.nees[k]).sum::<f64>() / runs.len() as f64)
        .collect()
}
