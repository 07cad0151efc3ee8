//! The OCP's plant: the thesis' LTI model restricted to the horizontal-plane and heave degrees
//! of freedom, integrated with RK4 and exact planar kinematics, allocation-free.
//!
//! A candidate reference schedule is evaluated by simulating this plant in closed loop with the
//! autopilots thousands of times per case, so it is the hot path of `build-db`. It is the
//! [`LinearModel`] of the thesis (Case 2 damping, trim `u0 = 0`), restricted to `u, v, w, r`:
//! rows and columns 0, 1, 2, 5 of `-M^-1 (C + D)` and `M^-1`, with roll and pitch frozen at
//! zero (at `u0 = 0` the LTI model does not excite them from the thrusters except through the
//! small `I_xz`, which this restriction drops). Kinematics are the exact Eq 2.9 at
//! `phi = theta = 0`: `x_dot = u cos psi - v sin psi`, `y_dot = u sin psi + v cos psi`,
//! `z_dot = w`, `psi_dot = r`. The thrust response and saturation are those of the full
//! simulator ([`crate::vehicle::thrusters`]). A test checks this plant against the full 6-DOF
//! [`crate::sim::Simulator`] running the same LTI model.

use crate::vehicle::linear::LinearModel;
use crate::vehicle::params::ThrusterParams;
use crate::vehicle::thrusters::{allocation, effort, saturate, thrust_rate};
use crate::vehicle::VehicleParams;
use nalgebra::{Matrix4, Vector4, Vector6};

/// The four kept degrees of freedom, as indices into `nu`.
const DOFS: [usize; 4] = [0, 1, 2, 5];

/// State of the reduced plant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlanarState {
    /// Time (s).
    pub t: f64,
    /// North, east, down (m) and heading (rad).
    pub x: f64,
    /// East (m).
    pub y: f64,
    /// Down (m).
    pub z: f64,
    /// Heading (rad).
    pub psi: f64,
    /// Body velocities `[u, v, w, r]`.
    pub vel: [f64; 4],
    /// Actual thrusts `T1..T4` (N).
    pub thrust: [f64; 4],
    /// The OCP effort integral `int sum |T_i|^1.5 dt` (N^1.5 s), Eq 5.11.
    pub effort: f64,
}

impl PlanarState {
    /// The full `eta` with roll and pitch zero.
    pub fn eta(&self) -> Vector6<f64> {
        Vector6::new(self.x, self.y, self.z, 0.0, 0.0, self.psi)
    }

    /// The full `nu` with roll and pitch rates zero.
    pub fn nu(&self) -> Vector6<f64> {
        let [u, v, w, r] = self.vel;
        Vector6::new(u, v, w, 0.0, 0.0, r)
    }
}

/// The reduced LTI plant.
#[derive(Debug, Clone)]
pub struct PlanarLti {
    a: Matrix4<f64>,
    b: Matrix4<f64>,
    thrusters: ThrusterParams,
    /// Time step (s).
    pub dt: f64,
}

#[derive(Clone, Copy)]
struct Rate {
    pos: [f64; 4],
    vel: Vector4<f64>,
    thrust: [f64; 4],
    effort: f64,
}

impl PlanarLti {
    /// Restrict the thesis' LTI model of `params` (see the module docs).
    pub fn new(params: &VehicleParams, dt: f64) -> Self {
        let lin = LinearModel::thesis(params.clone());
        let a11 = -(lin.m_inv * lin.cd);
        let a = Matrix4::from_fn(|i, j| a11[(DOFS[i], DOFS[j])]);
        let b = Matrix4::from_fn(|i, j| lin.m_inv[(DOFS[i], DOFS[j])]);
        Self {
            a,
            b,
            thrusters: params.thrusters.clone(),
            dt,
        }
    }

    fn rate(&self, psi: f64, vel: &Vector4<f64>, thrust: &[f64; 4], cmd: &[f64; 4]) -> Rate {
        let t = if self.thrusters.time_constant <= 0.0 {
            saturate(&self.thrusters, cmd)
        } else {
            *thrust
        };
        let tau6 = allocation(&self.thrusters, &t);
        let tau = Vector4::new(tau6[0], tau6[1], tau6[2], tau6[5]);
        let (s, c) = psi.sin_cos();
        Rate {
            pos: [
                vel[0] * c - vel[1] * s,
                vel[0] * s + vel[1] * c,
                vel[2],
                vel[3],
            ],
            vel: self.a * vel + self.b * tau,
            thrust: thrust_rate(&self.thrusters, thrust, cmd),
            effort: effort(&t),
        }
    }

    /// Advance one step `dt` with commanded thrusts `cmd` held over the step (RK4).
    pub fn step(&self, s: &mut PlanarState, cmd: &[f64; 4]) {
        let h = self.dt;
        let v0 = Vector4::from(s.vel);
        let shifted = |k: &Rate, a: f64| {
            (
                s.psi + k.pos[3] * a,
                v0 + k.vel * a,
                [0, 1, 2, 3].map(|i| s.thrust[i] + k.thrust[i] * a),
            )
        };
        let k1 = self.rate(s.psi, &v0, &s.thrust, cmd);
        let (p2, v2, t2) = shifted(&k1, 0.5 * h);
        let k2 = self.rate(p2, &v2, &t2, cmd);
        let (p3, v3, t3) = shifted(&k2, 0.5 * h);
        let k3 = self.rate(p3, &v3, &t3, cmd);
        let (p4, v4, t4) = shifted(&k3, h);
        let k4 = self.rate(p4, &v4, &t4, cmd);
        let w = h / 6.0;
        let comb = |a: f64, b: f64, c: f64, d: f64| (a + 2.0 * (b + c) + d) * w;
        s.x += comb(k1.pos[0], k2.pos[0], k3.pos[0], k4.pos[0]);
        s.y += comb(k1.pos[1], k2.pos[1], k3.pos[1], k4.pos[1]);
        s.z += comb(k1.pos[2], k2.pos[2], k3.pos[2], k4.pos[2]);
        s.psi += comb(k1.pos[3], k2.pos[3], k3.pos[3], k4.pos[3]);
        let v = v0 + (k1.vel + (k2.vel + k3.vel) * 2.0 + k4.vel) * w;
        s.vel = [v[0], v[1], v[2], v[3]];
        for i in 0..4 {
            s.thrust[i] += comb(k1.thrust[i], k2.thrust[i], k3.thrust[i], k4.thrust[i]);
        }
        if self.thrusters.time_constant <= 0.0 {
            s.thrust = saturate(&self.thrusters, cmd);
        }
        s.effort += comb(k1.effort, k2.effort, k3.effort, k4.effort);
        s.t += h;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Simulator, State};

    /// The reduced plant and the full simulator on the same LTI model agree for a manoeuvre
    /// with surge, sway, heave and a large heading change.
    #[test]
    fn reduced_plant_matches_full_simulator_on_the_lti_model() {
        let p = VehicleParams::dst_r100_4();
        let dt = 0.02;
        let planar = PlanarLti::new(&p, dt);
        let full = Simulator::new(LinearModel::thesis(p), dt);
        let mut a = PlanarState::default();
        let mut b = State::at_rest(Vector6::zeros());
        let mut worst: f64 = 0.0;
        for k in 0..3000 {
            let t = k as f64 * dt;
            let cmd = [
                12.0 + 6.0 * (0.3 * t).sin(),
                10.0 - 5.0 * (0.2 * t).cos(),
                2.0,
                4.0 * (0.1 * t).sin(),
            ];
            planar.step(&mut a, &cmd);
            full.step(&mut b, &cmd);
            worst = worst
                .max((a.x - b.eta[0]).abs())
                .max((a.y - b.eta[1]).abs())
                .max((a.z - b.eta[2]).abs());
        }
        println!(
            "planar vs full LTI: worst position difference {worst:.4} m, psi {:.2}",
            a.psi
        );
        assert!(a.psi.abs() > 1.0, "the manoeuvre turns: psi = {}", a.psi);
        // Dropping roll (the I_xz coupling) costs 0.2 mm over this 60 s manoeuvre.
        assert!(worst < 0.01, "position difference {worst} m");
        let e_full = b.energy / full.plant.params.thrusters.xi;
        assert!((a.effort - e_full).abs() < 1e-6 * e_full);
    }
}
