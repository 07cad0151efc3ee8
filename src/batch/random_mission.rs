//! Seeded random missions: the scenarios [`super::missions`] flies.
//!
//! Mission `i` of seed `s` is drawn from ChaCha8 seeded with `s` on stream `i`, so it does not
//! depend on how many missions are drawn, in which order, or on how many threads fly them.
//!
//! A mission is a [`Scenario`] (validated, so every mission is a file `rov-oc guide` would
//! accept), drawn as follows ([`MissionSpec`] holds every range):
//!
//! * **plane**: yaw plane, pitch plane or 3D, with the weights of [`MissionSpec::planes`];
//! * **route**: 2-10 waypoints as a random walk from the start, each leg 5-120 m long in a
//!   uniform direction (pitch plane: forwards or backwards along the plane, at a slope limited
//!   by the heave speed), every waypoint within [`MissionSpec::extent`] of the start;
//!   depths 2-60 m in the pitch plane and 3D;
//! * **start**: uniform heading, at rest; cruise speed 0.4-1.0 m/s; acceptance radius 1.2, 2
//!   or 3 m (`rho_max = 2 rho`);
//! * **current**: with probability [`MissionSpec::current_probability`] a constant horizontal
//!   current of uniform direction and a speed up to [`MissionSpec::current_max`], below the
//!   cruise speed (scenario validation refuses currents a waypoint upstream could not beat);
//! * **obstacles**: in the yaw plane (and in 3D with [`MissionSpec::obstacles_in_3d`]), with
//!   probability [`MissionSpec::obstacle_probability`], 1-3 circles of radius 2-6 m through the
//!   water column on legs longer than 40 m, centred near the leg, clear of every waypoint and
//!   of the start by 8 m plus the radius;
//! * **final values**: `u_f` (0.2-0.8 m/s; none in the pitch plane when the last leg runs back
//!   along the held heading, since Algorithm 1 flies it in reverse and `u_f >= 0`) and
//!   `psi_f` (uniform; yaw plane and 3D), each with probability
//!   [`MissionSpec::final_probability`];
//! * **limits**: `t_max` is three times the route length over the slowest ground speed plus
//!   300 s, `stuck_time` the scenario default (60 s).

use crate::guidance::Plane;
use crate::scenario::{Current, Final, Initial, ObstacleSpec, Route, Scenario, SimSection};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::f64::consts::PI;

/// The distribution of the random missions (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MissionSpec {
    /// Weights of yaw plane, pitch plane and 3D.
    pub planes: [f64; 3],
    /// Number of waypoints, inclusive range.
    pub waypoints: (usize, usize),
    /// Leg length range (m).
    #[serde(rename = "leg_m")]
    pub leg: (f64, f64),
    /// Largest horizontal distance of a waypoint from the start (m).
    #[serde(rename = "extent_m")]
    pub extent: f64,
    /// Depth range in the pitch plane and 3D (m).
    #[serde(rename = "depth_m")]
    pub depth: (f64, f64),
    /// Cruise speed range (m/s).
    #[serde(rename = "cruise_mps")]
    pub cruise: (f64, f64),
    /// Probability of a current.
    pub current_probability: f64,
    /// Largest current speed (m/s).
    #[serde(rename = "current_max_mps")]
    pub current_max: f64,
    /// Probability of obstacles (yaw plane, and 3D with `obstacles_in_3d`).
    pub obstacle_probability: f64,
    /// Obstacles in 3D missions too. Off by default, so that the default missions of a seed
    /// stay what they were when 3D missions had none; the 3D missions of a seed then differ
    /// from the obstacle draw on.
    #[serde(rename = "obstacles_in_3d")]
    pub obstacles_in_3d: bool,
    /// Probability of each final value (`u_f`, `psi_f`).
    pub final_probability: f64,
}

impl Default for MissionSpec {
    /// Equal weights of the three planes, 2-10 waypoints, legs 5-120 m within 300 m of the
    /// start, depths 2-60 m, cruise 0.4-1.0 m/s, a current up to 0.3 m/s in 60 % of the
    /// missions, obstacles in 25 % of the yaw-plane ones (none in 3D), each final value in 70 %.
    fn default() -> Self {
        Self {
            planes: [1.0, 1.0, 1.0],
            waypoints: (2, 10),
            leg: (5.0, 120.0),
            extent: 300.0,
            depth: (2.0, 60.0),
            cruise: (0.4, 1.0),
            current_probability: 0.6,
            current_max: 0.3,
            obstacle_probability: 0.25,
            obstacles_in_3d: false,
            final_probability: 0.7,
        }
    }
}

/// The acceptance radii a mission draws from (m): the default two vehicle lengths, 2 m and the
/// 3 m of the thesis' OC maps.
pub const ACCEPTANCE_RADII: [f64; 3] = [crate::guidance::DEFAULT_ACCEPTANCE_RADIUS, 2.0, 3.0];

/// The stream of mission `index` of `seed`.
fn rng_for(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index);
    rng
}

fn pick_plane(rng: &mut ChaCha8Rng, w: &[f64; 3]) -> Plane {
    let total: f64 = w.iter().sum();
    let x = rng.random::<f64>() * total;
    if x < w[0] {
        Plane::Yaw
    } else if x < w[0] + w[1] {
        Plane::Pitch
    } else {
        Plane::ThreeD
    }
}

/// A random walk of waypoints `[x, y, z]` from `start` (see the module docs); `psi0` is the
/// pitch plane's direction.
fn route(
    rng: &mut ChaCha8Rng,
    spec: &MissionSpec,
    plane: Plane,
    start: [f64; 3],
    psi0: f64,
    heave: f64,
) -> Vec<[f64; 3]> {
    let n = rng.random_range(spec.waypoints.0..=spec.waypoints.1.max(spec.waypoints.0));
    let mut out: Vec<[f64; 3]> = Vec::with_capacity(n);
    let mut p = start;
    while out.len() < n {
        let len = rng.random_range(spec.leg.0..=spec.leg.1);
        let dir = match plane {
            Plane::Pitch if rng.random::<f64>() < 0.2 => psi0 + PI,
            Plane::Pitch => psi0,
            _ => rng.random_range(-PI..PI),
        };
        let z = match plane {
            Plane::Yaw => start[2],
            // A slope the heave speed can fly at half the cruise speed or more.
            _ => (p[2] + rng.random_range(-1.0..=1.0) * len * heave)
                .clamp(spec.depth.0, spec.depth.1),
        };
        let q = [p[0] + len * dir.cos(), p[1] + len * dir.sin(), z];
        if (q[0] - start[0]).hypot(q[1] - start[1]) <= spec.extent {
            out.push(q);
            p = q;
        }
    }
    out
}

/// Circles in the way of the long legs of a yaw-plane route, clear of the start and of every
/// waypoint by 8 m plus the radius.
fn obstacles(rng: &mut ChaCha8Rng, start: [f64; 3], wps: &[[f64; 3]]) -> Vec<ObstacleSpec> {
    let count = rng.random_range(1..=3usize);
    let mut legs: Vec<([f64; 3], [f64; 3])> = std::iter::once(start)
        .chain(wps.iter().copied())
        .zip(wps.iter().copied())
        .filter(|(a, b)| (b[0] - a[0]).hypot(b[1] - a[1]) > 40.0)
        .collect();
    let mut out = Vec::new();
    for _ in 0..count * 10 {
        if out.len() == count || legs.is_empty() {
            break;
        }
        let k = rng.random_range(0..legs.len());
        let (a, b) = legs[k];
        let radius = rng.random_range(2.0..=6.0);
        let f = rng.random_range(0.3..=0.7);
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let off = rng.random_range(-1.0..=1.0) * radius / dx.hypot(dy);
        let c = [a[0] + f * dx - off * dy, a[1] + f * dy + off * dx];
        let clear = std::iter::once(start)
            .chain(wps.iter().copied())
            .all(|w| (w[0] - c[0]).hypot(w[1] - c[1]) > radius + 8.0);
        if clear {
            legs.swap_remove(k);
            out.push(ObstacleSpec {
                name: format!("rock {}", out.len()),
                center: Some(c),
                radius: Some(radius),
                ..ObstacleSpec::default()
            });
        }
    }
    out
}

fn current(rng: &mut ChaCha8Rng, spec: &MissionSpec, cruise: f64) -> Current {
    if rng.random::<f64>() >= spec.current_probability {
        return Current::default();
    }
    let speed = rng.random_range(0.0..=spec.current_max).min(0.75 * cruise);
    let dir = rng.random_range(-PI..PI);
    Current {
        velocity: [speed * dir.cos(), speed * dir.sin(), 0.0],
    }
}

/// The final values; `backwards` (a pitch-plane route whose last leg runs against the held
/// heading) has no `u_f`: Algorithm 1 flies that leg in reverse, and scenarios refuse a
/// negative `u_f`.
fn final_values(rng: &mut ChaCha8Rng, spec: &MissionSpec, plane: Plane, backwards: bool) -> Final {
    let u = (rng.random::<f64>() < spec.final_probability)
        .then(|| rng.random_range(0.2..=0.8))
        .filter(|_| !backwards);
    let psi =
        (rng.random::<f64>() < spec.final_probability).then(|| rng.random_range(-180.0..180.0));
    Final {
        u: u.map(round3),
        w: None,
        psi_deg: if plane == Plane::Pitch {
            None
        } else {
            psi.map(round3)
        },
    }
}

fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// Route length (m): the sum of the leg lengths in the plane's metric.
pub fn route_length(start: [f64; 3], wps: &[[f64; 3]]) -> f64 {
    std::iter::once(start)
        .chain(wps.iter().copied())
        .zip(wps)
        .map(|(a, b)| (b[0] - a[0]).hypot(b[1] - a[1]).hypot(b[2] - a[2]))
        .sum()
}

/// Mission `index` of `seed` drawn from `spec` (module docs). The result is a valid scenario.
pub fn mission(spec: &MissionSpec, seed: u64, index: u64) -> Scenario {
    let mut rng = rng_for(seed, index);
    let plane = pick_plane(&mut rng, &spec.planes);
    let heading_deg = round3(rng.random_range(-180.0..180.0));
    let depth = match plane {
        Plane::Yaw => 5.0,
        _ => round3(rng.random_range(spec.depth.0..=spec.depth.1)),
    };
    let start = [0.0, 0.0, depth];
    let cruise = round3(rng.random_range(spec.cruise.0..=spec.cruise.1));
    let heave = 0.4;
    let wps = route(
        &mut rng,
        spec,
        plane,
        start,
        heading_deg.to_radians(),
        heave,
    );
    let rho = ACCEPTANCE_RADII[rng.random_range(0..ACCEPTANCE_RADII.len())];
    let current = current(&mut rng, spec, cruise);
    let may_have_obstacles =
        plane == Plane::Yaw || (plane == Plane::ThreeD && spec.obstacles_in_3d);
    let obstacles = if may_have_obstacles && rng.random::<f64>() < spec.obstacle_probability {
        obstacles(&mut rng, start, &wps)
    } else {
        Vec::new()
    };
    let backwards = plane == Plane::Pitch && {
        let (a, b) = match wps.len() {
            1 => (start, wps[0]),
            n => (wps[n - 2], wps[n - 1]),
        };
        let psi0 = heading_deg.to_radians();
        psi0.cos() * (b[0] - a[0]) + psi0.sin() * (b[1] - a[1]) < 0.0
    };
    let final_values = final_values(&mut rng, spec, plane, backwards);
    let c = current.velocity;
    let slowest = (cruise - c[0].hypot(c[1])).min(heave).max(0.05);
    let t_max = (3.0 * route_length(start, &wps) / slowest + 300.0).ceil();
    let waypoints = wps
        .iter()
        .map(|w| match plane {
            Plane::Yaw => vec![w[0], w[1]],
            _ => w.to_vec(),
        })
        .collect();
    Scenario {
        name: format!("random-{seed}-{index}"),
        description: format!("random mission {index} of seed {seed}"),
        initial: Initial {
            position: start,
            heading_deg,
            speeds: [0.0; 3],
        },
        route: Route {
            waypoints,
            plane: Some(plane),
            acceptance_radius: rho,
            rho_max: None,
            final_radius: None,
            cruise_speed: cruise,
            heave_speed: heave,
        },
        final_values,
        current,
        autopilot: Default::default(),
        sim: SimSection {
            t_max,
            record_dt: 0.5,
            ..SimSection::default()
        },
        obstacles,
        sonar: Default::default(),
        avoidance: Default::default(),
        nav: None,
        nav_sim: Default::default(),
        vehicle: Default::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn missions_are_deterministic_valid_and_varied() {
        let spec = MissionSpec::default();
        let mut planes = [0usize; 3];
        let (mut with_current, mut with_obstacles, mut with_psi) = (0, 0, 0);
        for i in 0..200 {
            let s = mission(&spec, 3, i);
            assert_eq!(s, mission(&spec, 3, i));
            if let Err(e) = crate::input::Validate::validate(&s) {
                panic!("mission {i}: {e}");
            }
            let n = s.route.waypoints.len();
            assert!((2..=10).contains(&n), "{n} waypoints");
            for w in s.waypoints_ned() {
                assert!(w[0].hypot(w[1]) <= 300.0 + 1e-9);
            }
            planes[match s.plane() {
                Plane::Yaw => 0,
                Plane::Pitch => 1,
                Plane::ThreeD => 2,
            }] += 1;
            let c = s.current.velocity;
            if c[0].hypot(c[1]) > 0.0 {
                with_current += 1;
                assert!(c[0].hypot(c[1]) <= 0.3 + 1e-12);
            }
            with_obstacles += usize::from(!s.obstacles.is_empty());
            with_psi += usize::from(s.final_values.psi_deg.is_some());
        }
        assert!(planes.iter().all(|&n| n > 40), "{planes:?}");
        assert!((90..=150).contains(&with_current), "{with_current}");
        assert!(with_obstacles > 5, "{with_obstacles}");
        assert!(with_psi > 60, "{with_psi}");
        assert_ne!(mission(&spec, 3, 0), mission(&spec, 3, 1));
        assert_ne!(mission(&spec, 3, 0), mission(&spec, 4, 0));
    }

    /// Obstacles in 3D are opt-in: without them no 3D mission has any; with them some do,
    /// every mission still validates, and the yaw-plane and pitch-plane missions are the same.
    #[test]
    fn obstacles_in_3d_change_only_the_3d_missions() {
        let plain = MissionSpec::default();
        let with = MissionSpec {
            obstacles_in_3d: true,
            ..plain
        };
        let mut in_3d = 0;
        for i in 0..200 {
            let (a, b) = (mission(&plain, 3, i), mission(&with, 3, i));
            if a.plane() != Plane::ThreeD {
                assert_eq!(a, b, "mission {i}");
                continue;
            }
            assert!(a.obstacles.is_empty(), "mission {i}");
            if let Err(e) = crate::input::Validate::validate(&b) {
                panic!("mission {i}: {e}");
            }
            in_3d += usize::from(!b.obstacles.is_empty());
        }
        assert!(in_3d > 5, "{in_3d} 3D missions with obstacles");
    }
}
