//! Algorithm 2 look-ups on the embedded database: every query answered, mirror symmetry,
//! monotone bins, bad input rejected, and entries that replay on the nonlinear plant.

use nalgebra::Vector6;
use rov_oc::control::{Autopilot, Measurement, References, VerticalRef, YawRef};
use rov_oc::db::embedded::default_database;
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
    for i in -359..=359 {
        let e = i as f64 * 0.5;
        for j in 0..=300 {
            let d = j as f64 * 0.5;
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
        let i = (k * n / steps).min(n - 1);
        let refs = References {
            surge: sol.schedule[i],
            sway: None,
            yaw: YawRef::Heading(sol.schedule[n + i]),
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
    let mut worst: f64 = 0.0;
    for e in db.entries.iter().step_by(7) {
        let (err, d) = replay(e.index);
        // The entries are solved on the LTI model (Case 2 drag); the autopilots track the same
        // speed and heading references on the nonlinear plant, so positions agree to a few
        // percent of the distance flown: 5 % + 0.5 m.
        assert!(
            err <= 0.05 * d + 0.5,
            "entry {}: {err:.2} m off after {d} m",
            e.index
        );
        worst = worst.max(err / d);
    }
    println!("worst replay error {:.2} % of the distance", 100.0 * worst);
}
