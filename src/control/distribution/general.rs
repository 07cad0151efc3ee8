//! The force distribution for any layout: least squares with redistribution
//! (docs/decisions.md, D72).
//!
//! Every force the autopilots command moves the thrusts along the least-norm thrust change
//! that makes one unit of that force alone: `d = B^+ e` with `B` the allocation matrix
//! ([`ThrusterSet::columns`]) restricted to the rows the distribution holds and `e` the unit
//! vector of the force's row. Every other held row is left as it is: the forces already set,
//! the ones still to come at zero, and the roll and pitch moments where the layout controls
//! them on their own ([`ThrusterSet::independent_rows`]), so that a vehicle with vertical
//! thrusters at its corners keeps level. Unsaturated, the forces together are therefore met
//! by the least-squares thrusts, the minimum of `sum_i T_i^2`.
//!
//! When a thruster reaches its limit it is held there and the others move along the least-norm
//! change without it (redistribution): with `P` the projector onto the thrust changes that
//! change no held row and no held thruster, holding thruster `j` turns the direction into
//! `d - (d_j / P_jj) P e_j` and the projector into `P - P e_j e_j' P / P_jj` (a rank-one
//! update, no factorization in the loop). When `P_jj` is zero no thrust change can replace
//! thruster `j`: that is the end of the force's range. A fully-actuated layout (the
//! DST-R-100-4's) has `P = 0`, so its ranges end at the first limit, as the thesis' law's do.

use super::{narrowed, Distribution, Dof};
use crate::vehicle::thrusters::{ThrusterSet, Thrusts, MAX_THRUSTERS};

/// A direction component below this fraction of the largest one is zero (it cannot reach a
/// limit).
const NEGLIGIBLE: f64 = 1e-12;

/// The general allocator of one layout (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct General {
    set: ThrusterSet,
    /// The rows of `tau` the distribution holds.
    rows: [bool; 6],
    /// `B^+ e_r`: the least-norm thrusts of one unit along each held row `r`.
    unit: [[f64; MAX_THRUSTERS]; 6],
    /// `I - B^+ B`: the projector onto the thrust changes that change no held row.
    null: [[f64; MAX_THRUSTERS]; MAX_THRUSTERS],
}

impl General {
    /// The allocator of `set`.
    pub fn new(set: &ThrusterSet) -> Self {
        let rows = set.independent_rows();
        let held: Vec<usize> = (0..6).filter(|&r| rows[r]).collect();
        let n = set.len();
        let b = nalgebra::DMatrix::from_fn(held.len(), n, |k, i| set.columns()[i][held[k]]);
        let pinv = b
            .clone()
            .pseudo_inverse(1e-12)
            .expect("the SVD of a finite matrix converges");
        let mut unit = [[0.0; MAX_THRUSTERS]; 6];
        for (k, &r) in held.iter().enumerate() {
            for i in 0..n {
                unit[r][i] = pinv[(i, k)];
            }
        }
        let bb = &pinv * &b;
        let mut null = [[0.0; MAX_THRUSTERS]; MAX_THRUSTERS];
        for i in 0..n {
            for j in 0..n {
                null[i][j] = f64::from(u8::from(i == j)) - bb[(i, j)];
            }
        }
        Self {
            set: *set,
            rows,
            unit,
            null,
        }
    }

    /// Number of thrusters.
    pub fn len(&self) -> usize {
        self.set.len()
    }

    /// Whether the layout has no thruster.
    pub fn is_empty(&self) -> bool {
        self.set.is_empty()
    }

    /// The least-norm thrusts of one unit along row `r` alone, unsaturated.
    pub fn unit(&self, r: usize) -> Thrusts {
        Thrusts::from_slice(&self.unit[r][..self.len()])
    }

    /// Move the thrusts `t` so that row `r` changes by `delta` (`+-inf`: as far as it goes),
    /// every other held row unchanged, holding each thruster that reaches its limit (module
    /// docs). Returns the change made.
    pub fn walk(&self, t: &mut [f64; MAX_THRUSTERS], r: usize, delta: f64) -> f64 {
        if delta == 0.0 || delta.is_nan() || !self.rows[r] {
            return 0.0;
        }
        let n = self.len();
        let sign = delta.signum();
        let (mut left, mut made) = (delta.abs(), 0.0);
        let mut pinned = [false; MAX_THRUSTERS];
        let mut d = self.unit[r];
        let mut p = self.null;
        loop {
            let scale = d[..n].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let (mut step, mut block) = (left, None);
            for i in (0..n).filter(|&i| !pinned[i]) {
                let di = sign * d[i];
                if di.abs() <= NEGLIGIBLE * scale {
                    continue;
                }
                let (lo, hi) = self.set.limits(i);
                let room = (if di > 0.0 { hi - t[i] } else { lo - t[i] } / di).max(0.0);
                if room < step {
                    (step, block) = (room, Some(i));
                }
            }
            if block.is_none() && !step.is_finite() {
                break;
            }
            for i in (0..n).filter(|&i| !pinned[i]) {
                t[i] += step * sign * d[i];
            }
            made += step;
            left -= step;
            let Some(j) = block else { break };
            let (lo, hi) = self.set.limits(j);
            t[j] = if sign * d[j] > 0.0 { hi } else { lo };
            pinned[j] = true;
            let pj: [f64; MAX_THRUSTERS] = std::array::from_fn(|i| p[i][j]);
            if pj[j].is_nan() || pj[j] <= NULL_PIVOT {
                break;
            }
            let alpha = -d[j] / pj[j];
            for i in 0..n {
                d[i] += alpha * pj[i];
                for k in 0..n {
                    p[i][k] -= pj[i] * pj[k] / pj[j];
                }
            }
            d[j] = 0.0;
        }
        sign * made
    }

    /// The range `(lo, hi)` of row `r` from thrusts `t` whose rows are `tau` (module docs).
    pub fn row_range(&self, t: &[f64; MAX_THRUSTERS], tau: &[f64; 6], r: usize) -> (f64, f64) {
        let reach = |delta: f64| self.walk(&mut t.clone(), r, delta);
        (
            tau[r] + reach(f64::NEG_INFINITY),
            tau[r] + reach(f64::INFINITY),
        )
    }
}

/// The general allocator's distribution in progress: the thrusts of the forces set and their
/// generalized force.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    thrust: [f64; MAX_THRUSTERS],
    tau: [f64; 6],
}

impl Distribution for General {
    type State = State;

    fn start(&self) -> State {
        State {
            thrust: [0.0; MAX_THRUSTERS],
            tau: [0.0; 6],
        }
    }

    fn range(&self, a: &State, dof: Dof, gamma: f64) -> (f64, f64) {
        let (lo, hi) = self.row_range(&a.thrust, &a.tau, dof.row());
        if dof == Dof::Yaw {
            narrowed(lo, hi, gamma)
        } else {
            (lo, hi)
        }
    }

    fn set(&self, a: &mut State, dof: Dof, value: f64) {
        let r = dof.row();
        a.tau[r] += self.walk(&mut a.thrust, r, value - a.tau[r]);
    }

    fn thrusts(&self, a: &State, _gamma: f64) -> Thrusts {
        Thrusts::from_slice(&a.thrust[..self.len()])
    }
}

/// A diagonal entry of the projector below this means no thrust change can replace that
/// thruster (it is `0` exactly on a fully-actuated layout, `1e-16` after rounding).
const NULL_PIVOT: f64 = 1e-9;

#[cfg(test)]
mod tests {
    use super::super::{
        distribute, with_distribution, Allocator, Distribution, Dof, Forces, Geometry,
    };
    use crate::vehicle::thrusters::{Mount, PowerLaw, PowerMap, Thruster, ThrusterLayout};
    use crate::vehicle::VehicleParams;
    use rand::{Rng, SeedableRng};

    /// The autopilot's sequence: each force in the priority order clamped to its range; the
    /// ranges and the thrusts.
    fn sequence(a: &Allocator, f: &Forces, gamma: f64) -> (Vec<(f64, f64)>, Vec<f64>) {
        with_distribution!(a, d => {
            let mut al = d.start();
            let mut ranges = Vec::new();
            for dof in Dof::PRIORITY {
                let (lo, hi) = d.range(&al, dof, gamma);
                ranges.push((lo, hi));
                d.set(&mut al, dof, f.get(dof).clamp(lo, hi));
            }
            (ranges, d.thrusts(&al, gamma).to_vec())
        })
    }

    /// D73: on the DST-R-100-4 the general distribution is the thesis' law: the same ranges
    /// for every loop and the same thrusts, to rounding, over forces that saturate every way.
    #[test]
    fn on_the_dst_r100_4_the_general_distribution_is_the_thesis_law() {
        let p = VehicleParams::dst_r100_4().thrusters;
        let (thesis, general) = (Allocator::new(&p), Allocator::general(&p));
        assert!(matches!(thesis, Allocator::Thesis(_)));
        let g = Geometry::of(&p).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(69);
        let mut saturated = 0;
        for _ in 0..2000 {
            let f = Forces {
                x: rng.random_range(-60.0..60.0),
                y: rng.random_range(-30.0..30.0),
                z: rng.random_range(-30.0..30.0),
                n: rng.random_range(-6.0..6.0),
            };
            let gamma = if rng.random_bool(0.5) {
                2.0
            } else {
                rng.random_range(0.1..2.0)
            };
            let (r0, t0) = sequence(&thesis, &f, gamma);
            let (r1, t1) = sequence(&general, &f, gamma);
            for (a, b) in r0.iter().zip(&r1) {
                assert!(
                    (a.0 - b.0).abs() < 1e-12 && (a.1 - b.1).abs() < 1e-12,
                    "{f:?} {r0:?} {r1:?}"
                );
            }
            for (a, b) in t0.iter().zip(&t1) {
                assert!(
                    (a - b).abs() < 1e-12,
                    "{f:?} gamma {gamma}: {t0:?} vs {t1:?}"
                );
            }
            // The one-shot law is the same sequence.
            assert_eq!(*thesis.distribute(gamma, &f), distribute(&g, gamma, &f));
            saturated += usize::from(t0.iter().any(|v| v.abs() > 22.0 - 1e-9));
        }
        assert!(saturated > 500, "only {saturated} saturated cases");
    }

    /// Four horizontal thrusters at 45 deg and four vertical ones at the corners, as on
    /// vectored ROVs (a test geometry, not a real vehicle's), limits 40 N forward and 25 N in
    /// reverse; the third horizontal one gives only `weak` N forward.
    fn vectored(weak: f64) -> ThrusterLayout {
        let law = PowerMap::symmetric(PowerLaw::thesis(0.5));
        let unit = |position: [f64; 3], direction: [f64; 3]| Thruster {
            name: String::new(),
            mount: Mount::Placed {
                position,
                direction,
            },
            forward_max: 40.0,
            reverse_max: 25.0,
            time_constant: 0.1,
            power: law,
        };
        let (x, y, z) = (0.15, 0.1, 0.05);
        let mut units = vec![
            unit([x, -y, z], [1.0, 1.0, 0.0]),
            unit([x, y, z], [1.0, -1.0, 0.0]),
            unit([-x, -y, z], [1.0, -1.0, 0.0]),
            unit([-x, y, z], [1.0, 1.0, 0.0]),
            unit([0.1, -0.2, -0.05], [0.0, 0.0, 1.0]),
            unit([0.1, 0.2, -0.05], [0.0, 0.0, 1.0]),
            unit([-0.1, -0.2, -0.05], [0.0, 0.0, 1.0]),
            unit([-0.1, 0.2, -0.05], [0.0, 0.0, 1.0]),
        ];
        units[2].forward_max = weak;
        ThrusterLayout::new(units, 0.5).unwrap()
    }

    fn within_limits(p: &ThrusterLayout, t: &[f64]) {
        for (i, v) in t.iter().enumerate() {
            let (lo, hi) = p.all().limits(i);
            assert!(*v >= lo - 1e-9 && *v <= hi + 1e-9, "T{} = {v}", i + 1);
        }
    }

    #[test]
    fn an_over_actuated_layout_gets_the_least_squares_thrusts_and_stays_level() {
        let p = vectored(40.0);
        p.validate_fields().unwrap();
        let a = Allocator::new(&p);
        assert!(matches!(a, Allocator::General(_)));
        let f = Forces {
            x: 30.0,
            y: -12.0,
            z: 15.0,
            n: 2.0,
        };
        let t = a.distribute(2.0, &f);
        let tau = p.all().tau(&t);
        let want = [f.x, f.y, f.z, 0.0, 0.0, f.n];
        for (g, w) in tau.iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "{tau:?}");
        }
        // The least-norm solution of B T = tau: T = B^+ tau.
        let b = nalgebra::DMatrix::from_fn(6, 8, |r, i| p.all().columns()[i][r]);
        let pinv = b.pseudo_inverse(1e-12).unwrap();
        let t_ls = pinv * nalgebra::DVector::from_column_slice(&want);
        for (g, w) in t.iter().zip(t_ls.iter()) {
            assert!((g - w).abs() < 1e-9, "{t:?} vs {t_ls}");
        }
    }

    #[test]
    fn a_saturated_thruster_is_held_and_the_others_give_the_rest() {
        let p = vectored(15.0);
        let a = Allocator::new(&p);
        let Allocator::General(gen) = a else {
            unreachable!()
        };
        // Along the least-squares direction the weak thruster ends surge first ...
        let unit = gen.unit(0);
        let first_limit = (0..8)
            .filter(|&i| unit[i].abs() > 1e-12)
            .map(|i| {
                let (lo, hi) = p.all().limits(i);
                if unit[i] > 0.0 {
                    hi / unit[i]
                } else {
                    lo / unit[i]
                }
            })
            .fold(f64::INFINITY, f64::min);
        // ... held there, the others go on to their own limits.
        let full = a.max_force(Dof::Surge);
        assert!(full > first_limit + 5.0, "{full} N vs {first_limit} N");
        let t = a.distribute(
            2.0,
            &Forces {
                x: 1e4,
                ..Forces::default()
            },
        );
        within_limits(&p, &t);
        let tau = p.all().tau(&t);
        assert!((tau[0] - full).abs() < 1e-9, "{tau:?}");
        assert!(
            tau.iter().skip(1).all(|v| v.abs() < 1e-9),
            "pure surge: {tau:?}"
        );
    }

    #[test]
    fn saturation_keeps_the_higher_priorities() {
        let p = vectored(15.0);
        let a = Allocator::new(&p);
        let f = Forces {
            x: 500.0,
            y: 8.0,
            z: -5.0,
            n: 3.0,
        };
        let (ranges, t) = sequence(&a, &f, 2.0);
        within_limits(&p, &t);
        let tau = p.all().tau(&t);
        let want = [ranges[3].1, 8.0, -5.0, 0.0, 0.0, 3.0];
        for (g, w) in tau.iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "{tau:?} vs {want:?}");
        }
        // Surge got what sway, heave and yaw left, less than it has alone.
        assert!(
            ranges[3].1 < a.max_force(Dof::Surge) && ranges[3].1 > 20.0,
            "{ranges:?}"
        );
    }
}
