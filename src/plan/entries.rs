//! The bottom rung of the plan (docs/decisions.md, D82): the route's legs flown as the
//! database's entries are, without solving anything. Each leg from the pass state before it
//! (the start, or the previous pass point on the previous leg's bearing at its run's speed)
//! takes the entry Algorithm 2 selects for the next pass point ([`Lookup::select`], with the
//! leg's run speed as the final speed) and plays it in its frame; then a straight run along
//! the line to the pass point at the run's speed. A heading error below the grid's smallest
//! bin is a straight run alone. The last leg, when it must end on final values, is solved as
//! its own OCP, as WPG-OC solves its final leg ([`super::solve_legs_between`]).

use super::route::Route;
use super::{FlownLeg, Mission, PassState, PlanError, PlanSettings};
use crate::control::distribution::{Allocator, Forces, GAMMA_UNRESTRICTED};
use crate::db::lookup::{Frame, Lookup, Query, Selection};
use crate::ocp::plant::{idx, ReducedModel};
use crate::ocp::problem::TrajectorySample;
use crate::vehicle::thrusters::{ThrusterSet, Thrusts};
use crate::vehicle::VehicleParams;

/// A sampled straight run from `a` to `b` at `speed` from time `t0`, every `dt` or finer, at the
/// surge trim of `model` (in still water).
fn straight(
    model: &ReducedModel,
    (a, b): ([f64; 2], [f64; 2]),
    speed: f64,
    t0: f64,
    dt: f64,
) -> Vec<TrajectorySample> {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy);
    let psi = dy.atan2(dx);
    let time = l / speed.max(1e-3);
    let n = (time / dt).ceil().max(1.0) as usize;
    let trim = model.thrusters.expand(&model.surge_trim(speed));
    (0..=n)
        .map(|k| {
            let f = k as f64 / n as f64;
            TrajectorySample {
                t: t0 + f * time,
                pose: [a[0] + f * dx, a[1] + f * dy, 0.0, psi],
                vel: [speed, 0.0, 0.0, 0.0],
                thrust: trim,
                command: trim,
            }
        })
        .collect()
}

/// The thrusts that give the mirror image of the forces of thrusts `t` (in layout order): the
/// same surge and heave forces, the opposite sway force and yaw moment, as WPG-OC plays a
/// mirrored entry ([`crate::guidance::oc`]), distributed by the vehicle's allocator (on the
/// DST-R-100-4, `[T2, T1, -T3, T4]`).
fn mirrored(alloc: &Allocator, thrusters: &ThrusterSet, t: &Thrusts) -> Thrusts {
    let f = Forces::of_tau(thrusters.tau(t).as_slice());
    let f = Forces {
        y: -f.y,
        n: -f.n,
        ..f
    };
    alloc.distribute(GAMMA_UNRESTRICTED, &f)
}

/// An entry's trajectory in the world frame `f` ([`Frame::position`], headings continuous
/// from the frame's), sway speed, yaw rate and the thrusts' sway force and yaw moment mirrored
/// when the frame is ([`mirrored`]).
fn in_frame(
    samples: &[TrajectorySample],
    f: &Frame,
    params: &VehicleParams,
) -> Vec<TrajectorySample> {
    let alloc = Allocator::new(&params.thrusters);
    let all = params.thrusters.all();
    let mirror = |c: &Thrusts| {
        if f.mirrored {
            mirrored(&alloc, all, c)
        } else {
            *c
        }
    };
    let sign = if f.mirrored { -1.0 } else { 1.0 };
    let mut prev = f.psi0;
    samples
        .iter()
        .map(|s| {
            let p = f.position(s.pose[0], s.pose[1]);
            // Continuous from the frame's heading, whatever the entry's wrap.
            let psi = f.psi0 + sign * s.pose[3];
            prev += crate::vehicle::kinematics::wrap_pi(psi - prev);
            TrajectorySample {
                t: s.t,
                pose: [p[0], p[1], s.pose[2], prev],
                vel: [s.vel[0], sign * s.vel[1], s.vel[2], sign * s.vel[3]],
                thrust: mirror(&s.thrust),
                command: mirror(&s.command),
            }
        })
        .collect()
}

/// The route's legs as entries (module docs), with Algorithm 2's distance constant `kappa`.
pub fn entry_legs(
    m: &Mission,
    params: &VehicleParams,
    route: &Route,
    lookup: &Lookup,
    kappa: f64,
    s: &PlanSettings,
) -> Result<Vec<FlownLeg>, PlanError> {
    let model = ReducedModel::new(
        crate::ocp::plant::PlantKind::Nonlinear,
        crate::ocp::plant::Space::YawPlane,
        params,
        m.current,
    );
    let dt = s.leg.sample_interval;
    let (mut p0, mut psi0, mut u0) = (m.start.position(), m.start.q[idx::PSI], m.start.q[idx::U]);
    let mut out = Vec::with_capacity(route.pass.len());
    let finals = m.final_heading.is_some() || m.final_speed.is_some();
    for (j, (&pass, run)) in route.pass.iter().zip(&route.runs).enumerate() {
        if j + 1 == route.pass.len() && finals {
            out.push(final_leg(m, params, (p0, psi0, u0), pass, run.time, s)?);
            break;
        }
        let q = Query {
            x: p0[0],
            y: p0[1],
            psi: psi0,
            u: u0,
            waypoint: pass,
            final_speed: run.water,
            kappa,
            rho: s.pass_radius,
        };
        let sel = lookup
            .select(&q)
            .map_err(|e| PlanError::Solver(e.to_string()))?;
        let (mut samples, mut energy) = (Vec::new(), 0.0);
        if let Selection::Entry(e) = sel {
            if let Some(entry) = lookup.entry(e.index) {
                samples = in_frame(&entry.solution.trajectory, &e.frame, params);
                energy = entry.solution.energy;
            }
        }
        let (a, t0) = samples
            .last()
            .map_or((p0, 0.0), |e| ([e.pose[0], e.pose[1]], e.t));
        let tail = straight(&model, (a, pass), run.ground, t0, dt);
        let tail_time = tail.last().map_or(0.0, |x| x.t) - t0;
        energy += run.energy * tail_time / run.time.max(1e-9);
        psi0 = tail.last().map_or(psi0, |x| x.pose[3]);
        samples.extend(tail.into_iter().skip(usize::from(!samples.is_empty())));
        let time = samples.last().map_or(0.0, |x| x.t);
        out.push(FlownLeg {
            waypoint: j,
            time,
            pass,
            speed: run.water,
            energy,
            samples,
        });
        (p0, u0) = (pass, run.water);
    }
    Ok(out)
}

/// The last leg to the final values, solved as its own OCP from the steady pass state `from`.
fn final_leg(
    m: &Mission,
    params: &VehicleParams,
    (p0, psi0, u0): ([f64; 2], f64, f64),
    pass: [f64; 2],
    time: f64,
    s: &PlanSettings,
) -> Result<FlownLeg, PlanError> {
    let model = ReducedModel::new(
        crate::ocp::plant::PlantKind::Nonlinear,
        crate::ocp::plant::Space::YawPlane,
        params,
        m.current,
    );
    let start = super::leg::LegState::steady(&model, p0, psi0, u0);
    let from = Mission {
        start,
        waypoints: vec![pass],
        ..m.clone()
    };
    let b = (pass[1] - p0[1]).atan2(pass[0] - p0[0]);
    let p = PassState {
        point: pass,
        heading: m.final_heading.unwrap_or(b),
        speed: m.final_speed.unwrap_or(u0),
        time,
        energy: 0.0,
        seed: None,
    };
    let mut legs = super::solve_legs_between(&from, params, &[p], s)?;
    let mut l = legs.pop().ok_or(PlanError::Solver("no final leg".into()))?;
    l.waypoint = m.waypoints.len() - 1;
    Ok(l)
}
