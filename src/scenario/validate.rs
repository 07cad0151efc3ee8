//! The checks of a scenario, one named step per table, in file order: `[initial]`, `[route]`
//! (waypoints, radii and speeds, the plane), `[final]`, `[current]`, `[autopilot]`, `[sim]`,
//! `[[obstacle]]`, `[sonar]` and `[avoidance]`, `[nav]` and `[nav_sim]`. The first problem
//! found is the error; it names the field as the file does (`route.waypoints[2][2]`).

use super::{ObstacleSpec, Scenario, MAX_DEPTH, MAX_EXTENT, MAX_RECORDS};
use crate::guidance::Plane;
use crate::input::{check_finite, InputError, Validate};
use crate::vehicle::limits::{U_MAX, V_MAX, W_MAX};

type Check = Result<(), InputError>;

/// `v` finite and in `[lo, hi]`, else an error saying it is outside `what`.
fn in_range(field: &str, v: f64, lo: f64, hi: f64, what: &str) -> Check {
    check_finite(field, v)?;
    if v < lo || v > hi {
        return Err(InputError::invalid(field, format!("{v} is outside {what}")));
    }
    Ok(())
}

fn bad(field: impl Into<String>, reason: impl Into<String>) -> Check {
    Err(InputError::invalid(field, reason))
}

impl Validate for Scenario {
    /// Check every field (module docs for the order).
    fn validate(&self) -> Check {
        self.check_initial()?;
        self.check_waypoints()?;
        self.check_route_settings()?;
        self.check_plane()?;
        self.check_final()?;
        self.check_current()?;
        self.check_autopilot()?;
        self.check_sim()?;
        self.check_obstacles()?;
        self.check_sensing()?;
        self.check_nav()?;
        self.check_vehicle()
    }
}

impl Scenario {
    /// `[vehicle]`: the parameter file loads and the overrides give a valid parameter set.
    fn check_vehicle(&self) -> Check {
        self.vehicle_params().map(|_| ())
    }

    /// `[initial]`: a finite start in the water, heading within a turn, speeds within Eq 4.15.
    fn check_initial(&self) -> Check {
        for (i, v) in self.initial.position.iter().enumerate() {
            check_finite(&format!("initial.position[{i}]"), *v)?;
        }
        in_range(
            "initial.position[2]",
            self.initial.position[2],
            0.0,
            MAX_DEPTH,
            &format!("[0, {MAX_DEPTH}] m (z is depth, positive down)"),
        )?;
        in_range(
            "initial.heading_deg",
            self.initial.heading_deg,
            -360.0,
            360.0,
            "[-360, 360] deg",
        )?;
        let limits = [("u", U_MAX), ("v", V_MAX), ("w", W_MAX)];
        for (i, (v, (name, max))) in self.initial.speeds.iter().zip(limits).enumerate() {
            in_range(
                &format!("initial.speeds[{i}]"),
                *v,
                -max,
                max,
                &format!("+-{name}_max = {max} m/s (Eq 4.15)"),
            )?;
        }
        Ok(())
    }

    /// `route.waypoints`: at least one, all 2D or all 3D, finite, in the water and in reach.
    fn check_waypoints(&self) -> Check {
        let wps = &self.route.waypoints;
        let Some(first) = wps.first() else {
            return bad("route.waypoints", "needs at least one waypoint");
        };
        let dim = first.len();
        for (k, wp) in wps.iter().enumerate() {
            self.check_waypoint(&format!("route.waypoints[{k}]"), wp, dim)?;
        }
        Ok(())
    }

    fn check_waypoint(&self, f: &str, wp: &[f64], dim: usize) -> Check {
        if wp.len() != 2 && wp.len() != 3 {
            let n = crate::input::shape::elements(wp.len());
            return bad(f, format!("has {n}; give [x, y] or [x, y, z]"));
        }
        if wp.len() != dim {
            return bad(
                f,
                "mixes 2D and 3D waypoints; give all [x, y] or all [x, y, z]",
            );
        }
        for (i, c) in wp.iter().enumerate() {
            check_finite(&format!("{f}[{i}]"), *c)?;
        }
        if let Some(z) = wp.get(2) {
            if *z < 0.0 {
                return bad(
                    format!("{f}[2]"),
                    format!("z = {z} m is above the surface (NED: z is depth, positive down)"),
                );
            }
            if *z > MAX_DEPTH {
                return bad(
                    format!("{f}[2]"),
                    format!("z = {z} m is deeper than the {MAX_DEPTH} m limit: unreachable"),
                );
            }
        }
        let p = self.initial.position;
        let d = (wp[0] - p[0]).hypot(wp[1] - p[1]);
        if d > MAX_EXTENT {
            return bad(
                f,
                format!("is {d:.0} m from the start, beyond the {MAX_EXTENT} m limit"),
            );
        }
        Ok(())
    }

    /// `[route]`: `rho > 0`, `rho_max > rho` (Eq 5.4), final radius `>= rho`, cruise and heave
    /// speeds within Eq 4.15.
    fn check_route_settings(&self) -> Check {
        let r = &self.route;
        let rho = r.acceptance_radius;
        in_range("route.acceptance_radius", rho, 1e-3, 1000.0, "(0, 1000] m")?;
        if let Some(m) = r.rho_max {
            check_finite("route.rho_max", m)?;
            if m <= rho {
                let reason = format!("{m} m must exceed acceptance_radius = {rho} m (Eq 5.4)");
                return bad("route.rho_max", reason);
            }
        }
        if let Some(fr) = r.final_radius {
            check_finite("route.final_radius", fr)?;
            if fr < rho {
                let reason = format!("{fr} m is below acceptance_radius = {rho} m");
                return bad("route.final_radius", reason);
            }
        }
        in_range(
            "route.cruise_speed",
            r.cruise_speed,
            0.01,
            U_MAX,
            &format!("(0, {U_MAX}] m/s (u_max, Eq 4.15)"),
        )?;
        in_range(
            "route.heave_speed",
            r.heave_speed,
            0.01,
            W_MAX,
            &format!("(0, {W_MAX}] m/s (w_max, Eq 4.15)"),
        )
    }

    /// The waypoints fit the plane: the yaw plane at the start depth, the pitch plane in the
    /// vertical plane along the initial heading, pitch and 3D with `[x, y, z]` waypoints.
    fn check_plane(&self) -> Check {
        let wps = &self.route.waypoints;
        let three_d = wps[0].len() == 3;
        let p = self.initial.position;
        match self.plane() {
            Plane::Yaw if three_d => {
                for (k, wp) in wps.iter().enumerate() {
                    if (wp[2] - p[2]).abs() > 1e-9 {
                        return bad(
                            format!("route.waypoints[{k}][2]"),
                            "the yaw plane holds the start depth; use plane = \"3d\" for depth changes",
                        );
                    }
                }
            }
            Plane::Pitch | Plane::ThreeD if !three_d => {
                return bad(
                    "route.plane",
                    "the pitch plane and 3D need [x, y, z] waypoints",
                );
            }
            Plane::Pitch => {
                let (s, c) = self.initial.heading_deg.to_radians().sin_cos();
                for (k, wp) in wps.iter().enumerate() {
                    if (-s * (wp[0] - p[0]) + c * (wp[1] - p[1])).abs() > 1e-6 {
                        return bad(
                            format!("route.waypoints[{k}]"),
                            "is off the pitch plane (the vertical plane through the start along the initial heading)",
                        );
                    }
                }
            }
            _ => {}
        }
        Ok(())
    }

    /// `[final]`: values within their limits and meaningful in the plane.
    fn check_final(&self) -> Check {
        let fv = &self.final_values;
        let plane = self.plane();
        if let Some(u) = fv.u {
            // Guidance points the bow at the last waypoint: a negative u_f would back away
            // from it inside the final radius, and the run would end stuck.
            let what = format!("[0, {U_MAX}] m/s (u_max, Eq 4.15; the bow points at the waypoint, so a negative u_f backs away from it)");
            in_range("final.u", u, 0.0, U_MAX, &what)?;
        }
        if let Some(w) = fv.w {
            let h = self.route.heave_speed;
            in_range("final.w", w, -h, h, "+-route.heave_speed")?;
            if plane == Plane::Yaw {
                return bad(
                    "final.w",
                    "the yaw plane holds depth; w_f needs plane = \"pitch\" or \"3d\"",
                );
            }
            self.check_final_heave(w)?;
        }
        if let Some(p) = fv.psi_deg {
            in_range("final.psi_deg", p, -360.0, 360.0, "[-360, 360] deg")?;
            if plane == Plane::Pitch {
                return bad(
                    "final.psi_deg",
                    "the pitch plane holds the heading; psi_f needs plane = \"yaw\" or \"3d\"",
                );
            }
        }
        Ok(())
    }

    /// `final.w` against the last leg (Sec 5.2.2): a non-zero `w_f` must have the sign of the
    /// leg's depth change (positive when diving, NED z down); with the other sign, or on a
    /// level leg, the vehicle would heave away from the last waypoint near it and never reach
    /// it (the run would end stuck).
    fn check_final_heave(&self, w: f64) -> Check {
        let wps = self.waypoints_ned();
        let (Some(last), n) = (wps.last(), wps.len()) else {
            return Ok(());
        };
        let from = if n >= 2 {
            wps[n - 2][2]
        } else {
            self.initial.position[2]
        };
        let dz = last[2] - from;
        let k = n - 1;
        if w != 0.0 && dz == 0.0 {
            return bad(
                "final.w",
                format!("w_f = {w} m/s on a level last leg (route.waypoints[{k}] at the depth of the leg's start): give w = 0 or a climbing/diving last leg"),
            );
        }
        if w * dz < 0.0 {
            let (leg, sign) = if dz > 0.0 {
                ("dives", "positive")
            } else {
                ("climbs", "negative")
            };
            return bad(
                "final.w",
                format!("w_f = {w} m/s heaves away from the last waypoint: the last leg {leg} {:.2} m (to route.waypoints[{k}]), so w_f must be {sign} or 0 (NED: z down)", dz.abs()),
            );
        }
        Ok(())
    }

    /// `[current]`: finite, slower than the cruise speed horizontally and than `w_max`
    /// vertically (otherwise waypoints upstream are unreachable).
    fn check_current(&self) -> Check {
        for (i, c) in self.current.velocity.iter().enumerate() {
            check_finite(&format!("current.velocity[{i}]"), *c)?;
        }
        let [cx, cy, cz] = self.current.velocity;
        let ch = cx.hypot(cy);
        let cruise = self.route.cruise_speed;
        if ch >= cruise {
            return bad("current.velocity", format!("horizontal current {ch:.2} m/s is not below the cruise speed {cruise} m/s: waypoints upstream are unreachable"));
        }
        if cz.abs() >= W_MAX {
            return bad(
                "current.velocity[2]",
                format!("vertical current {cz} m/s is not below w_max = {W_MAX} m/s"),
            );
        }
        Ok(())
    }

    /// `[autopilot]`: the thruster weight of Eq 4.18 and finite, non-negative gains.
    fn check_autopilot(&self) -> Check {
        let a = &self.autopilot;
        if !crate::control::distribution::valid_gamma(a.thruster_weight) {
            let reason = format!("{} is outside 0 < Gamma <= 2 (Eq 4.18)", a.thruster_weight);
            return bad("autopilot.thruster_weight", reason);
        }
        if let Some(f) = a.gains.invalid_field() {
            return bad(
                format!("autopilot.gains.{f}"),
                "must be a finite, non-negative number",
            );
        }
        Ok(())
    }

    /// `[sim]`: a step of at most 0.05 s, the other times at least one step.
    fn check_sim(&self) -> Check {
        let s = &self.sim;
        in_range("sim.dt", s.dt, 1e-4, 0.05, "[1e-4, 0.05] s")?;
        in_range("sim.t_max", s.t_max, s.dt, 1e6, "[dt, 1e6] s")?;
        in_range("sim.stuck_time", s.stuck_time, s.dt, 1e6, "[dt, 1e6] s")?;
        in_range("sim.record_dt", s.record_dt, s.dt, 1e6, "[dt, 1e6] s")?;
        let records = s.t_max / s.record_dt;
        if records > MAX_RECORDS {
            let reason = format!(
                "t_max / record_dt = {records:.3e} samples exceed the limit of {MAX_RECORDS:e} \
                 recorded samples: give record_dt >= {} s or a shorter t_max",
                s.t_max / MAX_RECORDS
            );
            return bad("sim.record_dt", reason);
        }
        Ok(())
    }

    /// `[[obstacle]]`: each a valid shape that covers neither the start nor a waypoint.
    fn check_obstacles(&self) -> Check {
        let start = self.initial.position;
        let wps = self.waypoints_ned();
        for (i, o) in self.obstacles.iter().enumerate() {
            let table = format!("obstacle[{i}]");
            o.validate().map_err(|e| e.within(&table))?;
            let ob = o.obstacle();
            let covers = |p: &[f64; 3]| ob.at_depth(p[2]) && ob.contains([p[0], p[1]]);
            if covers(&start) {
                return bad(table, "covers the start position (initial.position)");
            }
            if let Some(k) = wps.iter().position(covers) {
                return bad(
                    table,
                    format!("covers waypoint route.waypoints[{k}]: unreachable"),
                );
            }
        }
        Ok(())
    }

    /// `[sonar]` and `[avoidance]`, and a decision period of at least one step.
    fn check_sensing(&self) -> Check {
        self.sonar.validate().map_err(|e| e.within("sonar"))?;
        self.avoidance
            .validate()
            .map_err(|e| e.within("avoidance"))?;
        let (period, dt) = (self.avoidance.period_s, self.sim.dt);
        if period < dt {
            let reason = format!("{period} s is shorter than sim.dt = {dt} s");
            return bad("avoidance.period_s", reason);
        }
        Ok(())
    }

    /// `[nav]` and `[nav_sim]`: the filter rate between 0.1 Hz and the control rate, a finite
    /// initial error with the heading part within half a turn.
    fn check_nav(&self) -> Check {
        if let Some(n) = &self.nav {
            n.validate().map_err(|e| e.within("nav"))?;
        }
        let ns = &self.nav_sim;
        let rate = 1.0 / self.sim.dt;
        in_range(
            "nav_sim.filter_rate_hz",
            ns.filter_rate_hz,
            0.1,
            rate,
            &format!("[0.1, 1/sim.dt = {rate}] Hz"),
        )?;
        for (i, v) in ns.initial_error.iter().enumerate() {
            check_finite(&format!("nav_sim.initial_error[{i}]"), *v)?;
        }
        in_range(
            "nav_sim.initial_error[3]",
            ns.initial_error[3],
            -180.0,
            180.0,
            "[-180, 180] deg",
        )
    }
}

impl Validate for ObstacleSpec {
    /// A circle (`center` and `radius`) or a polygon (`vertices`), not both, finite and
    /// non-degenerate, with `z_top < z_bottom`; fields relative to the table.
    fn validate(&self) -> Check {
        match (&self.vertices, self.center, self.radius) {
            (Some(_), Some(_), _) | (Some(_), _, Some(_)) => bad(
                "vertices",
                "give either `center` and `radius` (circle) or `vertices` (polygon)",
            ),
            (None, None, None) => bad(
                "center",
                "missing: give `center` and `radius` (circle) or `vertices` (polygon)",
            ),
            (None, None, Some(_)) => bad("center", "missing: a circle needs a centre"),
            (None, Some(_), None) => bad("radius", "missing: a circle needs a radius"),
            (None, Some(c), Some(r)) => check_circle(c, r),
            (Some(v), None, None) => check_polygon(v),
        }?;
        if let Some([top, bottom]) = self.depth {
            check_finite("depth[0]", top)?;
            check_finite("depth[1]", bottom)?;
            if top >= bottom {
                return bad(
                    "depth",
                    format!("[z_top, z_bottom] = [{top}, {bottom}] needs z_top < z_bottom (z is positive down)"),
                );
            }
        }
        Ok(())
    }
}

fn check_circle(c: [f64; 2], r: f64) -> Check {
    check_finite("center[0]", c[0])?;
    check_finite("center[1]", c[1])?;
    check_finite("radius", r)?;
    if r <= 0.0 {
        return bad("radius", format!("{r} m must be > 0"));
    }
    if r > MAX_EXTENT {
        return bad(
            "radius",
            format!("{r} m is beyond the {MAX_EXTENT} m limit"),
        );
    }
    Ok(())
}

fn check_polygon(v: &[[f64; 2]]) -> Check {
    if v.len() < 3 {
        let n = v.len();
        return bad(
            "vertices",
            format!("has {n} vertices; a polygon needs at least 3"),
        );
    }
    for (i, p) in v.iter().enumerate() {
        check_finite(&format!("vertices[{i}][0]"), p[0])?;
        check_finite(&format!("vertices[{i}][1]"), p[1])?;
    }
    if crate::world::polygon_area2(v).abs() < 1e-9 {
        return bad("vertices", "the polygon has zero area");
    }
    if crate::world::polygon_self_intersects(v) {
        return bad(
            "vertices",
            "the polygon intersects itself; give the vertices in order around it",
        );
    }
    Ok(())
}
