//! From a posed [`Problem`] to its multiple-shooting [`Transcription`], and the two starts of
//! the SCP stage: the GA's closed-loop trajectory (the thesis' order, Sec 5.3.1.2) and a
//! straight-line guess (to check that the optimum does not depend on the start).

use super::plant::{idx, NQ};
use super::problem::{heading_box, LoopState, Problem, Space};
use super::transcription::{Iterate, StateBox, Transcription};
use crate::vehicle::kinematics::wrap_pi;
use crate::vehicle::limits::U_MAX;
use crate::vehicle::limits::W_MAX;
use crate::vehicle::thrusters::Thrusts;

impl Problem {
    /// The transcription of this problem (see [`super::transcription`]):
    /// `n = max(ceil(t_f / h_max), n_min)` intervals, Eq 5.13 at every node, the terminal box at
    /// node `n`.
    pub fn transcription(&self) -> Transcription {
        let sh = self.settings.shooting;
        let n = sh.intervals(self.t_f);
        let h = self.t_f / n as f64;
        let s0 = self.initial_state();
        let (psi_lo, psi_hi) = heading_box(&self.from, &self.to);
        let mut path_boxes = vec![
            StateBox {
                state: idx::U,
                lo: 0.0,
                hi: U_MAX,
            },
            StateBox {
                state: idx::PSI,
                lo: psi_lo,
                hi: psi_hi,
            },
        ];
        if self.space == Space::ThreeD {
            path_boxes.push(StateBox {
                state: idx::W,
                lo: 0.0,
                hi: W_MAX,
            });
        }
        Transcription {
            model: self.plant.clone(),
            n,
            h,
            substeps: (h / sh.max_substep).ceil().max(1.0) as usize,
            q0: s0.q,
            t0: s0.thrust,
            terminal_boxes: self.terminal_boxes(&path_boxes),
            path_boxes,
        }
    }

    /// The target heading unwrapped into the heading box (within pi of the start heading).
    pub fn target_heading(&self) -> f64 {
        self.from.psi + wrap_pi(self.to.psi - self.from.psi)
    }

    /// Eq 5.13 intersected with the terminal box around the target.
    fn terminal_boxes(&self, path: &[StateBox]) -> Vec<StateBox> {
        let tb = &self.settings.terminal;
        let to = &self.to;
        let around = |state, v: f64, r: f64| StateBox {
            state,
            lo: v - r,
            hi: v + r,
        };
        let mut out = vec![
            around(idx::X, to.x, tb.position),
            around(idx::Y, to.y, tb.position),
            around(idx::PSI, self.target_heading(), tb.heading_deg.to_radians()),
            around(idx::U, to.u, tb.speed),
            around(idx::R, 0.0, tb.yaw_rate_deg.to_radians()),
        ];
        if self.space == Space::ThreeD {
            out.push(around(idx::Z, to.z, tb.position));
            out.push(around(idx::W, to.w, tb.speed));
        }
        for b in &mut out {
            if let Some(p) = path.iter().find(|p| p.state == b.state) {
                b.lo = b.lo.max(p.lo);
                b.hi = b.hi.min(p.hi).max(b.lo);
            }
        }
        out
    }

    /// The SCP seed from schedule `x` flown in closed loop: the loop's state at each node and
    /// its mean command over each interval.
    pub fn closed_loop_seed(&self, tr: &Transcription, x: &[f64]) -> Iterate {
        let mut states: Vec<LoopState> = Vec::new();
        let mut cmds: Vec<Thrusts> = Vec::new();
        self.simulate(x, |s, c| {
            states.push(*s);
            if let Some(c) = c {
                cmds.push(tr.model.thrusters.compact(c));
            }
        });
        let dt = self.settings.dt;
        let step_of = |t: f64| ((t / dt).round() as usize).min(states.len() - 1);
        let node = |k: usize| states[step_of(k as f64 * tr.h)];
        let th = &tr.model.thrusters;
        let c = (0..tr.n)
            .map(|k| {
                let (a, b) = (step_of(k as f64 * tr.h), step_of((k + 1) as f64 * tr.h));
                let span = &cmds[a.min(cmds.len() - 1)..b.max(a + 1).min(cmds.len())];
                let mean = Thrusts::from_fn(tr.nt(), |i| {
                    span.iter().map(|c| c[i]).sum::<f64>() / span.len().max(1) as f64
                });
                th.saturate(&mean)
            })
            .collect();
        let mut q: Vec<[f64; NQ]> = (0..=tr.n).map(|k| node(k).q).collect();
        let mut t: Vec<Thrusts> = (0..=tr.n).map(|k| node(k).thrust).collect();
        q[0] = tr.q0;
        t[0] = tr.t0;
        Iterate { q, t, c }
    }

    /// A straight-line seed: positions, heading and speed interpolated linearly from the start
    /// to the target, commands at the speed's steady surge thrust.
    pub fn straight_line_seed(&self, tr: &Transcription) -> Iterate {
        let (a, b) = (&self.from, &self.to);
        let psi_f = self.target_heading();
        let lerp = |p: f64, q: f64, f: f64| p + f * (q - p);
        let q: Vec<[f64; NQ]> = (0..=tr.n)
            .map(|k| {
                let f = k as f64 / tr.n as f64;
                let mut q = tr.q0;
                q[idx::X] = lerp(a.x, b.x, f);
                q[idx::Y] = lerp(a.y, b.y, f);
                q[idx::PSI] = lerp(a.psi, psi_f, f);
                q[idx::U] = lerp(a.u, b.u, f);
                if self.space == Space::ThreeD {
                    q[idx::Z] = lerp(a.z, b.z, f);
                    q[idx::W] = lerp(a.w, b.w, f);
                }
                q
            })
            .collect();
        let c: Vec<Thrusts> = (0..tr.n)
            .map(|k| tr.model.surge_trim(q[k + 1][idx::U]))
            .collect();
        let mut t = vec![tr.t0];
        t.extend(c.iter().copied());
        Iterate { q, t, c }
    }
}
