//! Reports of a solved optimal-control problem, in the output schema of the command line
//! (module docs of [`super`]): the problem as posed ([`ProblemReport`]), the solution
//! ([`SolutionReport`]) with the boundary states and the trajectory in the command line's units
//! (degrees, not the radians stored in the database), and the figure ([`solution_figure`]).

use super::svg::{Figure, Mark, Panel, Series};
use crate::ocp::describe::ProblemDescription;
use crate::ocp::problem::Endpoint;
use crate::ocp::scp::ScpReport;
use crate::ocp::solve::Solution;
use crate::vehicle::thrusters::Thrusts;
use serde::Serialize;

/// An enum's serde name as a snake_case string (`MaxGenerations` -> `max_generations`); a
/// variant with data gives its name.
pub fn snake_name(v: &impl Serialize) -> String {
    let name = match serde_json::to_value(v) {
        Ok(serde_json::Value::String(s)) => s,
        Ok(serde_json::Value::Object(m)) => m.keys().next().cloned().unwrap_or_default(),
        _ => String::new(),
    };
    let mut out = String::with_capacity(name.len() + 4);
    for (i, c) in name.chars().enumerate() {
        if c.is_uppercase() {
            if i > 0 {
                out.push('_');
            }
            out.extend(c.to_lowercase());
        } else {
            out.push(c);
        }
    }
    out.replace("three_d", "3d")
}

/// A boundary state in the command line's units.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EndpointReport {
    /// North (m).
    pub x_m: f64,
    /// East (m).
    pub y_m: f64,
    /// Depth (m).
    pub z_m: f64,
    /// Surge speed (m/s).
    pub u_mps: f64,
    /// Heading (deg).
    pub psi_deg: f64,
    /// Heave speed (m/s).
    pub w_mps: f64,
}

impl From<&Endpoint> for EndpointReport {
    fn from(e: &Endpoint) -> Self {
        Self {
            x_m: e.x,
            y_m: e.y,
            z_m: e.z,
            u_mps: e.u,
            psi_deg: e.psi.to_degrees(),
            w_mps: e.w,
        }
    }
}

/// Half-widths or tolerances on the terminal state.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TerminalReport {
    /// Position (m).
    pub position_m: f64,
    /// Heading (deg).
    pub heading_deg: f64,
    /// Surge and heave speed (m/s).
    pub speed_mps: f64,
    /// Yaw rate (deg/s); `None` where it is not bounded.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw_rate_deg_s: Option<f64>,
}

/// Bounds at every node and on every command.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BoundsReport {
    /// Surge speed `[lo, hi]` (m/s).
    pub u_mps: [f64; 2],
    /// Heading `[lo, hi]` (deg, continuous).
    pub psi_deg: [f64; 2],
    /// Heave speed `[lo, hi]` (m/s), 3D only.
    pub w_mps: Option<[f64; 2]>,
    /// Every thrust command `[lo, hi]` (N).
    pub thrust_n: [f64; 2],
}

/// How the problem was transcribed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TranscriptionReport {
    /// The method.
    pub method: &'static str,
    /// Number of intervals.
    pub intervals: usize,
    /// Interval length (s).
    pub interval_s: f64,
    /// Longest RK4 substep (s).
    pub max_substep_s: f64,
    /// The energy's quadrature.
    pub energy: &'static str,
    /// The terminal constraints (half-widths of the box around the target).
    pub terminal_box: TerminalReport,
}

/// The problem as posed, to pose it again in another tool.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ProblemReport {
    /// `nonlinear` or `lti`.
    pub plant: String,
    /// What the plant is.
    pub plant_model: &'static str,
    /// `yaw_plane` or `3d`.
    pub space: String,
    /// Start state.
    pub from: EndpointReport,
    /// Target state.
    pub to: EndpointReport,
    /// Horizon `t_f` (s), fixed.
    pub t_f_s: f64,
    /// The objective.
    pub objective: &'static str,
    /// Bounds.
    pub bounds: BoundsReport,
    /// Transcription.
    pub transcription: TranscriptionReport,
    /// When a solution counts as reaching its target.
    pub tolerance: TerminalReport,
    /// How a stored solution is played by the guidance.
    pub playback: &'static str,
}

impl From<&ProblemDescription> for ProblemReport {
    fn from(d: &ProblemDescription) -> Self {
        let deg = |v: [f64; 2]| [v[0].to_degrees(), v[1].to_degrees()];
        let b = &d.transcription.terminal_box;
        Self {
            plant: snake_name(&d.plant),
            plant_model: d.plant_model,
            space: snake_name(&d.space),
            from: (&d.from).into(),
            to: (&d.to).into(),
            t_f_s: d.t_f,
            objective: d.objective,
            bounds: BoundsReport {
                u_mps: d.bounds.u,
                psi_deg: deg(d.bounds.psi),
                w_mps: d.bounds.w,
                thrust_n: d.bounds.thrust,
            },
            transcription: TranscriptionReport {
                method: d.transcription.method,
                intervals: d.transcription.intervals,
                interval_s: d.transcription.interval,
                max_substep_s: d.transcription.max_substep,
                energy: d.transcription.energy,
                terminal_box: TerminalReport {
                    position_m: b.position,
                    heading_deg: b.heading_deg,
                    speed_mps: b.speed,
                    yaw_rate_deg_s: Some(b.yaw_rate_deg),
                },
            },
            tolerance: TerminalReport {
                position_m: d.tolerance.position,
                heading_deg: d.tolerance.heading_deg,
                speed_mps: d.tolerance.speed,
                yaw_rate_deg_s: None,
            },
            playback: d.playback,
        }
    }
}

/// One sample of the optimal trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrajectoryReport {
    /// Time (s).
    pub time_s: f64,
    /// North (m).
    pub x_m: f64,
    /// East (m).
    pub y_m: f64,
    /// Depth (m).
    pub z_m: f64,
    /// Heading (deg, continuous).
    pub psi_deg: f64,
    /// Surge speed (m/s).
    pub u_mps: f64,
    /// Sway speed (m/s).
    pub v_mps: f64,
    /// Heave speed (m/s).
    pub w_mps: f64,
    /// Yaw rate (deg/s).
    pub r_deg_s: f64,
    /// Actual thrusts (N), one per thruster (`T1..T4` on the DST-R-100-4).
    pub thrust_n: Thrusts,
    /// Commanded thrusts (N) held from this sample on, one per thruster.
    pub command_n: Thrusts,
}

/// The GA stage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GaStageReport {
    /// Its best cost `J` (Eq 5.11: weighted energy and terminal errors).
    pub cost: f64,
    /// The energy of its best schedule flown in closed loop (J).
    pub energy_j: f64,
    /// Generations.
    pub generations: usize,
    /// Objective evaluations.
    pub evaluations: usize,
    /// Why it stopped (`max_generations`, `stall`, `fitness_limit`).
    pub stop: String,
    /// The closed loop's final state.
    pub terminal: EndpointReport,
    /// Surge references of its schedule, one per interval (m/s).
    pub schedule_u_mps: Vec<f64>,
    /// Heading references (deg).
    pub schedule_psi_deg: Vec<f64>,
    /// Heave references (m/s), 3D only.
    pub schedule_w_mps: Vec<f64>,
}

/// The SCP (interior-point) stage.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScpStageReport {
    /// How it ended, e.g. `converged`.
    pub status: String,
    /// Subproblems solved.
    pub iterations: usize,
    /// Accepted steps.
    pub accepted: usize,
    /// clarabel iterations over all subproblems.
    pub qp_iterations: u32,
    /// Energy of the result by the transcription's quadrature (J).
    pub energy_j: f64,
    /// l1 dynamics defect of the result.
    pub defect: f64,
    /// The cost `J` (Eq 5.11) after each accepted step.
    pub cost_history: Vec<f64>,
}

impl From<&ScpReport> for ScpStageReport {
    fn from(r: &ScpReport) -> Self {
        ScpStageReport {
            status: snake_name(&r.status),
            iterations: r.iterations,
            accepted: r.accepted,
            qp_iterations: r.qp_iterations,
            energy_j: r.energy,
            defect: r.defect,
            cost_history: r.history.clone(),
        }
    }
}

/// Terminal error of the solution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ErrorReport {
    /// Distance to the target (m).
    pub position_m: f64,
    /// Heading error (deg).
    pub heading_deg: f64,
    /// Surge speed error (m/s).
    pub surge_mps: f64,
    /// Heave speed error (m/s).
    pub heave_mps: f64,
}

/// A solved problem.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SolutionReport {
    /// `nonlinear` or `lti`.
    pub plant: String,
    /// `yaw_plane` or `3d`.
    pub space: String,
    /// Start state.
    pub from: EndpointReport,
    /// Target.
    pub to: EndpointReport,
    /// Horizon (s).
    pub t_f_s: f64,
    /// Intervals of the transcription.
    pub intervals: usize,
    /// Their length (s).
    pub interval_s: f64,
    /// Energy of the solution (J), Eq 5.9-5.10.
    pub energy_j: f64,
    /// Its end state.
    pub terminal: EndpointReport,
    /// Its terminal error.
    pub error: ErrorReport,
    /// `reached` or `missed` (against the tolerance).
    pub outcome: String,
    /// The GA stage.
    pub ga: GaStageReport,
    /// The SCP stage.
    pub scp: ScpStageReport,
    /// Wall time of the solve (s; 0 for a stored entry).
    pub solve_time_s: f64,
    /// Wall time of the GA stage (s).
    pub ga_time_s: f64,
    /// Optimal thrust commands per interval (N), one per thruster (`T1..T4` on the
    /// DST-R-100-4).
    pub commands_n: Vec<Thrusts>,
    /// The trajectory.
    pub trajectory: Vec<TrajectoryReport>,
}

impl From<&Solution> for SolutionReport {
    fn from(s: &Solution) -> Self {
        let n = s.intervals;
        // The GA's schedule has its own (coarser) intervals: u, psi (and w in 3D) blocks.
        let blocks = if s.space == crate::ocp::problem::Space::ThreeD {
            3
        } else {
            2
        };
        let n_ga = s.ga.schedule.len() / blocks;
        let sched = |k: usize, scale: f64| -> Vec<f64> {
            s.ga.schedule
                .iter()
                .skip(k * n_ga)
                .take(if k < blocks { n_ga } else { 0 })
                .map(|v| v * scale)
                .collect()
        };
        Self {
            plant: snake_name(&s.plant),
            space: snake_name(&s.space),
            from: (&s.from).into(),
            to: (&s.to).into(),
            t_f_s: s.t_f,
            intervals: n,
            interval_s: s.interval,
            energy_j: s.energy,
            terminal: (&s.terminal).into(),
            error: ErrorReport {
                position_m: s.error.position,
                heading_deg: s.error.heading_deg,
                surge_mps: s.error.surge,
                heave_mps: s.error.heave,
            },
            outcome: snake_name(&s.outcome),
            ga: GaStageReport {
                cost: s.ga.cost,
                energy_j: s.ga.energy,
                generations: s.ga.generations,
                evaluations: s.ga.evaluations,
                stop: crate::ocp::stage::ga_stop_code::name(&s.ga.stop),
                terminal: (&s.ga.terminal).into(),
                schedule_u_mps: sched(0, 1.0),
                schedule_psi_deg: sched(1, 180.0 / std::f64::consts::PI),
                schedule_w_mps: sched(2, 1.0),
            },
            scp: ScpStageReport::from(&s.scp),
            solve_time_s: s.solve_seconds,
            ga_time_s: s.ga_seconds,
            commands_n: s.commands.clone(),
            trajectory: s.trajectory.iter().map(trajectory_point).collect(),
        }
    }
}

fn trajectory_point(x: &crate::ocp::problem::TrajectorySample) -> TrajectoryReport {
    TrajectoryReport {
        time_s: x.t,
        x_m: x.pose[0],
        y_m: x.pose[1],
        z_m: x.pose[2],
        psi_deg: x.pose[3].to_degrees(),
        u_mps: x.vel[0],
        v_mps: x.vel[1],
        w_mps: x.vel[2],
        r_deg_s: x.vel[3].to_degrees(),
        thrust_n: x.thrust,
        command_n: x.command,
    }
}

/// A trajectory as rows `[t, x, y, z, psi_deg, u, w]`.
pub type Rows = [Vec<f64>; 7];

/// The rows of the solution's trajectory.
fn solution_rows(s: &Solution) -> Rows {
    let col = |f: &dyn Fn(&TrajectoryReport) -> f64| -> Vec<f64> {
        s.trajectory
            .iter()
            .map(|x| f(&trajectory_point(x)))
            .collect()
    };
    [
        col(&|p| p.time_s),
        col(&|p| p.x_m),
        col(&|p| p.y_m),
        col(&|p| p.z_m),
        col(&|p| p.psi_deg),
        col(&|p| p.u_mps),
        col(&|p| p.w_mps),
    ]
}

/// The figure of solution `s` against the GA's closed loop `ga` (rows as [`Rows`]): the path
/// with the start, the target and its tolerance circle, heading and surge speed against their
/// targets, and in 3D depth and heave speed too.
pub fn solution_figure(s: &Solution, ga: &Rows, tolerance_m: f64) -> String {
    let scp = solution_rows(s);
    let three = s.space == crate::ocp::problem::Space::ThreeD;
    let to = EndpointReport::from(&s.to);
    let from = EndpointReport::from(&s.from);
    let mut top = Panel::new("Path", "y east (m)", "x north (m)").equal_aspect();
    let mut psi = Panel::new("Heading", "t (s)", "psi (deg)");
    let mut u = Panel::new("Surge speed", "t (s)", "u (m/s)");
    let mut z = Panel::new("Depth", "t (s)", "z, depth (m)").inverted_y();
    let mut w = Panel::new("Heave speed", "t (s)", "w (m/s)");
    for (name, r) in [("GA closed loop", ga), ("SCP optimum", &scp)] {
        top.add(Series::line(name, r[2].clone(), r[1].clone()));
        psi.add(Series::line(name, r[0].clone(), r[4].clone()));
        u.add(Series::line(name, r[0].clone(), r[5].clone()));
        z.add(Series::line(name, r[0].clone(), r[3].clone()));
        w.add(Series::line(name, r[0].clone(), r[6].clone()));
    }
    top.marker(from.y_m, from.x_m, "start", Mark::Dot);
    top.marker(to.y_m, to.x_m, "target", Mark::Cross);
    top.circle(
        to.y_m,
        to.x_m,
        tolerance_m,
        &format!("tolerance ({tolerance_m} m)"),
    );
    let t_f = s.t_f;
    for (p, v, name) in [
        (&mut psi, to.psi_deg, "target psi_f"),
        (&mut u, to.u_mps, "target u_f"),
        (&mut z, to.z_m, "target z_f"),
        (&mut w, to.w_mps, "target w_f"),
    ] {
        p.marker(t_f, v, name, Mark::Cross);
    }
    let title = format!(
        "Energy-optimal manoeuvre on the {} plant, t_f = {:.1} s: GA closed loop {:.0} J, SCP \
         optimum {:.0} J",
        s.plant.name(),
        s.t_f,
        s.ga.energy,
        s.energy
    );
    let mut fig = Figure::new(&title, 3);
    fig.add(top);
    fig.add(psi);
    fig.add(u);
    if three {
        fig.add(z);
        fig.add(w);
    }
    fig.render()
}
