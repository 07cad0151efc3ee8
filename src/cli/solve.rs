//! `rov-oc solve --from X,Y,U,PSI_DEG --to X,Y,U,PSI_DEG [--json] [--plot FILE.svg]`: solve one
//! energy-optimal control problem (GA, then the interior-point stage) and print the table the
//! thesis prints (Tables 5.1-5.3). The 3D form takes `X,Y,Z,U,PSI_DEG,W` for both ends.

use super::CliResult;
use rov_oc::control::AutopilotGains;
use rov_oc::ocp::ga::GaSettings;
use rov_oc::ocp::interior::InteriorSettings;
use rov_oc::ocp::problem::{Endpoint, OcpSettings, Problem, Space};
use rov_oc::ocp::solve::{default_ga_settings, evaluate_schedule, solve, Solution};
use rov_oc::report::svg::{Figure, Panel, Series};
use rov_oc::vehicle::VehicleParams;
use std::fmt::Write as _;
use std::path::PathBuf;

/// Arguments of `rov-oc solve`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Start: `X,Y,U,PSI_DEG` (yaw plane) or `X,Y,Z,U,PSI_DEG,W` (3D), metres, m/s, degrees.
    #[arg(long, allow_hyphen_values = true)]
    pub from: String,
    /// Target, in the same form as `--from`.
    #[arg(long, allow_hyphen_values = true)]
    pub to: String,
    /// GA seed.
    #[arg(long, default_value_t = default_ga_settings().seed)]
    pub seed: u64,
    /// Print the solution as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write an SVG: GA and interior-point paths, heading and speed over time.
    #[arg(long)]
    pub plot: Option<PathBuf>,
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

/// The table of Tables 5.1-5.3: desired, GA, interior point, with cost.
pub fn table(s: &Solution, ga: &Solution) -> String {
    let mut o = String::new();
    let three = s.space == Space::ThreeD;
    let head = if three {
        "           X (m)     Y (m)     Z (m)   u (m/s)   psi (deg)  w (m/s)      Cost"
    } else {
        "           X (m)     Y (m)   psi (deg)  u (m/s)      Cost"
    };
    let _ = writeln!(o, "{head}");
    let row = |o: &mut String, name: &str, e: &Endpoint, cost: Option<f64>| {
        let c = cost.map_or(String::new(), |c| format!("{c:10.4}"));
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
    row(&mut o, "GA", &ga.terminal, Some(s.ga.cost));
    row(&mut o, "IPA", &s.terminal, Some(s.interior.cost));
    let _ = writeln!(
        o,
        "t_f {:.2} s, n = {}; terminal error {:.3} m, {:+.3} deg, {:+.4} m/s; energy {:.1} J; {:?}",
        s.t_f,
        s.intervals,
        s.error.position,
        s.error.heading_deg,
        s.error.surge,
        s.energy,
        s.outcome
    );
    let _ = writeln!(
        o,
        "GA: {} generations, {} evaluations ({:?}); interior point: {} iterations, {} evaluations, {}; {:.2} s",
        s.ga.generations, s.ga.evaluations, s.ga.stop, s.interior.iterations, s.interior.evaluations,
        s.interior.status, s.solve_seconds
    );
    o
}

fn figure(s: &Solution, ga: &Solution) -> String {
    let mut top = Panel::new("Path", "y east (m)", "x north (m)").equal_aspect();
    let mut psi = Panel::new("Heading", "t (s)", "deg");
    let mut u = Panel::new("Surge speed", "t (s)", "m/s");
    for (name, sol) in [("GA", ga), ("IPA", s)] {
        let col = |f: &dyn Fn(&rov_oc::ocp::problem::TrajectorySample) -> f64| -> Vec<f64> {
            sol.trajectory.iter().map(f).collect()
        };
        let t = col(&|x| x.t);
        top.add(Series::line(name, col(&|x| x.pose[1]), col(&|x| x.pose[0])));
        psi.add(Series::line(
            name,
            t.clone(),
            col(&|x| x.pose[3].to_degrees()),
        ));
        u.add(Series::line(name, t, col(&|x| x.vel[0])));
    }
    top.circle(s.to.y, s.to.x, 0.5, 2);
    let mut fig = Figure::new("Energy-optimal control problem: GA and interior point", 3);
    fig.add(top);
    fig.add(psi);
    fig.add(u);
    fig.render()
}

/// Run `rov-oc solve`.
pub fn run(a: Args) -> CliResult {
    let (from, s1) = parse_endpoint("--from", &a.from)?;
    let (to, s2) = parse_endpoint("--to", &a.to)?;
    if s1 != s2 {
        return Err(
            "--from and --to must both be yaw-plane (4 values) or both 3D (6 values)".into(),
        );
    }
    let p = VehicleParams::dst_r100_4();
    let problem = Problem::new(
        from,
        to,
        s1,
        OcpSettings::default(),
        &p,
        AutopilotGains::default(),
    )?;
    let ga_settings = GaSettings {
        seed: a.seed,
        ..default_ga_settings()
    };
    let s = solve(&problem, &ga_settings, &InteriorSettings::default())?;
    let ga = evaluate_schedule(&problem, &s.ga.schedule);
    if let Some(path) = &a.plot {
        rov_oc::atomic::write_atomic(path, figure(&s, &ga).as_bytes())
            .map_err(|e| format!("{}: cannot write SVG: {e}", path.display()))?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&s)?);
    } else {
        print!("{}", table(&s, &ga));
    }
    Ok(())
}
