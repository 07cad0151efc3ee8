//! The forward-looking sonar of Sec 5.5 (Fig 5.32): a horizontal fan of `beam_deg` (90 deg for
//! the BlueView P900-90) centred on the bow, seeing up to `range_m` (30 m in the thesis'
//! simulations, "within its optimal range" of 100 m).
//!
//! The model casts `n` rays across the aperture, `spacing_deg` apart (1 deg by default: 91 rays
//! for 90 deg), from the vehicle's position along `psi + bearing`, and keeps the nearest hit of
//! each ray among the obstacles that exist at the vehicle's depth. A scan therefore reports,
//! per beam with a hit, the bearing relative to the bow (rad, positive to starboard, as `psi`)
//! and the range (m). Nothing outside the fan or beyond the range is reported; obstacles above
//! or below the vehicle (outside their depth range) are invisible. The vehicle is treated as
//! level (roll and pitch do not tilt the fan). There is no noise, clutter or beam width: a ray
//! either hits or not.
//!
//! [`Sonar::scan_into`] reuses the caller's [`Scan`], so a run allocates once.

use super::Obstacle;
use crate::input::{check_interval, InputError, Validate};
use serde::{Deserialize, Serialize};

/// Sonar settings, a scenario's `[sonar]` table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SonarConfig {
    /// Horizontal aperture (deg): 90 for the P900-90 (Sec 5.5).
    pub beam_deg: f64,
    /// Maximum range (m): 30 as in the thesis' simulations.
    pub range_m: f64,
    /// Spacing of the simulated rays across the aperture (deg).
    pub spacing_deg: f64,
}

impl Default for SonarConfig {
    /// BlueView P900-90 as simulated in Sec 5.5: 90 deg, 30 m; rays 1 deg apart.
    fn default() -> Self {
        Self {
            beam_deg: 90.0,
            range_m: 30.0,
            spacing_deg: 1.0,
        }
    }
}

impl Validate for SonarConfig {
    /// Check the fields: `0 < beam_deg <= 360`, `0 < range_m <= 1000`,
    /// `0.01 <= spacing_deg <= beam_deg`; the field is relative to the table.
    fn validate(&self) -> Result<(), InputError> {
        check_interval("beam_deg", self.beam_deg, 0.0, 360.0, true)?;
        check_interval("range_m", self.range_m, 0.0, 1000.0, true)?;
        check_interval("spacing_deg", self.spacing_deg, 0.01, self.beam_deg, false)
    }
}

/// One sonar return: the nearest hit along one beam.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Return {
    /// Bearing relative to the bow (rad), positive to starboard (right).
    pub bearing: f64,
    /// Range (m).
    pub range: f64,
    /// The obstacle hit (index into the obstacle list).
    pub obstacle: usize,
}

/// The returns of one scan, in beam order (port to starboard).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Scan {
    /// Time of the scan (s).
    pub t: f64,
    /// Returns of the beams that hit something.
    pub returns: Vec<Return>,
}

impl Scan {
    /// `true` if nothing was seen.
    pub fn is_empty(&self) -> bool {
        self.returns.is_empty()
    }

    /// The nearest return.
    pub fn nearest(&self) -> Option<Return> {
        self.returns
            .iter()
            .copied()
            .min_by(|a, b| a.range.total_cmp(&b.range))
    }
}

/// The forward-looking sonar: the ray bearings precomputed from a [`SonarConfig`].
#[derive(Debug, Clone, PartialEq)]
pub struct Sonar {
    cfg: SonarConfig,
    bearings: Vec<f64>,
}

impl Sonar {
    /// A sonar with `cfg` (assumed validated; degenerate values give one ray straight ahead).
    pub fn new(cfg: SonarConfig) -> Self {
        let half = 0.5 * cfg.beam_deg;
        let spacing = if cfg.spacing_deg.is_finite() && cfg.spacing_deg > 0.0 {
            cfg.spacing_deg
        } else {
            cfg.beam_deg.max(1.0)
        };
        let n = ((cfg.beam_deg / spacing).floor().max(0.0) as usize).min(100_000) + 1;
        let start = -half + 0.5 * (cfg.beam_deg - (n - 1) as f64 * spacing);
        let bearings = (0..n)
            .map(|i| (start + i as f64 * spacing).to_radians())
            .collect();
        Self { cfg, bearings }
    }

    /// The settings.
    pub fn config(&self) -> &SonarConfig {
        &self.cfg
    }

    /// Ray bearings relative to the bow (rad), port to starboard.
    pub fn bearings(&self) -> &[f64] {
        &self.bearings
    }

    /// Scan from position `p = [x, y, z]` at heading `psi` (rad) into `out` (cleared first):
    /// per ray, the nearest hit within range among the obstacles existing at depth `z`.
    pub fn scan_into(&self, obstacles: &[Obstacle], p: [f64; 3], psi: f64, out: &mut Scan) {
        out.returns.clear();
        let range = self.cfg.range_m;
        let origin = [p[0], p[1]];
        let half = 0.5 * self.cfg.beam_deg.to_radians();
        // Quick rejection: obstacles at depth whose bounding circle is within range and not
        // wholly behind the fan. At most 64 candidates are kept on the stack; beyond that all
        // are tested.
        let mut cand = [0usize; 64];
        let mut nc = 0usize;
        let mut all = false;
        for (i, o) in obstacles.iter().enumerate() {
            if !o.at_depth(p[2]) {
                continue;
            }
            let (c, r) = o.bounding_circle();
            let (dx, dy) = (c[0] - origin[0], c[1] - origin[1]);
            let d = dx.hypot(dy);
            if d - r > range {
                continue;
            }
            if d > r {
                let rel = crate::vehicle::kinematics::wrap_pi(dy.atan2(dx) - psi).abs();
                let ang = (r / d).asin();
                if rel - ang > half + 1e-9 {
                    continue;
                }
            }
            if nc < cand.len() {
                cand[nc] = i;
                nc += 1;
            } else {
                all = true;
            }
        }
        if nc == 0 {
            return;
        }
        for &b in &self.bearings {
            let (s, c) = (psi + b).sin_cos();
            let dir = [c, s];
            let mut best: Option<(f64, usize)> = None;
            let mut test = |i: usize| {
                let o = &obstacles[i];
                if !o.at_depth(p[2]) {
                    return;
                }
                if let Some(t) = o.ray_cast(origin, dir, range) {
                    if best.is_none_or(|(bt, _)| t < bt) {
                        best = Some((t, i));
                    }
                }
            };
            if all {
                (0..obstacles.len()).for_each(&mut test);
            } else {
                cand[..nc].iter().for_each(|&i| test(i));
            }
            if let Some((range, obstacle)) = best {
                out.returns.push(Return {
                    bearing: b,
                    range,
                    obstacle,
                });
            }
        }
    }

    /// Scan into a new [`Scan`] (allocates; see [`Sonar::scan_into`]).
    pub fn scan(&self, obstacles: &[Obstacle], p: [f64; 3], psi: f64) -> Scan {
        let mut s = Scan::default();
        self.scan_into(obstacles, p, psi, &mut s);
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_has_91_rays_across_90_deg() {
        let s = Sonar::new(SonarConfig::default());
        assert_eq!(s.bearings().len(), 91);
        assert!((s.bearings()[0] + 45f64.to_radians()).abs() < 1e-12);
        assert!((s.bearings()[90] - 45f64.to_radians()).abs() < 1e-12);
        assert!(SonarConfig::default().validate().is_ok());
        let bad = SonarConfig {
            range_m: -1.0,
            ..SonarConfig::default()
        };
        assert_eq!(
            bad.validate().unwrap_err().field.as_deref(),
            Some("range_m")
        );
    }

    #[test]
    fn sees_what_is_in_the_fan_and_nothing_else() {
        let s = Sonar::new(SonarConfig::default());
        let ahead = [Obstacle::circle([20.0, 0.0], 2.0)];
        let scan = s.scan(&ahead, [0.0, 0.0, 5.0], 0.0);
        let n = scan.nearest().unwrap();
        assert!(
            n.bearing.abs() < 1e-12 && (n.range - 18.0).abs() < 1e-9,
            "{n:?}"
        );
        // Angular half-width asin(2/20) = 5.7 deg: rays -5..5 hit.
        assert_eq!(scan.returns.len(), 11);
        // Beyond range, behind, outside the fan (60 deg to starboard), other depth.
        let far = [Obstacle::circle([40.0, 0.0], 2.0)];
        assert!(s.scan(&far, [0.0, 0.0, 5.0], 0.0).is_empty());
        assert!(s
            .scan(&ahead, [0.0, 0.0, 5.0], std::f64::consts::PI)
            .is_empty());
        let side = [Obstacle::circle(
            [
                20.0 * 60f64.to_radians().cos(),
                20.0 * 60f64.to_radians().sin(),
            ],
            1.0,
        )];
        assert!(s.scan(&side, [0.0, 0.0, 5.0], 0.0).is_empty());
        // Turned 30 deg to starboard, the side obstacle is at bearing +30 deg.
        let sc = s.scan(&side, [0.0, 0.0, 5.0], 30f64.to_radians());
        let n = sc.nearest().unwrap();
        assert!((n.bearing.to_degrees() - 30.0).abs() < 0.5, "{n:?}");
        let mut deep = Obstacle::circle([20.0, 0.0], 2.0);
        deep.depth = Some([10.0, 20.0]);
        assert!(s.scan(&[deep.clone()], [0.0, 0.0, 5.0], 0.0).is_empty());
        assert!(!s.scan(&[deep], [0.0, 0.0, 12.0], 0.0).is_empty());
    }

    #[test]
    fn nearest_hit_per_beam_and_port_is_negative() {
        let s = Sonar::new(SonarConfig::default());
        // A wall across the path at x = 10 and a small circle in front of it to port.
        let obs = [
            Obstacle::polygon(vec![
                [10.0, -50.0],
                [11.0, -50.0],
                [11.0, 50.0],
                [10.0, 50.0],
            ]),
            Obstacle::circle([5.0, -2.0], 0.5),
        ];
        let scan = s.scan(&obs, [0.0, 0.0, 0.0], 0.0);
        assert_eq!(scan.returns.len(), 91);
        let n = scan.nearest().unwrap();
        assert_eq!(n.obstacle, 1);
        assert!(n.bearing < 0.0, "port is negative: {n:?}");
        // Straight ahead the wall is 10 m away.
        let mid = scan
            .returns
            .iter()
            .find(|r| r.bearing.abs() < 1e-9)
            .unwrap();
        assert!((mid.range - 10.0).abs() < 1e-9 && mid.obstacle == 0);
        // At 45 deg the wall is 10 / cos 45 away.
        let edge = scan.returns.last().unwrap();
        assert!((edge.range - 10.0 * 2f64.sqrt()).abs() < 1e-9);
    }
}
