//! The route of a plan: where each waypoint is passed, how fast each leg is flown, by dynamic
//! programming over candidate pass points with a price on time (docs/decisions.md, D80).
//!
//! # Candidates
//!
//! Each waypoint's candidates are [`RouteSettings::candidates`] points evenly spaced on the
//! circle of radius `rho - margin` around it (the pass circle: the mission bound passes on the
//! circle of acceptance itself, and at a fixed time cruise energy grows with the cube of the
//! path, so the plan passes as near the edge as the tracking allows). The last waypoint's
//! candidates are on the same circle.
//!
//! # Costs
//!
//! With a price `lambda` (J/s) on time, leg `j` from pass point `P_(j-1)` to `P_j` costs its
//! straight run priced by [`Cruise::priced`] (`E + lambda t`, through the current), and the
//! turn at `P_(j-1)` from the bearing of leg `j - 1` to that of leg `j` costs the turn energy
//! of [`TurnModel`] (the database's entries) at the leg's water speed. The first leg's turn is
//! from the start heading, the last waypoint's from the last leg's bearing to `psi_f` (if asked
//! for). A turn depends on two legs, so the state of the dynamic programme at waypoint `j` is
//! the pair `(P_(j-1), P_j)`: `K^2` states and `K^3` transitions a waypoint for `K`
//! candidates, linear in the number of waypoints.
//!
//! # Time
//!
//! For a given mission time `T` the price is found by bisection on `lambda` (the route's time
//! falls as the price rises); the route of the last price is kept and its runs are re-timed to
//! add up to `T` exactly ([`Route::retime`], bisection on the price with the pass points held).
//!
//! # Shortest leg times
//!
//! Straight runs at any speed would let a leg that starts from rest, or turns through 170 deg
//! onto a 14 m leg, take the time of its chord at cruise speed, and its OCP could not reach
//! the pass state in it. Each leg therefore takes at least its shortest time
//! ([`RouteProblem::min_times`]): the turns at its ends at half `r_max` and the speed changes
//! at the surge loop's settling rate, the allowances of the OCP's own time rule.

use super::cruise::{Cruise, Run};
use super::turn::TurnModel;
use crate::vehicle::kinematics::wrap_pi;
use std::f64::consts::PI;

/// How the route is chosen.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RouteSettings {
    /// Candidate pass points per waypoint.
    pub candidates: usize,
    /// How far inside the circle of acceptance the pass circle lies (m).
    pub margin: f64,
}

impl Default for RouteSettings {
    /// 24 candidates (15 deg apart), 0.1 m inside the circle of acceptance (docs/decisions.md,
    /// D80: on map 1 the mission bound rises 0.45 % per 0.1 m of margin).
    fn default() -> Self {
        Self {
            candidates: 24,
            margin: 0.1,
        }
    }
}

/// The mission as the route sees it (yaw plane, NED metres).
#[derive(Debug, Clone, PartialEq)]
pub struct RouteProblem {
    /// Start position.
    pub start: [f64; 2],
    /// Start heading (rad).
    pub heading: f64,
    /// Waypoints.
    pub waypoints: Vec<[f64; 2]>,
    /// Radius of the circles of acceptance (m).
    pub rho: f64,
    /// Final heading `psi_f` (rad), if asked for.
    pub final_heading: Option<f64>,
    /// Start surge speed (m/s).
    pub speed: f64,
    /// Final surge speed `u_f` (m/s), if asked for.
    pub final_speed: Option<f64>,
}

/// The turn rate (rad/s) of a leg's shortest time: half of `r_max` (Eq 4.15), as the OCP's
/// time rule ([`crate::ocp::problem::TimeRule`]).
pub const TURN_RATE: f64 = 10.0 * PI / 180.0;

/// The time (s) of a full-range speed change in a leg's shortest time, pro rata for smaller
/// ones: the surge settling time of Sec 4.4.1, as the OCP's time rule.
pub const ACCEL_TIME: f64 = 4.0;

impl RouteProblem {
    /// The turn at each pass point (rad): at the start from the start heading onto the first
    /// leg, at waypoint `j` from leg `j` onto leg `j + 1`, at the last waypoint onto `psi_f`
    /// (0 without it). `m + 1` turns for `m` waypoints.
    pub fn turns(&self, pass: &[[f64; 2]]) -> Vec<f64> {
        let b = bearings(self.start, pass);
        let mut out = vec![wrap_pi(b[0] - self.heading)];
        out.extend(b.windows(2).map(|w| wrap_pi(w[1] - w[0])));
        out.push(
            self.final_heading
                .map_or(0.0, |psi| wrap_pi(psi - b[b.len() - 1])),
        );
        out
    }

    /// Each leg's shortest time (s) with water speeds `water` (docs/decisions.md, D80): half
    /// the turn at each of its ends at [`TURN_RATE`] (the whole turn at the start and onto
    /// `psi_f`), plus [`ACCEL_TIME`] pro rata for the speed change from the start speed on the
    /// first leg and to `u_f` on the last.
    pub fn min_times(&self, pass: &[[f64; 2]], water: &[f64]) -> Vec<f64> {
        let turns = self.turns(pass);
        let m = pass.len();
        (0..m)
            .map(|j| {
                let a = if j == 0 {
                    turns[0].abs()
                } else {
                    0.5 * turns[j].abs()
                };
                let b = if j + 1 == m {
                    turns[m].abs()
                } else {
                    0.5 * turns[j + 1].abs()
                };
                let mut du = 0.0;
                if j == 0 {
                    du += (water[0] - self.speed).abs();
                }
                if j + 1 == m {
                    du += self.final_speed.map_or(0.0, |u| (water[j] - u).abs());
                }
                (a + b) / TURN_RATE + ACCEL_TIME * du / crate::vehicle::limits::U_MAX
            })
            .collect()
    }

    /// The runs through `pass` at the price `lambda`, each at least its shortest time.
    pub fn timed_runs(&self, pass: &[[f64; 2]], cruise: &Cruise, lambda: f64) -> Vec<Run> {
        let legs = legs(self.start, pass);
        let mut runs: Vec<Run> = legs
            .iter()
            .map(|&(l, e)| cruise.priced(l, e, lambda))
            .collect();
        let water: Vec<f64> = runs.iter().map(|r| r.water).collect();
        for ((run, &(l, e)), t_min) in runs.iter_mut().zip(&legs).zip(self.min_times(pass, &water))
        {
            if run.time < t_min {
                *run = cruise.run_at(l, e, l / t_min);
            }
        }
        runs
    }
}

/// A chosen route.
#[derive(Debug, Clone, PartialEq)]
pub struct Route {
    /// Pass point of each waypoint.
    pub pass: Vec<[f64; 2]>,
    /// Each leg's straight run (leg `j` ends at waypoint `j`).
    pub runs: Vec<Run>,
    /// The price on time it was chosen with (J/s).
    pub lambda: f64,
    /// Modelled energy (J): runs and turns.
    pub energy: f64,
}

impl Route {
    /// Total time (s).
    pub fn time(&self) -> f64 {
        self.runs.iter().map(|r| r.time).sum()
    }

    /// The same pass points with the runs re-timed to take `time` seconds in all (bisection on
    /// the price, module docs), each at least its shortest time; the turn energy is kept.
    pub fn retime(&self, p: &RouteProblem, cruise: &Cruise, time: f64) -> Route {
        let total = |runs: &[Run]| runs.iter().map(|r| r.time).sum::<f64>();
        let lambda = bisect_price(|l| total(&p.timed_runs(&self.pass, cruise, l)), time);
        self.with_runs(p.timed_runs(&self.pass, cruise, lambda), lambda)
    }

    /// The same pass points with `runs` at the price `lambda`; the turn energy is kept.
    pub fn with_runs(&self, runs: Vec<Run>, lambda: f64) -> Route {
        let turns = self.energy - self.runs.iter().map(|r| r.energy).sum::<f64>();
        Route {
            pass: self.pass.clone(),
            energy: turns + runs.iter().map(|r| r.energy).sum::<f64>(),
            runs,
            lambda,
        }
    }
}

/// The bearing of each leg of the polyline from `start` through `pass` (rad).
pub fn bearings(start: [f64; 2], pass: &[[f64; 2]]) -> Vec<f64> {
    legs(start, pass)
        .iter()
        .map(|(_, e)| e[1].atan2(e[0]))
        .collect()
}

/// Length and unit direction of each leg of the polyline from `start` through `pass`.
fn legs(start: [f64; 2], pass: &[[f64; 2]]) -> Vec<(f64, [f64; 2])> {
    let mut from = start;
    pass.iter()
        .map(|p| {
            let (dx, dy) = (p[0] - from[0], p[1] - from[1]);
            from = *p;
            let l = dx.hypot(dy).max(1e-6);
            (l, [dx / l, dy / l])
        })
        .collect()
}

/// The price in `[0, 1e4]` J/s at which `time_of(price)` (falling in the price) is `time`,
/// by bisection in the logarithm; the largest price if even that is too slow, 0 if no price
/// is slow enough.
pub fn bisect_price(time_of: impl Fn(f64) -> f64, time: f64) -> f64 {
    let (mut lo, mut hi) = (1e-3f64.ln(), 1e4f64.ln());
    if time_of(0.0) <= time {
        return 0.0;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if time_of(mid.exp()) > time {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    hi.exp()
}

/// Candidate pass points of a waypoint (module docs).
fn candidates(w: [f64; 2], radius: f64, k: usize) -> Vec<[f64; 2]> {
    (0..k)
        .map(|i| {
            let a = 2.0 * PI * i as f64 / k as f64;
            [w[0] + radius * a.cos(), w[1] + radius * a.sin()]
        })
        .collect()
}

/// What the dynamic programme prices each leg and turn with.
pub struct Pricing<'a> {
    /// Straight runs.
    pub cruise: &'a Cruise,
    /// Turns.
    pub turns: &'a TurnModel,
    /// The price on time (J/s).
    pub lambda: f64,
}

/// The route of least priced cost (module docs) for the price `pricing.lambda`.
pub fn best_route(p: &RouteProblem, s: &RouteSettings, pricing: &Pricing) -> Route {
    let radius = (p.rho - s.margin).max(0.0);
    let k = if radius > 0.0 { s.candidates.max(1) } else { 1 };
    let cands: Vec<Vec<[f64; 2]>> = p
        .waypoints
        .iter()
        .map(|&w| candidates(w, radius, k))
        .collect();
    let mut stage = first_stage(p, &cands[0], pricing);
    let mut back: Vec<Vec<usize>> = Vec::with_capacity(p.waypoints.len());
    back.push(vec![0; cands[0].len()]);
    for j in 1..cands.len() {
        let (next, from) = next_stage(&stage, &cands[j - 1], &cands[j], pricing);
        back.push(from);
        stage = next;
    }
    finish(p, &cands, &stage, &back, pricing)
}

/// One state of the programme: the cost so far, the bearing into the pass point and the water
/// speed of that leg, and the pass point before it.
#[derive(Debug, Clone, Copy)]
struct State {
    cost: f64,
    bearing: f64,
    water: f64,
}

/// `states[a][b]`: previous pass point `a`, this one `b`.
type Stage = Vec<Vec<State>>;

fn bearing(a: [f64; 2], b: [f64; 2]) -> (f64, f64, [f64; 2]) {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l = dx.hypot(dy).max(1e-6);
    (dy.atan2(dx), l, [dx / l, dy / l])
}

fn first_stage(p: &RouteProblem, cands: &[[f64; 2]], pr: &Pricing) -> Stage {
    let row = cands
        .iter()
        .map(|&c| {
            let (b, l, e) = bearing(p.start, c);
            let run = pr.cruise.priced(l, e, pr.lambda);
            let turn = pr.turns.energy(wrap_pi(b - p.heading), run.water);
            State {
                cost: run.energy + pr.lambda * run.time + turn,
                bearing: b,
                water: run.water,
            }
        })
        .collect();
    vec![row]
}

/// The next stage and, for each of its states `(b, c)`, the best `a`.
fn next_stage(
    stage: &Stage,
    prev: &[[f64; 2]],
    next: &[[f64; 2]],
    pr: &Pricing,
) -> (Stage, Vec<usize>) {
    let kb = prev.len();
    let mut out = vec![
        vec![
            State {
                cost: f64::INFINITY,
                bearing: 0.0,
                water: 0.0
            };
            next.len()
        ];
        kb
    ];
    let mut from = vec![0usize; kb * next.len()];
    for (b, &pb) in prev.iter().enumerate() {
        for (c, &pc) in next.iter().enumerate() {
            let (beta, l, e) = bearing(pb, pc);
            let run = pr.cruise.priced(l, e, pr.lambda);
            let leg = run.energy + pr.lambda * run.time;
            for (a, row) in stage.iter().enumerate() {
                let s = row[b];
                if !s.cost.is_finite() {
                    continue;
                }
                let u = 0.5 * (s.water + run.water);
                let cost = s.cost + leg + pr.turns.energy(wrap_pi(beta - s.bearing), u);
                if cost < out[b][c].cost {
                    out[b][c] = State {
                        cost,
                        bearing: beta,
                        water: run.water,
                    };
                    from[b * next.len() + c] = a;
                }
            }
        }
    }
    (out, from)
}

fn finish(
    p: &RouteProblem,
    cands: &[Vec<[f64; 2]>],
    stage: &Stage,
    back: &[Vec<usize>],
    pr: &Pricing,
) -> Route {
    // The best final state, with the turn onto psi_f.
    let mut best = (f64::INFINITY, 0, 0);
    for (a, row) in stage.iter().enumerate() {
        for (b, s) in row.iter().enumerate() {
            let turn = p.final_heading.map_or(0.0, |psi| {
                pr.turns.energy(wrap_pi(psi - s.bearing), s.water)
            });
            if s.cost + turn < best.0 {
                best = (s.cost + turn, a, b);
            }
        }
    }
    let m = cands.len();
    let mut idx = vec![0usize; m];
    let (_, mut a, mut b) = best;
    for j in (0..m).rev() {
        idx[j] = b;
        if j == 0 {
            break;
        }
        let prev_a = if j >= 2 {
            back[j][a * cands[j].len() + b]
        } else {
            0
        };
        b = a;
        a = prev_a;
    }
    let pass: Vec<[f64; 2]> = idx.iter().enumerate().map(|(j, &i)| cands[j][i]).collect();
    let runs: Vec<Run> = legs(p.start, &pass)
        .iter()
        .map(|&(l, e)| pr.cruise.priced(l, e, pr.lambda))
        .collect();
    let priced: f64 = runs.iter().map(|r| pr.lambda * r.time).sum();
    Route {
        energy: best.0 - priced,
        pass,
        runs,
        lambda: pr.lambda,
    }
}

/// The route that takes `time` seconds (module docs): bisection on the price over
/// [`best_route`], then re-timed exactly.
pub fn route_in_time(
    p: &RouteProblem,
    s: &RouteSettings,
    cruise: &Cruise,
    turns: &TurnModel,
    time: f64,
) -> Route {
    let route_at = |lambda: f64| {
        best_route(
            p,
            s,
            &Pricing {
                cruise,
                turns,
                lambda,
            },
        )
    };
    let lambda = bisect_price(|l| route_at(l).time(), time);
    route_at(lambda).retime(p, cruise, time)
}
