//! The problem exactly as it was solved, as data: what `rov-oc solve --json` and
//! `rov-oc db show --json` print, so that another tool can pose the same problem.

use super::plant::{PlantKind, Space};
use super::problem::{heading_box, Endpoint, OcpSettings};
use super::solve::Solution;
use crate::vehicle::limits::U_MAX;
use crate::vehicle::limits::W_MAX;
use serde::Serialize;

/// Bounds that hold at every node (Eq 5.13, 5.25) and on every command.
#[derive(Debug, Clone, Serialize)]
pub struct Bounds {
    /// `[lo, hi]` of the surge speed (m/s).
    pub u: [f64; 2],
    /// `[lo, hi]` of the heading (rad), continuous (not wrapped): the loop-free heading box.
    pub psi: [f64; 2],
    /// `[lo, hi]` of the heave speed (m/s), 3D only.
    pub w: Option<[f64; 2]>,
    /// `[lo, hi]` of every thrust command (N).
    pub thrust: [f64; 2],
}

/// How the continuous problem was transcribed.
#[derive(Debug, Clone, Serialize)]
pub struct TranscriptionText {
    /// The method.
    pub method: &'static str,
    /// Number of intervals.
    pub intervals: usize,
    /// Interval length (s).
    pub interval: f64,
    /// Longest RK4 substep (s).
    pub max_substep: f64,
    /// The energy's quadrature.
    pub energy: &'static str,
    /// The terminal constraints (half-widths of the box around the target).
    pub terminal_box: super::transcription::TerminalBox,
}

/// The problem as solved.
#[derive(Debug, Clone, Serialize)]
pub struct ProblemDescription {
    /// The plant.
    pub plant: PlantKind,
    /// What the plant is.
    pub plant_model: &'static str,
    /// Yaw plane or 3D.
    pub space: Space,
    /// Start state (speeds as aimed at).
    pub from: Endpoint,
    /// Target state.
    pub to: Endpoint,
    /// Horizon `t_f` (s), fixed.
    pub t_f: f64,
    /// The objective.
    pub objective: &'static str,
    /// Bounds.
    pub bounds: Bounds,
    /// Transcription.
    pub transcription: TranscriptionText,
    /// When a solution counts as reaching its target.
    pub tolerance: super::problem::Tolerance,
    /// How a stored solution is played by the guidance.
    pub playback: &'static str,
}

/// The description of `s`, solved with `settings` on a vehicle whose thrusts range over
/// `thrust` (N, the lowest reverse to the highest forward limit,
/// [`crate::vehicle::thrusters::ThrusterSet::thrust_bounds`]).
pub fn describe(settings: &OcpSettings, thrust: [f64; 2], s: &Solution) -> ProblemDescription {
    let (lo, hi) = heading_box(&s.from, &s.to);
    ProblemDescription {
        plant: s.plant,
        plant_model: match s.plant {
            PlantKind::Nonlinear => {
                "the 6-DOF nonlinear model (Case 1 drag, Munk moments cancelled, constant current \
                 through the relative velocity) at zero roll and pitch: states x, y, (z), psi, u, v, \
                 (w), r; thrusters with a first-order lag"
            }
            PlantKind::Lti => {
                "the thesis' LTI model (Case 2 linear drag, trim u0 = 0), rows u, v, w, r; \
                 thrusters with a first-order lag"
            }
        },
        space: s.space,
        from: s.from,
        to: s.to,
        t_f: s.t_f,
        objective: "min int_0^t_f sum_i P_i(T_i(t)) dt (J), T_i the actual thrusts, P_i each \
                    thruster's power law (xi |T_i|^1.5 for the thesis' law)",
        bounds: Bounds {
            u: [0.0, U_MAX],
            psi: [lo, hi],
            w: (s.space == Space::ThreeD).then_some([0.0, W_MAX]),
            thrust,
        },
        transcription: TranscriptionText {
            method: "direct multiple shooting over piecewise-constant thrust commands; RK4 \
                     substeps; thruster lag solved exactly inside an interval",
            intervals: s.intervals,
            interval: s.interval,
            max_substep: settings.shooting.max_substep,
            energy: "two-point Gauss-Legendre quadrature per interval on the exact thrust",
            terminal_box: settings.terminal,
        },
        tolerance: settings.tolerance.clone(),
        playback: "time-indexed references u(t), psi(t) (and w(t) in 3D) from `trajectory`, \
                   linear between samples, with the interval's `command` as thrust \
                   feed-forward through the autopilots",
    }
}
