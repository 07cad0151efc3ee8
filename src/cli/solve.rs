//! `rov-oc solve --from X,Y,U,PSI_DEG --to X,Y,U,PSI_DEG [--plant nonlinear|lti]
//! [--params FILE] [--seed S] [--json] [--plot FILE.svg]`: solve one energy-optimal control problem (GA, then the SCP stage) and
//! print the table the thesis prints (Tables 5.1-5.3). The 3D form takes `X,Y,Z,U,PSI_DEG,W`
//! for both ends. Boundary conditions outside the documented ranges
//! (`ocp::problem::ranges`, Eq 5.13, 5.25) are refused with the field named.

use super::common::{print_json, vehicle, DEFAULT_SEED};
use super::output::out;
use super::output::{claim_stdout, Output};
use super::CliResult;
use rov_oc::control::AutopilotGains;
use rov_oc::ocp::describe::describe;
use rov_oc::ocp::ga::GaSettings;
use rov_oc::ocp::problem::{Endpoint, OcpSettings, PlantKind, Problem, Space};
use rov_oc::ocp::scp::ScpSettings;
use rov_oc::ocp::solve::{default_ga_settings, solve, Solution};
use rov_oc::report::ocp::{solution_figure, ProblemReport, Rows, SolutionReport};
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `rov-oc solve`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:
  rov-oc solve --from 0,0,0,0 --to 20,40,0.8,60                 Table 5.1's problem
  rov-oc solve --from 0,0,0.4,10 --to 30,10,0.6,40 --plant lti   on the thesis' LTI model
  rov-oc solve --from 0,0,0,0.6,10,0 --to 30,20,10,0,40,0.2 --plot 3d.svg   3D (Table 5.3)
  rov-oc solve --from 0,0,0,0 --to 20,40,0.8,60 --params my_rov.toml --json

Angles are degrees, speeds m/s, positions metres (x north, y east, z depth).")]
pub struct Args {
    /// Start: `X,Y,U,PSI_DEG` (yaw plane) or `X,Y,Z,U,PSI_DEG,W` (3D), metres, m/s, degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub from: String,
    /// Target, in the same form as `--from`.
    #[arg(long, allow_hyphen_values = true)]
    pub to: String,
    /// GA seed.
    #[arg(long, default_value_t = DEFAULT_SEED)]
    pub seed: u64,
    /// The plant: `nonlinear` (the vehicle that is flown) or `lti` (the thesis' LTI model).
    #[arg(long, default_value = "nonlinear", value_parser = parse_plant)]
    pub plant: PlantKind,
    /// The vehicle: a parameter file (TOML or JSON, as `rov-oc params` prints it); default the
    /// DST-R-100-4.
    #[arg(long, value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Print the problem and the solution as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write an SVG: GA and SCP paths with start and target, heading and speed over time
    /// against their targets (3D: depth and heave speed too).
    #[arg(long, value_name = "FILE")]
    pub plot: Option<PathBuf>,
}

fn parse_plant(s: &str) -> Result<PlantKind, String> {
    match s {
        "nonlinear" => Ok(PlantKind::Nonlinear),
        "lti" => Ok(PlantKind::Lti),
        other => Err(format!("unknown plant {other:?} (use nonlinear or lti)")),
    }
}

/// Parse `X,Y,U,PSI_DEG` or `X,Y,Z,U,PSI_DEG,W`.
pub fn parse_endpoint(flag: &str, text: &str) -> Result<(Endpoint, Space), String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{flag} {text:?}: expected comma-separated numbers"))?;
    match v.as_slice() {
        [x, y, u, psi] => Ok((
            Endpoint {
                x: *x,
                y: *y,
                u: *u,
                psi: psi.to_radians(),
                ..Endpoint::default()
            },
            Space::YawPlane,
        )),
        [x, y, z, u, psi, w] => Ok((
            Endpoint {
                x: *x,
                y: *y,
                z: *z,
                u: *u,
                psi: psi.to_radians(),
                w: *w,
            },
            Space::ThreeD,
        )),
        _ => Err(format!(
            "{flag} {text:?}: expected 4 values X,Y,U,PSI_DEG or 6 values X,Y,Z,U,PSI_DEG,W, got {}",
            v.len()
        )),
    }
}

/// The table of Tables 5.1-5.3: desired, GA (closed loop), SCP, with the energy.
pub fn table(s: &Solution) -> String {
    let mut o = String::new();
    let three = s.space == Space::ThreeD;
    let head = if three {
        "           X (m)     Y (m)     Z (m)   u (m/s)   psi (deg)  w (m/s)  Energy (J)"
    } else {
        "           X (m)     Y (m)   psi (deg)  u (m/s)  Energy (J)"
    };
    let _ = writeln!(o, "{head}");
    let row = |o: &mut String, name: &str, e: &Endpoint, energy: Option<f64>| {
        let c = energy.map_or(String::new(), |c| format!("{c:10.2}"));
        if three {
            let _ = writeln!(
                o,
                "{name:<8}{:9.4} {:9.4} {:9.4} {:9.4} {:11.4} {:8.4} {c}",
                e.x,
                e.y,
                e.z,
                e.u,
                e.psi.to_degrees(),
                e.w
            );
        } else {
            let _ = writeln!(
                o,
                "{name:<8}{:9.4} {:9.4} {:11.4} {:8.4} {c}",
                e.x,
                e.y,
                e.psi.to_degrees(),
                e.u
            );
        }
    };
    row(&mut o, "Desired", &s.to, None);
    row(&mut o, "GA", &s.ga.terminal, Some(s.ga.energy));
    row(&mut o, "SCP", &s.terminal, Some(s.energy));
    let _ = writeln!(
        o,
        "plant {}, t_f {:.2} s, {} intervals of {:.3} s; terminal error {:.3} m, {:+.3} deg, \
         {:+.4} m/s; {:?}",
        s.plant.name(),
        s.t_f,
        s.intervals,
        s.interval,
        s.error.position,
        s.error.heading_deg,
        s.error.surge,
        s.outcome
    );
    let _ = writeln!(
        o,
        "GA: {} generations, {} evaluations ({:?}), cost {:.3}; SCP: {} in {} subproblems ({} \
         clarabel iterations); {:.3} s ({:.3} s GA)",
        s.ga.generations,
        s.ga.evaluations,
        s.ga.stop,
        s.ga.cost,
        s.scp.status,
        s.scp.iterations,
        s.scp.qp_iterations,
        s.solve_seconds,
        s.ga_seconds
    );
    o
}

/// The GA's best schedule flown in closed loop, as figure rows.
fn ga_rows(problem: &Problem, s: &Solution) -> Rows {
    let mut rows: Rows = Default::default();
    problem.simulate(&s.ga.schedule, |st, _| {
        let q = &st.q;
        for (r, v) in rows
            .iter_mut()
            .zip([st.t, q[0], q[1], q[2], q[3].to_degrees(), q[4], q[6]])
        {
            r.push(v);
        }
    });
    rows
}

/// Run `rov-oc solve`.
pub fn run(a: Args) -> CliResult {
    let plot = Output::optional("--plot", a.plot.as_ref())?;
    claim_stdout(&[plot.as_ref()], a.json.then_some("--json"))?;
    let (from, s1) = parse_endpoint("--from", &a.from)?;
    let (to, s2) = parse_endpoint("--to", &a.to)?;
    if s1 != s2 {
        return Err(
            "--from and --to must both be yaw-plane (4 values) or both 3D (6 values)".into(),
        );
    }
    let p = vehicle(a.params.as_ref(), None)?;
    let settings = OcpSettings {
        plant: a.plant,
        ..OcpSettings::default()
    };
    let problem = Problem::new(from, to, s1, settings, &p, AutopilotGains::default())?;
    let ga_settings = GaSettings {
        seed: a.seed,
        ..default_ga_settings()
    };
    let s = solve(&problem, &ga_settings, &ScpSettings::default())?;
    if let Some(o) = &plot {
        let tol = problem.settings.tolerance.position;
        let svg = solution_figure(&s, &ga_rows(&problem, &s), tol);
        o.write(svg.as_bytes(), "SVG")?;
    }
    if a.json {
        let d = describe(&problem.settings, p.thrusters.all().thrust_bounds(), &s);
        return print_json(serde_json::json!({
            "vehicle": p.name,
            "problem": ProblemReport::from(&d),
            "solution": SolutionReport::from(&s),
        }));
    }
    out!("{}", table(&s))?;
    Ok(())
}
