//! Algorithm 2 look-ups on the embedded database: every query answered, mirror symmetry,
//! monotone bins, bad input rejected, and entries that replay on the nonlinear plant.

use nalgebra::Vector6;
use rov_oc::control::{
    Autopilot, Feedforward, Forces, Measurement, References, VerticalRef, YawRef,
};
use rov_oc::db::embedded::default_database;
use rov_oc::db::format::EntryStatus;
use rov_oc::db::lookup::{Lookup, LookupError, Query, Selection};
use rov_oc::sim::{Simulator, State};
use rov_oc::vehicle::{NonlinearModel, VehicleParams};

fn query(psi_err_deg: f64, d: f64, u: f64) -> Query {
    let a = psi_err_deg.to_radians();
    Query {
        x: 3.0,
        y: -2.0,
        psi: 0.4,
        u,
        waypoint: [3.0 + d * (0.4 + a).cos(), -2.0 + d * (0.4 + a).sin()],
        final_speed: 0.65,
        kappa: 2.2,
        rho: 3.0,
    }
}

#[test]
fn every_query_gets_an_entry_or_a_defined_answer_and_mirrors() {
    let db = default_database().expect("embedded database");
    let lk = Lookup::new(db).unwrap();
    let g = lk.grid().clone();
    let mut entries = 0;
    for i in -359..=358 {
        // Offset from the exact midpoints between heading bins (27.5 deg, 7.5 deg, ...), where
        // the nearest bin is a tie that rounding decides differently for +e and -e.
        let e = i as f64 * 0.5 + 0.013;
        for j in 0..=300 {
            // Offset from the 0.5 m grid so no query sits exactly on rho = 3 m.
            let d = j as f64 * 0.5 + 0.01;
            for u in [0.0, 0.3, 0.65, 1.0, 1.3] {
                let a = lk.select(&query(e, d, u)).unwrap();
                let b = lk.select(&query(-e, d, u)).unwrap();
                match (a, b) {
                    (Selection::Entry(x), Selection::Entry(y)) => {
                        entries += 1;
                        assert!(lk.entry(x.index).is_some());
                        if e.abs() > 0.01 && e.abs() < 179.9 {
                            assert_eq!(x.index, y.index, "mirror of {e} deg at {d} m");
                            assert_ne!(x.frame.mirrored, y.frame.mirrored);
                        }
                        assert!(d >= 3.0);
                    }
                    (Selection::Arrived { .. }, Selection::Arrived { .. }) => assert!(d < 3.0),
                    (
                        Selection::StraightRun { heading_error, .. },
                        Selection::StraightRun { .. },
                    ) => {
                        assert!(heading_error.to_degrees().abs() < 0.5 + 1e-9)
                    }
                    (x, y) => panic!("asymmetric answers at {e} deg, {d} m: {x:?} vs {y:?}"),
                }
            }
        }
    }
    assert!(entries > 100_000);
    // Bins are monotone in |heading error| and in distance.
    let key = |e: f64, d: f64| match lk.select(&query(e, d, 0.65)).unwrap() {
        Selection::Entry(s) => Some(g.key_of(s.index)),
        _ => None,
    };
    let mut last = (0usize, 0usize);
    for i in 2..360 {
        let k = key(i as f64 * 0.5, 100.0).unwrap();
        let bin = g.headings_deg[k.heading];
        assert!(
            bin >= g.headings_deg[last.0] || i == 2,
            "heading bins not monotone at {i}"
        );
        last.0 = k.heading;
    }
    for j in 6..300 {
        let k = key(30.0, j as f64 * 0.5).unwrap();
        let dist = g.distances_m[k.distance];
        if j > 6 {
            assert!(
                dist >= g.distances_m[last.1],
                "distance bins not monotone at {j}"
            );
        }
        last.1 = k.distance;
    }
}

#[test]
fn non_finite_or_absurd_queries_are_errors() {
    let lk = Lookup::new(default_database().unwrap()).unwrap();
    for (field, q) in [
        (
            "x",
            Query {
                x: f64::NAN,
                ..query(10.0, 50.0, 0.5)
            },
        ),
        (
            "psi",
            Query {
                psi: f64::INFINITY,
                ..query(10.0, 50.0, 0.5)
            },
        ),
        (
            "u",
            Query {
                u: f64::NAN,
                ..query(10.0, 50.0, 0.5)
            },
        ),
        (
            "waypoint[1]",
            Query {
                waypoint: [1.0, f64::NEG_INFINITY],
                ..query(10.0, 50.0, 0.5)
            },
        ),
    ] {
        assert_eq!(lk.select(&q).unwrap_err(), LookupError::NonFinite(field));
    }
    let e = lk
        .select(&Query {
            kappa: 1.0,
            ..query(10.0, 50.0, 0.5)
        })
        .unwrap_err();
    assert!(e.to_string().contains("kappa"));
}

/// What a replay of an entry on the full simulator gives.
struct Replay {
    /// Energy used (J).
    energy: f64,
    /// Distance to the target position at `t_f` (m).
    position: f64,
    /// Heading error (deg) and surge error (m/s) at `t_f`.
    heading_deg: f64,
    surge: f64,
}

/// Fly entry `index` from its start state on the full 6-DOF nonlinear simulator, as WPG-OC
/// plays it: time-indexed references `u(t)`, `psi(t)`, `v(t)` from the stored trajectory, the
/// stored commands as feed-forward through the autopilots.
fn replay(index: usize) -> Replay {
    let db = default_database().unwrap();
    let sol = &db.entry(index).unwrap().solution;
    let p = VehicleParams::dst_r100_4();
    let sim = Simulator::new(NonlinearModel::new(p.clone()), db.header.ocp.dt);
    let mut ap = Autopilot::new(&p, db.header.gains);
    let mut s = State::at_rest(Vector6::zeros());
    s.nu[0] = sol.from.u;
    s.thrust = sol.trajectory[0].thrust;
    // No start_cruising: the feed-forward carries the trim thrust, the loops start from zero.
    let steps = (sol.t_f / sim.dt).round() as usize;
    for k in 0..steps {
        let x = sol.sample_at(k as f64 * sim.dt);
        let tau = p.thrusters.all().tau(&x.command);
        let refs = References {
            surge: x.vel[0],
            sway: Some(x.vel[1]),
            yaw: YawRef::Heading(x.pose[3]),
            vertical: VerticalRef::Depth(0.0),
        };
        let ff = Forces {
            z: 0.0,
            ..Forces::of_tau(tau.as_slice())
        };
        let m = Measurement {
            eta: s.eta,
            nu: s.nu,
        };
        let ff = Feedforward {
            forces: ff,
            planned: true,
            restart: false,
        };
        let cmd = ap.update_with_feedforward(&refs, &m, sim.dt, &ff);
        sim.step(&mut s, &cmd);
    }
    let t = &sol.to;
    Replay {
        energy: s.energy,
        position: (s.eta[0] - t.x).hypot(s.eta[1] - t.y),
        heading_deg: rov_oc::vehicle::kinematics::wrap_pi(s.eta[5] - t.psi).to_degrees(),
        surge: s.nu[0] - t.u,
    }
}

/// Every good entry replayed on the full simulator through the autopilots with feed-forward
/// uses within 3 % or 3 J of its stored optimal energy, whichever is more, and ends within the
/// acceptance tolerance. The 3 J are what the loops' corrections cost on the default grid's
/// 3 m stops (160 intervals), whose optima coast on 10-20 J: measured, 17 of its 675 entries
/// are above 3 %, all of them 3 m stops to rest or to 0.65 m/s, the most
/// `d=3,psi=1,ui=1,uf=0` at +26.9 % of 10.2 J (2.75 J); every other entry, and every entry of
/// the thesis' grid, is within 3 % (`ROV_REPLAY_ALL=1 cargo test --test lookup entries_replayed
/// -- --nocapture` lists them).
#[test]
fn entries_replayed_on_the_nonlinear_plant_use_their_energy_and_reach_their_target() {
    let db = default_database().unwrap();
    let tol = &db.header.ocp.tolerance;
    let mut worst: Vec<(f64, String)> = Vec::new();
    for e in db.entries.iter().filter(|e| e.status == EntryStatus::Good) {
        let key = db.header.grid.key_text(&e.key);
        let r = replay(e.index);
        let rel = r.energy / e.solution.energy - 1.0;
        worst.push((rel.abs(), key.clone()));
        if std::env::var("ROV_REPLAY_ALL").is_ok() {
            println!(
                "{key:28} {:+6.2} % end {:.3} m {:+.3} deg {:+.4} m/s",
                100.0 * rel,
                r.position,
                r.heading_deg,
                r.surge
            );
            continue;
        }
        assert!(
            (r.energy - e.solution.energy).abs() <= (0.03 * e.solution.energy).max(3.0),
            "{key}: replayed {:.1} J against the stored {:.1} J ({:+.1} %)",
            r.energy,
            e.solution.energy,
            100.0 * rel
        );
        assert!(
            r.position <= tol.position
                && r.heading_deg.abs() <= tol.heading_deg
                && r.surge.abs() <= tol.speed,
            "{key}: replay ends {:.3} m, {:+.2} deg, {:+.3} m/s off",
            r.position,
            r.heading_deg,
            r.surge
        );
    }
    worst.sort_by(|a, b| b.0.total_cmp(&a.0));
    println!(
        "largest replay energy differences: {:?}",
        &worst[..5.min(worst.len())]
    );
}

/// On the thesis grid, a waypoint behind the largest heading bin (90 deg) gets that bin's entry
/// at the smallest distance, the grid's turn, whatever the distance; at or inside the bin, the
/// printed distance rule (the largest `d_db` with `d >= kappa d_db`) holds. (The default grid
/// reaches 180 deg, so nothing is behind its largest bin: tests/db.rs,
/// `a_denser_grid_is_used_bin_by_bin`.)
#[test]
fn a_waypoint_behind_the_largest_heading_bin_gets_the_shortest_turn() {
    let lk = Lookup::new(rov_oc::db::embedded::thesis_database().unwrap()).unwrap();
    let g = lk.grid().clone();
    let psi_max = g.headings_deg.iter().copied().fold(0.0, f64::max);
    let d_min = g.distances_m.iter().copied().fold(f64::INFINITY, f64::min);
    let d_max = g.distances_m.iter().copied().fold(0.0, f64::max);
    let key = |e: f64, d: f64| match lk.select(&query(e, d, 0.65)).unwrap() {
        Selection::Entry(s) => g.key_of(s.index),
        other => panic!("{e} deg at {d} m: {other:?}"),
    };
    for d in [10.0, 50.0, 111.5, 370.0] {
        for e in [90.5, 120.0, 158.3, 179.6, -100.0, -175.0] {
            let k = key(e, d);
            assert_eq!(g.headings_deg[k.heading], psi_max, "{e} deg at {d} m");
            assert_eq!(g.distances_m[k.distance], d_min, "{e} deg at {d} m");
        }
    }
    let k = key(85.0, 111.5);
    assert_eq!(g.headings_deg[k.heading], psi_max);
    assert_eq!(g.distances_m[k.distance], d_max);
}
