//! Cross-track and vertical-track errors of a run against its route, for every method alike.
//!
//! Leg `k` of a route runs from waypoint `k - 1` (the start for `k = 0`) to waypoint `k`; at
//! each recorded sample the active waypoint says which leg the vehicle is on. From the true
//! position:
//!
//! * the **cross-track error** is the signed horizontal distance from the leg's line, positive
//!   to the right of its direction (Fossen's `y_e`); a pitch-plane leg without horizontal
//!   extent (straight up or down) is measured from the plane;
//! * the **vertical-track error** is the signed distance from the leg in its vertical plane
//!   (`along`, `z`), positive below it; in the yaw plane, the depth error from the held depth.
//!
//! The leg ends ([`TrackErrors::leg_ends`]) are the errors at the last sample on each leg, i.e.
//! where its waypoint was accepted or missed. With `psi_f` requested in the yaw plane or 3D the
//! last leg is a planned final approach that leaves the leg on purpose: it is left out of the
//! RMS and maximum, and its end is measured against the final straight, the line through the
//! last waypoint at `psi_f` ([`crate::guidance::approach`]).

use crate::guidance::mission::{MissionResult, Record};
use crate::guidance::path::Segment;
use crate::guidance::Plane;
use crate::scenario::Scenario;
use serde::Serialize;

/// The errors at the end of a leg.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LegEnd {
    /// The leg's waypoint.
    pub waypoint: usize,
    /// Cross-track error at the leg's last sample (m).
    #[serde(rename = "cross_track_m")]
    pub cross_track: f64,
    /// Vertical-track error there (m).
    #[serde(rename = "vertical_track_m")]
    pub vertical_track: f64,
}

/// Cross-track and vertical-track figures of a run (module docs).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TrackErrors {
    /// RMS of the cross-track error over the legs (m).
    #[serde(rename = "cross_track_rms_m")]
    pub cross_track_rms: f64,
    /// Largest absolute cross-track error over the legs (m).
    #[serde(rename = "cross_track_max_m")]
    pub cross_track_max: f64,
    /// RMS of the vertical-track error (m).
    #[serde(rename = "vertical_track_rms_m")]
    pub vertical_track_rms: f64,
    /// Largest absolute vertical-track error (m).
    #[serde(rename = "vertical_track_max_m")]
    pub vertical_track_max: f64,
    /// The errors at the end of every leg flown.
    pub leg_ends: Vec<LegEnd>,
}

/// The route's legs and what the errors are measured against.
struct Route {
    start: [f64; 3],
    wps: Vec<[f64; 3]>,
    plane: Plane,
    psi0: f64,
    final_line: Option<Segment>,
}

impl Route {
    fn of(s: &Scenario) -> Self {
        let wps = s.waypoints_ned();
        let plane = s.plane();
        let final_line = match (s.final_values.psi_deg, plane) {
            (Some(p), Plane::Yaw | Plane::ThreeD) => {
                let w = wps[wps.len() - 1];
                let (sn, c) = p.to_radians().sin_cos();
                Some(Segment::Line {
                    a: [w[0] - c, w[1] - sn],
                    b: [w[0], w[1]],
                })
            }
            _ => None,
        };
        Self {
            start: s.initial.position,
            wps,
            plane,
            psi0: s.initial.heading_deg.to_radians(),
            final_line,
        }
    }

    /// `true` if leg `k` is a planned final approach.
    fn approach(&self, k: usize) -> bool {
        self.final_line.is_some() && k + 1 == self.wps.len()
    }

    /// `(cross, vertical)` of the true position of `rec` on leg `k`.
    fn errors(&self, k: usize, rec: &Record) -> (f64, f64) {
        let e = &rec.sample.eta;
        let a = k.checked_sub(1).map_or(self.start, |j| self.wps[j]);
        let b = self.wps[k];
        let h = (b[0] - a[0]).hypot(b[1] - a[1]);
        let (sn, c) = self.psi0.sin_cos();
        let line = if h < 1e-6 {
            Segment::Line {
                a: [a[0], a[1]],
                b: [a[0] + c, a[1] + sn],
            }
        } else {
            Segment::Line {
                a: [a[0], a[1]],
                b: [b[0], b[1]],
            }
        };
        let t = line.track([e[0], e[1]]);
        let vertical = match self.plane {
            Plane::Yaw => e[2] - self.start[2],
            Plane::Pitch | Plane::ThreeD => {
                let leg = Segment::Line {
                    a: [0.0, 0.0],
                    b: [line.track([b[0], b[1]]).along, b[2] - a[2]],
                };
                leg.track([t.along, e[2] - a[2]]).cross
            }
        };
        (t.cross, vertical)
    }
}

/// The per-sample errors of `r`, `None` where no leg is active (module docs).
pub fn sample_errors(s: &Scenario, r: &MissionResult) -> Vec<Option<(f64, f64)>> {
    let route = Route::of(s);
    r.log
        .iter()
        .map(|rec| rec.active.map(|k| route.errors(k, rec)))
        .collect()
}

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
}

/// The track figures of `r`, a run of `s` (module docs).
pub fn track_errors(s: &Scenario, r: &MissionResult) -> TrackErrors {
    let route = Route::of(s);
    let (mut cross, mut vert) = (Vec::new(), Vec::new());
    let mut leg_ends: Vec<LegEnd> = Vec::new();
    for rec in &r.log {
        let Some(k) = rec.active else { continue };
        let (mut c, v) = route.errors(k, rec);
        if route.approach(k) {
            let fl = route.final_line.expect("an approach has a final line");
            c = fl.track([rec.sample.eta[0], rec.sample.eta[1]]).cross;
        } else {
            cross.push(c);
            vert.push(v);
        }
        let end = LegEnd {
            waypoint: k,
            cross_track: c,
            vertical_track: v,
        };
        match leg_ends.last_mut() {
            Some(l) if l.waypoint == k => *l = end,
            _ => leg_ends.push(end),
        }
    }
    let max = |v: &[f64]| v.iter().map(|x| x.abs()).fold(f64::NAN, f64::max);
    TrackErrors {
        cross_track_rms: rms(&cross),
        cross_track_max: max(&cross),
        vertical_track_rms: rms(&vert),
        vertical_track_max: max(&vert),
        leg_ends,
    }
}
