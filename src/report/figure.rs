//! The figure of a mission run ([`mission_figure`]): the top view, depth, speeds, heading, yaw
//! rate and thrusts over time, and with the EKF in the loop its estimate against the truth and
//! its errors within their 3-sigma bounds.

use super::nav_error;
use super::svg::{Figure, Mark, Panel, Series};
use crate::guidance::mission::Record;
use crate::guidance::mission::{MissionResult, NavTrace};
use crate::guidance::WaypointOutcome;
use crate::scenario::Scenario;

/// What a mission figure marks besides the run itself.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Marks {
    /// Times (s) at which the OC guidance started a database entry (marked on the path).
    pub entry_starts: Vec<f64>,
}

/// The mission figure of run `r` of scenario `s` by `method`, with `marks`: the panels of the
/// module docs, two per row.
pub fn mission_figure(s: &Scenario, method: &str, r: &MissionResult, marks: &Marks) -> String {
    let t: Vec<f64> = r.log.iter().map(|x| x.sample.t).collect();
    let nav = if r.nav.is_some() {
        " (EKF navigation)"
    } else {
        ""
    };
    let title = format!("{} - {}{nav}", s.name, method.to_uppercase());
    let mut fig = Figure::new(&title, 2);
    fig.add(top_view(s, r, marks));
    for p in time_panels(s, r, &t) {
        fig.add(p);
    }
    if let Some(nav) = &r.nav {
        for p in nav_panels(r, nav, &t) {
            fig.add(p);
        }
    }
    fig.render()
}

/// One column of the log.
fn column(r: &MissionResult, f: impl Fn(&Record) -> f64) -> Vec<f64> {
    r.log.iter().map(f).collect()
}

/// One column of the navigation estimate `[x, y, z, psi]`, over the log's length.
fn estimate(nav: &NavTrace, i: usize, scale: f64) -> Vec<f64> {
    nav.records.iter().map(|n| scale * n.estimate[i]).collect()
}

/// Top view, east (y) to the right, north (x) up: the path (and the EKF's estimate of it), the
/// route, the start, waypoints, the circles of acceptance and `rho_max`, missed waypoints, the
/// obstacles and where OC entries started.
fn top_view(s: &Scenario, r: &MissionResult, marks: &Marks) -> Panel {
    let wps = s.waypoints_ned();
    let start = s.initial.position;
    let mut top = Panel::new("Top view", "y east (m)", "x north (m)").equal_aspect();
    let path = if r.nav.is_some() { "true path" } else { "path" };
    top.add(Series::line(
        path,
        column(r, |x| x.sample.eta[1]),
        column(r, |x| x.sample.eta[0]),
    ));
    if let Some(nav) = &r.nav {
        top.add(
            Series::line("EKF estimate", estimate(nav, 1, 1.0), estimate(nav, 0, 1.0)).dashed(),
        );
    }
    let mut route_y = vec![start[1]];
    let mut route_x = vec![start[0]];
    route_y.extend(wps.iter().map(|w| w[1]));
    route_x.extend(wps.iter().map(|w| w[0]));
    top.add(Series::line("route", route_y, route_x).dashed());
    top.marker(start[1], start[0], "start", Mark::Dot);
    let rho = format!("acceptance circle (rho = {} m)", s.route.acceptance_radius);
    let rho_max = format!("miss circle (rho_max = {} m)", s.rho_max());
    for (k, w) in wps.iter().enumerate() {
        top.marker(w[1], w[0], "waypoint", Mark::Square);
        top.circle(w[1], w[0], s.route.acceptance_radius, &rho);
        top.circle(w[1], w[0], s.rho_max(), &rho_max);
        if matches!(r.outcomes.get(k), Some(WaypointOutcome::Missed { .. })) {
            top.marker(w[1], w[0], "missed waypoint", Mark::Cross);
        }
    }
    draw_obstacles(&mut top, s);
    for &t in &marks.entry_starts {
        if let Some(rec) = r
            .log
            .iter()
            .min_by(|a, b| (a.sample.t - t).abs().total_cmp(&(b.sample.t - t).abs()))
        {
            let e = &rec.sample.eta;
            top.marker(e[1], e[0], "OC entry start", Mark::Triangle);
        }
    }
    top
}

/// The `[[obstacle]]` circles and polygons of `s` on a top view, a layer (legend entry,
/// colour) each.
pub fn draw_obstacles(top: &mut Panel, s: &Scenario) {
    for (i, (spec, ob)) in s.obstacles.iter().zip(s.obstacles()).enumerate() {
        let label = obstacle_label(i, &spec.name, spec.depth);
        match &ob.shape {
            crate::world::Shape::Circle { center, radius } => {
                top.circle(center[1], center[0], *radius, &label);
            }
            crate::world::Shape::Polygon { vertices } => {
                let mut ys: Vec<f64> = vertices.iter().map(|v| v[1]).collect();
                let mut xs: Vec<f64> = vertices.iter().map(|v| v[0]).collect();
                ys.push(vertices[0][1]);
                xs.push(vertices[0][0]);
                top.add(Series::line(&label, ys, xs));
            }
        }
    }
}

/// The legend label of obstacle `i` (0-based): `obstacle rock`, or `obstacle 2` without a
/// name, with its depth range if it has one (`obstacle reef, z 2-30 m`).
fn obstacle_label(i: usize, name: &str, depth: Option<[f64; 2]>) -> String {
    let name = if name.is_empty() {
        format!("obstacle {}", i + 1)
    } else {
        format!("obstacle {name}")
    };
    match depth {
        Some([top, bottom]) => format!("{name}, z {top}-{bottom} m"),
        None => name,
    }
}

/// Depth, speeds, heading, yaw rate and thrusts against time `t`; depth and heading with the
/// EKF's estimate when it navigated.
fn time_panels(s: &Scenario, r: &MissionResult, t: &[f64]) -> [Panel; 5] {
    let line =
        |label: &str, f: &dyn Fn(&Record) -> f64| Series::line(label, t.to_vec(), column(r, f));
    let deg = 180.0 / std::f64::consts::PI;
    let truth = if r.nav.is_some() { " (true)" } else { "" };
    let mut depth = Panel::new("Depth", "t (s)", "z, depth (m)").inverted_y();
    depth.add(line(&format!("z{truth}"), &|x| x.sample.eta[2]));
    let mut heading = Panel::new("Heading", "t (s)", "psi (deg, continuous)");
    heading.add(line(&format!("psi{truth}"), &|x| x.sample.eta[5] * deg));
    if let Some(nav) = &r.nav {
        let n = nav.records.len().min(t.len());
        depth.add(
            Series::line(
                "z EKF",
                t[..n].to_vec(),
                estimate(nav, 2, 1.0)[..n].to_vec(),
            )
            .dashed(),
        );
        heading.add(
            Series::line(
                "psi EKF",
                t[..n].to_vec(),
                estimate(nav, 3, deg)[..n].to_vec(),
            )
            .dashed(),
        );
    }
    let mut speeds = Panel::new("Body speeds", "t (s)", "speed (m/s)");
    speeds.add(line("u surge", &|x| x.sample.nu[0]));
    speeds.add(line("v sway", &|x| x.sample.nu[1]));
    speeds.add(line("w heave", &|x| x.sample.nu[2]));
    let mut rate = Panel::new("Yaw rate", "t (s)", "r (deg/s)");
    rate.add(line("r", &|x| x.sample.nu[5] * deg));
    let mut thrusts = Panel::new("Thrusts", "t (s)", "thrust (N)");
    for (i, name) in thruster_names(s, r).iter().enumerate() {
        thrusts.add(line(name, &|x| x.sample.thrust[i]));
    }
    [depth, speeds, heading, rate, thrusts]
}

/// The names of the run's thrusters: the scenario's vehicle's if it has as many, else `T<i>`.
fn thruster_names(s: &Scenario, r: &MissionResult) -> Vec<String> {
    let n = r.log.first().map_or(0, |x| x.sample.thrust.len());
    match s.vehicle_params() {
        Ok(p) if p.thrusters.len() == n => {
            p.thrusters.units().iter().map(|u| u.name.clone()).collect()
        }
        _ => (1..=n).map(|i| format!("T{i}")).collect(),
    }
}

/// The EKF's estimation errors (true - estimate) with their 3-sigma bounds: x and y; z and psi.
fn nav_panels(r: &MissionResult, nav: &NavTrace, t: &[f64]) -> [Panel; 2] {
    let n = nav.records.len().min(r.log.len());
    let t = &t[..n];
    let e = |i: usize, scale: f64| -> Vec<f64> {
        (0..n)
            .map(|k| scale * nav_error(&r.log[k], nav, k, i))
            .collect()
    };
    let b = |i: usize, sign: f64, scale: f64| -> Vec<f64> {
        (0..n)
            .map(|k| sign * 3.0 * scale * nav.records[k].std[i])
            .collect()
    };
    let bounds = |p: &mut Panel, i: usize, name: &str, scale: f64| {
        let label = format!("+-3 sigma {name}");
        p.add(Series::line(&label, t.to_vec(), b(i, 1.0, scale)).dashed());
        p.add(Series::line(&label, t.to_vec(), b(i, -1.0, scale)).dashed());
    };
    let mut pos = Panel::new(
        "Position estimation error (true - EKF)",
        "t (s)",
        "error (m)",
    );
    pos.add(Series::line("x error", t.to_vec(), e(0, 1.0)));
    pos.add(Series::line("y error", t.to_vec(), e(1, 1.0)));
    bounds(&mut pos, 0, "x", 1.0);
    bounds(&mut pos, 1, "y", 1.0);
    let deg = 180.0 / std::f64::consts::PI;
    let mut hd = Panel::new(
        "Depth and heading error (true - EKF)",
        "t (s)",
        "error (m, deg)",
    );
    hd.add(Series::line("z error (m)", t.to_vec(), e(2, 1.0)));
    hd.add(Series::line("psi error (deg)", t.to_vec(), e(3, deg)));
    bounds(&mut hd, 2, "z (m)", 1.0);
    bounds(&mut hd, 3, "psi (deg)", deg);
    [pos, hd]
}
