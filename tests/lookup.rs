//! Algorithm 2 look-ups on the embedded database: every query answered, mirror symmetry,
//! monotone bins, bad input rejected, and entries that replay on the nonlinear plant.

use nalgebra::Vector6;
use rov_oc::control::{Autopilot, Measurement, References, VerticalRef, YawRef};
use rov_oc::db::embedded::default_database;
use rov_oc::db::lookup::{Lookup, LookupError, Query, Selection};
use rov_oc::ocp::problem::schedule_at;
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

/// Fly entry `index` from its start state on the nonlinear plant with the same autopilots.
fn replay(index: usize) -> (f64, f64) {
    let db = default_database().unwrap();
    let e = db.entry(index).unwrap();
    let sol = &e.solution;
    let p = VehicleParams::dst_r100_4();
    let sim = Simulator::new(NonlinearModel::new(p.clone()), db.header.ocp.dt);
    let mut ap = Autopilot::new(&p, db.header.gains);
    let mut s = State::at_rest(Vector6::zeros());
    s.nu[0] = sol.from.u;
    let trim = -p.damping.linear[0] * sol.from.u - p.damping.quadratic[0] * sol.from.u.powi(2);
    s.thrust = [trim / 2.0, trim / 2.0, 0.0, 0.0];
    ap.start_cruising(sol.from.u, trim);
    let n = sol.intervals;
    let steps = (sol.t_f / sim.dt).round() as usize;
    for k in 0..steps {
        let [u, psi, _] = schedule_at(&sol.schedule, n, k as f64 * sim.dt / sol.t_f);
        let refs = References {
            surge: u,
            sway: None,
            yaw: YawRef::Heading(psi),
            vertical: VerticalRef::Heave(0.0),
        };
        let cmd = ap.update(
            &refs,
            &Measurement {
                eta: s.eta,
                nu: s.nu,
            },
            sim.dt,
        );
        sim.step(&mut s, &cmd);
    }
    let t = &sol.terminal;
    let pos = (s.eta[0] - t.x).hypot(s.eta[1] - t.y);
    let d = sol.to.x.hypot(sol.to.y);
    (pos, d)
}

#[test]
fn entries_replayed_on_the_nonlinear_plant_end_near_their_stored_end() {
    let db = default_database().unwrap();
    let mut rel = Vec::new();
    for e in db
        .entries
        .iter()
        .filter(|e| e.status == rov_oc::db::format::EntryStatus::Good)
    {
        let (err, d) = replay(e.index);
        rel.push((err / d, err, db.header.grid.key_text(&e.key)));
    }
    rel.sort_by(|a, b| b.0.total_cmp(&a.0));
    for (r, err, key) in rel.iter().take(8) {
        println!(
            "replay {key}: {err:.2} m ({:.1} % of the distance)",
            100.0 * r
        );
    }
    let median = rel[rel.len() / 2].0;
    println!(
        "median replay error {:.2} % of the distance",
        100.0 * median
    );
    let worst_long = rel.iter().find(|x| !x.2.starts_with("d=3,")).unwrap();
    println!(
        "worst 20-40 m entry: {} {:.2} m ({:.1} %)",
        worst_long.2,
        worst_long.1,
        100.0 * worst_long.0
    );
    // The entries are solved on the LTI model (Case 2 drag, twice the nonlinear drag at
    // 0.65 m/s, and linear yaw damping); the autopilots track the same speed and heading
    // references on the nonlinear plant, so the end points differ by the transients the two
    // models disagree on, most in short tight manoeuvres where the nonlinear vehicle, with its
    // weak low-speed damping, coasts further, and when accelerating from rest to top speed, where
    // the nonlinear vehicle (6.9 N of drag at 0.5 m/s against the LTI's 17 N) gets ahead along
    // the track. Tolerances: 15 % of the distance for the 20 m and 40 m entries; 2 m for the 3 m entries, which Algorithm 2 only flies inside kappa x 3 m of
    // a waypoint, where the circle of acceptance and the next look-up absorb it; 5 % median.
    for (r, err, key) in &rel {
        let ok = if key.starts_with("d=3,") {
            *err <= 2.0
        } else {
            *r <= 0.15
        };
        assert!(ok, "{key}: {err:.2} m off ({:.1} %)", 100.0 * r);
    }
    assert!(median <= 0.05, "median {:.2} %", 100.0 * median);
}
