//! EKF navigation (Chapter 6): Jacobians, convergence after the thesis' simulations 1 and 2,
//! NEES consistency over a seeded Monte Carlo, the tenfold noise jump (Figs 6.5, 6.9) with the
//! adaptive variant, chi-square quantiles and configuration validation.
//!
//! Truths are the open-loop thrust schedules of `rov_oc::nav::replay` on the 6-DOF plant; the
//! filter runs at 10 Hz. `cargo test --test ekf -- --ignored --nocapture` prints the figures
//! reported in docs/navigation.md.

use nalgebra::{Matrix4, Vector4, Vector6};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rov_oc::input::{InputError, Validate};
use rov_oc::nav::consistency::{anees_band, chi2_quantile, normal_quantile, rms, settling_time};
use rov_oc::nav::ekf::{measure, measurement_jacobian};
use rov_oc::nav::model::{self, Inputs, N_INPUTS};
use rov_oc::nav::replay::{anees, monte_carlo, replay, truth, NoiseJump, Run, Simulation, Truth};
use rov_oc::nav::sensors::SensorSuite;
use rov_oc::nav::{Ekf, Measurement, NavConfig, NavError, NavModel, Sensor};

const DT: f64 = 0.1;
const RUNS: usize = 50;
const SEED: u64 = 20_240_601;

fn sims() -> [(Simulation, Truth); 2] {
    [Simulation::YawPlane, Simulation::ThreeD].map(|s| (s, truth(s, DT)))
}

fn random_point(rng: &mut ChaCha8Rng) -> (Vector4<f64>, Inputs) {
    let mut u = |a: f64, b: f64| rng.random_range(a..b);
    let x = Vector4::new(u(-50.0, 50.0), u(-50.0, 50.0), u(0.0, 20.0), u(-3.1, 3.1));
    let i = Inputs {
        u: u(-0.5, 1.3),
        v: u(-0.5, 0.5),
        w: u(-0.5, 0.5),
        q: u(-0.3, 0.3),
        r: u(-0.35, 0.35),
        phi: u(-0.6, 0.6),
        theta: u(-0.6, 0.6),
    };
    (x, i)
}

#[test]
fn state_and_input_jacobians_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for _ in 0..200 {
        let (x, i) = random_point(&mut rng);
        let dt = 0.1;
        let f = model::state_jacobian(&x, &i, dt);
        let g = model::input_jacobian(&x, &i, dt);
        for j in 0..4 {
            let mut xp = x;
            let mut xm = x;
            xp[j] += h;
            xm[j] -= h;
            // Heading wraps: difference through the raw Euler step, not the wrapped one.
            let col = (x + model::rates(&xp, &i) * dt - (x + model::rates(&xm, &i) * dt)
                + (xp - xm))
                / (2.0 * h);
            worst = worst.max((col - f.column(j)).abs().max());
        }
        let a = i.as_array();
        for j in 0..N_INPUTS {
            let (mut ap, mut am) = (a, a);
            ap[j] += h;
            am[j] -= h;
            let col = (model::rates(&x, &Inputs::from_array(ap))
                - model::rates(&x, &Inputs::from_array(am)))
                * dt
                / (2.0 * h);
            worst = worst.max((col - g.column(j)).abs().max());
        }
    }
    assert!(worst < 1e-6, "worst Jacobian entry error {worst:e}");
}

#[test]
fn measurement_jacobians_match_central_differences() {
    let mut rng = ChaCha8Rng::seed_from_u64(SEED + 1);
    let h = 1e-6;
    for _ in 0..50 {
        let (x, _) = random_point(&mut rng);
        for s in Sensor::ALL {
            let hm = measurement_jacobian(s);
            for j in 0..4 {
                let (mut xp, mut xm) = (x, x);
                xp[j] += h;
                xm[j] -= h;
                let col = (measure(s, &xp) - measure(s, &xm)) / (2.0 * h);
                let err = (col - hm.column(j)).abs().max();
                assert!(err < 1e-6, "{s:?} column {j}: {err:e}");
            }
        }
    }
}

#[test]
fn discrete_model_is_eq_6_5_with_dt_and_full_model_reduces_to_eq_6_1() {
    let x: Vector4<f64> = Vector4::new(1.0, 2.0, 3.0, 0.7);
    let i = Inputs {
        u: 0.8,
        w: 0.2,
        r: 0.1,
        theta: 0.15,
        ..Inputs::default()
    };
    let dt = 0.1;
    let (sp, cp) = x[3].sin_cos();
    let (st, ct) = i.theta.sin_cos();
    // Eq 6.5 as printed, with dt multiplying every increment.
    let printed = Vector4::new(
        x[0] + dt * (i.u * cp * ct + i.w * cp * st),
        x[1] + dt * (i.u * sp * ct + i.w * sp * st),
        x[2] + dt * (-i.u * st + i.w * ct),
        x[3] + dt * i.r / ct,
    );
    assert!((model::predict(&x, &i, dt) - printed).abs().max() < 1e-15);
    // Sway, roll and pitch rate are what the full model adds; Eq 6.1 drops them.
    let full = Inputs {
        v: -0.18,
        phi: 0.2,
        q: 0.03,
        ..i
    };
    assert!((model::predict(&x, &full.eq61(), dt) - printed).abs().max() < 1e-15);
    assert!((model::predict(&x, &full, dt) - printed).abs().max() > 1e-3);
}

#[test]
fn quantiles_match_tabulated_values() {
    // Standard normal quantiles (Abramowitz & Stegun Table 26.5).
    for (p, z) in [
        (0.5, 0.0),
        (0.975, 1.959964),
        (0.95, 1.644854),
        (0.001, -3.090232),
    ] {
        assert!((normal_quantile(p) - z).abs() < 1e-6, "z({p})");
    }
    // Chi-square quantiles (NIST/SEMATECH e-Handbook, Sec 1.3.6.7.4), Wilson-Hilferty.
    let table = [
        (0.025, 200.0, 162.728, 0.001),
        (0.975, 200.0, 241.058, 0.001),
        (0.05, 10.0, 3.940, 0.01),
        (0.95, 10.0, 18.307, 0.001),
        // Wilson-Hilferty is weakest in the lower tail at few dof (measured 7.2% low here).
        (0.025, 4.0, 0.484, 0.10),
        (0.975, 4.0, 11.143, 0.005),
        (0.95, 1.0, 3.841, 0.03), // measured 2.5% low
    ];
    for (p, k, want, rel) in table {
        let got = chi2_quantile(p, k);
        assert!(
            (got - want).abs() <= rel * want,
            "chi2_{p}({k}) = {got}, table {want}, tolerance {rel}"
        );
    }
    let (lo, hi) = anees_band(50, 4, 0.95);
    assert!(
        (lo - 3.2546).abs() < 0.005 && (hi - 4.8212).abs() < 0.005,
        "{lo} {hi}"
    );
}

/// Steady-state standard deviation of component `i`: median over the second half of the run.
fn steady_std(run: &Run, i: usize) -> f64 {
    let mut s: Vec<f64> = run.std[run.std.len() / 2..].iter().map(|v| v[i]).collect();
    s.sort_by(f64::total_cmp);
    s[s.len() / 2]
}

/// Per component: (settling time to 3x steady sigma held 10 s, fraction of ticks after it
/// inside the filter's own 3-sigma bound).
fn convergence(run: &Run) -> [(f64, f64); 4] {
    std::array::from_fn(|i| {
        let ss = steady_std(run, i);
        let ts = settling_time(&run.t, |k| run.error[k][i], |_| ss, 3.0, 10.0).unwrap_or(f64::NAN);
        let from = run.t.iter().position(|t| *t >= ts).unwrap_or(run.t.len());
        let inside = (from..run.t.len())
            .filter(|&k| run.error[k][i].abs() <= 3.0 * run.std[k][i])
            .count() as f64
            / (run.t.len() - from).max(1) as f64;
        (ts, inside)
    })
}

#[test]
fn converges_inside_three_sigma_in_both_simulations_from_both_initial_estimates() {
    let cfg = NavConfig::default();
    for (sim, tr) in sims() {
        for x0 in [Vector4::zeros(), Vector4::new(5.0, 5.0, 5.0, 1.0)] {
            let run = replay(&tr, &cfg, x0, SEED, None).unwrap();
            for (i, (ts, inside)) in convergence(&run).iter().enumerate() {
                // Measured (seed SEED): x 5.0 s, y 6.0 s, z 0.1 s, psi 1.1 s in both
                // simulations from both initial estimates.
                assert!(*ts <= 8.0, "{sim:?} x0 {x0:?} state {i}: settling {ts} s");
                assert!(
                    *inside >= 0.99,
                    "{sim:?} x0 {x0:?} state {i}: {inside} inside 3 sigma"
                );
            }
            // The 1 rad heading error is gone after the first compass fixes.
            let k1 = (1.0 / DT) as usize;
            assert!(run.error[k1][3].abs() < 0.1, "{sim:?}: heading at 1 s");
        }
    }
}

fn fraction_inside(a: &[f64], band: (f64, f64)) -> f64 {
    a.iter().filter(|v| **v >= band.0 && **v <= band.1).count() as f64 / a.len() as f64
}

fn time_mean(a: &[f64]) -> f64 {
    a.iter().sum::<f64>() / a.len() as f64
}

#[test]
fn nees_monte_carlo_is_inside_the_95_percent_band() {
    // Full-state NEES (4 dof), 50 runs, initial estimates drawn from P0. The band of the
    // per-tick average NEES is [chi2_0.025(200), chi2_0.975(200)] / 50 = [3.25, 4.82]. Checked
    // after 5 s: the time mean of the ANEES lies in it, and so do at least 80% of the ticks
    // (95% for an ideal filter; measured 88.7% in simulation 1, 84.7% in simulation 2).
    let band = anees_band(RUNS, 4, 0.95);
    for (sim, tr) in sims() {
        let a = anees(&monte_carlo(&tr, &NavConfig::default(), RUNS, SEED, None).unwrap());
        let (m, f) = (time_mean(&a[50..]), fraction_inside(&a[50..], band));
        assert!(
            m >= band.0 && m <= band.1,
            "{sim:?}: time-mean ANEES {m:.3}"
        );
        assert!(f >= 0.80, "{sim:?}: {f:.3} of ticks inside {band:?}");
    }
}

#[test]
fn eq_6_1_as_printed_is_inconsistent_on_this_plant() {
    // Neglecting the measured side-slip (Eq 6.1) fails the same NEES test: the check can fail.
    let band = anees_band(RUNS, 4, 0.95);
    let cfg = NavConfig {
        model: NavModel::Eq61,
        ..NavConfig::default()
    };
    let tr = truth(Simulation::YawPlane, DT);
    let a = anees(&monte_carlo(&tr, &cfg, RUNS, SEED, None).unwrap());
    let f = fraction_inside(&a[50..], band);
    assert!(f < 0.5, "Eq 6.1 model: {f:.3} inside");
}

/// Position RMSE (3D error norm, over runs and ticks in `[from, to)`).
fn position_rmse(runs: &[Run], from: usize, to: usize) -> f64 {
    rms(runs.iter().flat_map(|r| {
        r.error[from..to]
            .iter()
            .map(|e| e.fixed_rows::<3>(0).norm())
    }))
}

#[test]
fn adaptive_filter_survives_the_tenfold_noise_jump() {
    let band = anees_band(RUNS, 4, 0.95);
    for (sim, tr) in sims() {
        let jump = Some(NoiseJump {
            at: sim.jump_time(),
            scale: 10.0,
        });
        let kj = (sim.jump_time() / DT).round() as usize;
        let n = tr.t.len();
        let plain = monte_carlo(&tr, &NavConfig::default(), RUNS, SEED, jump).unwrap();
        let adaptive =
            monte_carlo(&tr, &NavConfig::default().adaptive(), RUNS, SEED, jump).unwrap();
        let (rp, ra) = (
            position_rmse(&plain, kj, n),
            position_rmse(&adaptive, kj, n),
        );
        assert!(
            ra < 0.6 * rp,
            "{sim:?}: RMSE after jump adaptive {ra:.3} vs EKF {rp:.3}"
        );
        // After a transient of 20 s the adaptive ANEES is back in its band: time mean inside,
        // and >= 60% of the remaining ticks (measured 80.8% and 65.9%); the plain EKF's is not.
        let a = anees(&adaptive);
        let p = anees(&plain);
        let k_back = kj + (20.0 / DT) as usize;
        let (ma, fa) = (time_mean(&a[k_back..]), fraction_inside(&a[k_back..], band));
        let fp = fraction_inside(&p[k_back..], band);
        assert!(
            ma >= band.0 && ma <= band.1,
            "{sim:?}: adaptive time-mean ANEES {ma:.3}"
        );
        assert!(
            fa >= 0.60,
            "{sim:?}: adaptive {fa:.3} inside after transient"
        );
        assert!(fp < 0.1, "{sim:?}: plain EKF {fp:.3} inside after the jump");
    }
}

#[test]
fn adaptive_r_follows_the_jump_and_never_goes_below_nominal() {
    let (sim, tr) = (Simulation::YawPlane, truth(Simulation::YawPlane, DT));
    let cfg = NavConfig::default().adaptive();
    let mut ekf = Ekf::new(&cfg, tr.state(0)).unwrap();
    let mut sensors = SensorSuite::new(&cfg, SEED).unwrap();
    let r0 = ekf.nominal_measurement_covariance(Sensor::Position)[(0, 0)];
    let mut min_ratio = f64::INFINITY;
    for k in 0..tr.t.len() {
        if k > 0 {
            let i = sensors.inputs(&tr.eta[k - 1], &tr.nu[k - 1]);
            ekf.predict(&i, DT).unwrap();
        }
        if tr.t[k] >= sim.jump_time() {
            sensors.set_measurement_noise_scale(10.0);
        }
        for m in sensors.measurements(tr.t[k], &tr.eta[k]).iter().flatten() {
            ekf.update(m).unwrap();
        }
        let r = ekf.measurement_covariance(Sensor::Position);
        min_ratio = min_ratio.min(r.symmetric_eigenvalues().min() / r0);
        assert!(ekf.covariance().iter().all(|v| v.is_finite()));
        assert_eq!(*ekf.covariance(), ekf.covariance().transpose());
    }
    assert!(min_ratio >= 1.0 - 1e-9, "R fell below R0: {min_ratio}");
    // At the end (60 s after the jump) R is near the true 100 R0 (window of 10 fixes).
    let r = ekf.measurement_covariance(Sensor::Position);
    let ratio = 0.5 * r.trace() / r0;
    assert!((30.0..300.0).contains(&ratio), "R / R0 = {ratio}");
    let h = ekf.measurement_covariance(Sensor::Heading)[(0, 0)]
        / ekf.nominal_measurement_covariance(Sensor::Heading)[(0, 0)];
    assert!((50.0..200.0).contains(&h), "heading R / R0 = {h}");
}

#[test]
fn sensors_sample_at_their_rates() {
    let cfg = NavConfig::default();
    let mut s = SensorSuite::new(&cfg, 1).unwrap();
    let mut count = [0usize; 3];
    let eta = Vector6::zeros();
    for k in 0..=100 {
        for (i, m) in s.measurements(k as f64 * DT, &eta).iter().enumerate() {
            count[i] += m.is_some() as usize;
        }
    }
    // 10 s inclusive of both ends: 11 fixes at 1 Hz, 101 at 10 Hz.
    assert_eq!(count, [11, 101, 101]);
}

fn invalid_field(r: Result<(), InputError>) -> String {
    match r {
        Err(e) => e.field.clone().unwrap_or_else(|| panic!("no field in {e}")),
        Ok(()) => panic!("expected an invalid-field error"),
    }
}

#[test]
fn config_validation_names_the_field() {
    let ok = NavConfig::default();
    ok.validate().unwrap();
    ok.adaptive().validate().unwrap();
    let cases: Vec<(NavConfig, &str)> = vec![
        (
            {
                let mut c = ok;
                c.position.std_m = -1.0;
                c
            },
            "position.std_m",
        ),
        (
            {
                let mut c = ok;
                c.depth.rate_hz = 0.0;
                c
            },
            "depth.rate_hz",
        ),
        (
            {
                let mut c = ok;
                c.heading.std_deg = f64::NAN;
                c
            },
            "heading.std_deg",
        ),
        (
            {
                let mut c = ok;
                c.dvl.std_mps = -0.1;
                c
            },
            "dvl.std_mps",
        ),
        (
            {
                let mut c = ok;
                c.imu.rate_std_deg_s = f64::INFINITY;
                c
            },
            "imu.rate_std_deg_s",
        ),
        (
            {
                let mut c = ok;
                c.process.heading_deg_per_sqrt_s = f64::NAN;
                c
            },
            "process.heading_deg_per_sqrt_s",
        ),
        (
            {
                let mut c = ok.adaptive();
                c.adaptive.window_s = 1.0; // one position fix at 1 Hz
                c
            },
            "adaptive.window_s",
        ),
        (
            {
                let mut c = ok;
                c.adaptive.floor = 0.0;
                c
            },
            "adaptive.floor",
        ),
    ];
    for (c, field) in cases {
        assert_eq!(invalid_field(c.validate()), field);
        // The filter and the sensors refuse it too.
        assert!(Ekf::new(&c, Vector4::zeros()).is_err());
        assert!(SensorSuite::new(&c, 0).is_err());
    }
}

#[test]
fn config_parses_a_partial_nav_table_and_rejects_unknown_fields() {
    let c = NavConfig::from_toml_str(
        "model = \"eq61\"\nposition = { std_m = 3.0, rate_hz = 0.5 }\n[adaptive]\nenabled = true\nwindow_s = 20.0\n",
    )
    .unwrap();
    assert_eq!(c.model, NavModel::Eq61);
    assert_eq!(c.position.std_m, 3.0);
    assert_eq!(c.depth, NavConfig::default().depth);
    assert!(c.adaptive.enabled && c.adaptive.window_s == 20.0);
    let e = NavConfig::from_toml_str("[depth]\nstd_m = 0.1\nrate_hz = -2.0\n").unwrap_err();
    assert_eq!(e.field.as_deref(), Some("depth.rate_hz"), "{e}");
    let e = NavConfig::from_toml_str("gps_std = 1.0\n").unwrap_err();
    assert!(e.to_string().contains("gps_std"), "{e}");
    // Round trip.
    let text = toml::to_string(&NavConfig::default()).unwrap();
    assert_eq!(
        NavConfig::from_toml_str(&text).unwrap(),
        NavConfig::default()
    );
}

#[test]
fn filter_rejects_bad_inputs_and_leaves_its_state_unchanged() {
    let cfg = NavConfig::default();
    let mut ekf = Ekf::new(&cfg, Vector4::new(1.0, 2.0, 3.0, 0.5)).unwrap();
    let (x, p) = (*ekf.estimate(), *ekf.covariance());
    assert!(matches!(
        ekf.predict(&Inputs::default(), 0.0),
        Err(NavError::TimeStep { .. })
    ));
    let nan = Inputs {
        u: f64::NAN,
        ..Inputs::default()
    };
    assert!(ekf.predict(&nan, 0.1).is_err());
    assert!(ekf.update(&Measurement::Depth { z: f64::NAN }).is_err());
    assert_eq!((*ekf.estimate(), *ekf.covariance()), (x, p));
    assert!(Ekf::with_covariance(&cfg, x, -Matrix4::identity()).is_err());
    // Heading innovations wrap: a fix at -179 deg for an estimate at 179 deg moves the
    // estimate across +-180, not through 0.
    let mut e = Ekf::new(&cfg, Vector4::new(0.0, 0.0, 0.0, 179f64.to_radians())).unwrap();
    e.update(&Measurement::Heading {
        psi: (-179f64).to_radians(),
    })
    .unwrap();
    assert!(
        e.estimate()[3].abs() > 178f64.to_radians(),
        "{}",
        e.estimate()[3]
    );
}

/// Figures for docs/navigation.md:
/// `cargo test --release --test ekf -- --ignored --nocapture report_figures`.
#[test]
#[ignore]
fn report_figures() {
    let band = anees_band(RUNS, 4, 0.95);
    println!(
        "ANEES band (50 runs, 4 dof, 95%): [{:.3}, {:.3}]",
        band.0, band.1
    );
    for (sim, tr) in sims() {
        let vmax = tr.nu.iter().map(|n| n[1].abs()).fold(0.0, f64::max);
        let phimax = tr.eta.iter().map(|e| e[3].abs()).fold(0.0, f64::max);
        let thmax = tr.eta.iter().map(|e| e[4].abs()).fold(0.0, f64::max);
        let e = tr.eta.last().unwrap();
        println!(
            "\n{sim:?}: |v|max {vmax:.3} m/s, |phi|max {phimax:.3} rad, |theta|max {thmax:.3} rad, end ({:.1}, {:.1}, {:.1}) psi {:.2}",
            e[0], e[1], e[2], e[5]
        );
        for x0 in [Vector4::zeros(), Vector4::new(5.0, 5.0, 5.0, 1.0)] {
            let run = replay(&tr, &NavConfig::default(), x0, SEED, None).unwrap();
            let c = convergence(&run);
            let ss: Vec<f64> = (0..4).map(|i| steady_std(&run, i)).collect();
            println!(
                "  x0 {:?}: settling (s) {:?}, inside 3 sigma after {:?}, steady sigma {:.3?}",
                x0.as_slice(),
                c.map(|v| v.0),
                c.map(|v| (v.1 * 1000.0).round() / 1000.0),
                ss
            );
        }
        for (name, cfg) in [
            ("EKF full", NavConfig::default()),
            (
                "EKF eq61",
                NavConfig {
                    model: NavModel::Eq61,
                    ..NavConfig::default()
                },
            ),
            ("adaptive", NavConfig::default().adaptive()),
        ] {
            let runs = monte_carlo(&tr, &cfg, RUNS, SEED, None).unwrap();
            let a = anees(&runs);
            let mean = a[50..].iter().sum::<f64>() / (a.len() - 50) as f64;
            println!(
                "  nominal {name}: ANEES time-mean {mean:.3}, {:.3} of ticks in band, pos RMSE {:.3} m",
                fraction_inside(&a[50..], band),
                position_rmse(&runs, 50, a.len())
            );
        }
        let jump = Some(NoiseJump {
            at: sim.jump_time(),
            scale: 10.0,
        });
        let kj = (sim.jump_time() / DT).round() as usize;
        for (name, cfg) in [
            ("EKF", NavConfig::default()),
            ("adaptive", NavConfig::default().adaptive()),
        ] {
            let runs = monte_carlo(&tr, &cfg, RUNS, SEED, jump).unwrap();
            let a = anees(&runs);
            let n = a.len();
            let back = (kj..n).find(|&k| {
                a[k..(k + 50).min(n)]
                    .iter()
                    .all(|v| *v >= band.0 && *v <= band.1)
            });
            println!(
                "  jump {name}: pos RMSE before {:.3} m, after {:.3} m; ANEES at +1/5/10/20/40 s: {:.1} {:.1} {:.1} {:.1} {:.1}; first 5 s in band from +{:?} s; in band after +20 s: {:.3}",
                position_rmse(&runs, 50, kj),
                position_rmse(&runs, kj, n),
                a[kj + 10], a[kj + 50], a[kj + 100], a[kj + 200], a[kj + 400],
                back.map(|k| ((tr.t[k] - sim.jump_time()) * 10.0).round() / 10.0),
                fraction_inside(&a[kj + 200..], band)
            );
        }
    }
}
