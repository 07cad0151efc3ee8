//! Work per waypoint, from a thousand to a million of them: each method (LOS, ILOS, ALOS, OC)
//! flies a whole survey through the library's one entry point (`scenario::fly`): setup, aim
//! points, the per-step search and the final approach. The route is a lawnmower of 60 m lines
//! 6 m apart with half-circle turns, sampled every 0.1 m (a track of fixes), so that every size
//! has the same mix of straights and turns and the simulated time grows with the waypoints;
//! the time limit leaves room for twice the cruise time. Throughput is the number of waypoints:
//! a flat "elem/s" from 10^3 to 10^6 is work linear in the waypoints (docs/decisions.md, D68).
//!
//! Group `waypoints` ends with the final speed only; group `final_heading` asks for `psi_f`
//! too, for which WPG-OC solves its final leg as an OCP (D51) and path following plans its final
//! approach (D42): work that does not depend on the route's length, shown at 10^3 and 10^5.
//!
//! Time is the thread's CPU time (`CLOCK_THREAD_CPUTIME_ID`), not the wall clock, so that the
//! figures hold on a loaded machine. `cargo bench --bench waypoints` (a 10^6 flight takes seconds;
//! criterion's filter picks sizes, e.g. `-- 'waypoints/oc'`).

use criterion::measurement::{Measurement, ValueFormatter};
use criterion::{
    criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput,
};
use rov_oc::db::embedded::default_database;
use rov_oc::guidance::method::Method;
use rov_oc::guidance::WaypointOutcome;
use rov_oc::scenario::{fly, FlySettings, Scenario};
use rov_oc::vehicle::VehicleParams;
use std::cell::OnceCell;
use std::fmt::Write;
use std::hint::black_box;
use std::time::Duration;

/// Spacing of the waypoints along the track (m).
const SPACING: f64 = 0.1;
/// Length of a survey line (m).
const LINE: f64 = 60.0;
/// Distance between survey lines, the diameter of a turn (m).
const GAP: f64 = 6.0;
/// Cruise speed (m/s).
const CRUISE: f64 = 0.7;

/// The point at arc length `s` of the lawnmower (module docs), starting north along x.
fn track(s: f64) -> [f64; 2] {
    let r = 0.5 * GAP;
    let period = LINE + std::f64::consts::PI * r;
    let (line, u) = ((s / period).floor(), s % period);
    let (y0, dir) = (line * GAP, if line as i64 % 2 == 0 { 1.0 } else { -1.0 });
    let x_start = if dir > 0.0 { 0.0 } else { LINE };
    if u <= LINE {
        return [x_start + dir * u, y0];
    }
    // The half circle from the end of the line to the start of the next one.
    let a = (u - LINE) / r;
    let cx = x_start + dir * LINE;
    [cx + dir * r * a.sin(), y0 + r - r * a.cos()]
}

/// The survey of `n` waypoints as a scenario file, with the final heading `psi_f` if given.
fn scenario(n: usize, psi_f: Option<f64>) -> Scenario {
    let mut wps = String::with_capacity(24 * n);
    for k in 1..=n {
        let p = track(k as f64 * SPACING);
        let sep = if k == 1 { "" } else { ", " };
        write!(wps, "{sep}[{:.3}, {:.3}]", p[0], p[1]).unwrap();
    }
    let t_max = (2.0 * n as f64 * SPACING / CRUISE + 300.0).round();
    let psi = psi_f.map_or(String::new(), |p| format!("psi_deg = {p}\n"));
    let text = format!(
        "name = \"survey\"\n[initial]\nposition = [0.0, 0.0, 5.0]\nheading_deg = 0.0\n\
         [route]\nacceptance_radius = 1.0\ncruise_speed = {CRUISE}\nwaypoints = [{wps}]\n\
         [final]\nu = {CRUISE}\n{psi}\
         [sim]\nt_max = {t_max}\ndt = 0.05\nrecord_dt = {}\n",
        (t_max / 1e5).max(0.1)
    );
    Scenario::from_toml_str(&text, "survey.toml").expect("the survey is a valid scenario")
}

/// How the method flew the survey of `n` waypoints, once before it is timed.
fn say(m: Method, n: usize, s: &Scenario, how: &FlySettings) {
    let f = fly(s, how).expect("the survey flies");
    let missed = f
        .result
        .outcomes
        .iter()
        .filter(|o| !matches!(o, WaypointOutcome::Reached { .. }))
        .count();
    eprintln!(
        "{m} {n}: {:?} at {:.0} s, {missed} waypoints not reached",
        f.result.stop, f.result.final_state.t
    );
}

fn group(c: &mut Criterion<ThreadTime>, name: &str, sizes: &[usize], psi_f: Option<f64>) {
    let v = VehicleParams::dst_r100_4();
    let db = default_database().expect("the embedded database");
    let mut g = c.benchmark_group(name);
    g.sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_millis(1))
        .measurement_time(Duration::from_secs(1));
    for &n in sizes {
        // Built on first use, so that a filtered run builds only the sizes it flies.
        let s = OnceCell::new();
        g.throughput(Throughput::Elements(n as u64));
        for m in Method::ALL {
            let how = FlySettings::new(m, &v).with_db(db);
            let mut said = false;
            g.bench_function(BenchmarkId::new(m.to_string(), n), |b| {
                let s = s.get_or_init(|| scenario(n, psi_f));
                if !std::mem::replace(&mut said, true) {
                    say(m, n, s, &how);
                }
                b.iter(|| black_box(fly(s, &how).map(|f| f.result.final_state.t)))
            });
        }
    }
    g.finish();
}

fn bench(c: &mut Criterion<ThreadTime>) {
    group(c, "waypoints", &[1_000, 10_000, 100_000, 1_000_000], None);
    group(c, "final_heading", &[1_000, 100_000], Some(0.0));
}

/// The calling thread's CPU time, in nanoseconds.
struct ThreadTime;

fn thread_ns() -> u64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid timespec to write; the clock exists on every Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut t) };
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}

impl Measurement for ThreadTime {
    type Intermediate = u64;
    type Value = u64;
    fn start(&self) -> u64 {
        thread_ns()
    }
    fn end(&self, i: u64) -> u64 {
        thread_ns() - i
    }
    fn add(&self, a: &u64, b: &u64) -> u64 {
        a + b
    }
    fn zero(&self) -> u64 {
        0
    }
    fn to_f64(&self, v: &u64) -> f64 {
        *v as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        &CpuFormatter
    }
}

/// CPU time in s, ms or us; throughput in waypoints per CPU second.
struct CpuFormatter;

impl ValueFormatter for CpuFormatter {
    fn scale_values(&self, ns: f64, values: &mut [f64]) -> &'static str {
        let (f, unit) = match ns {
            x if x >= 1e9 => (1e-9, "s (cpu)"),
            x if x >= 1e6 => (1e-6, "ms (cpu)"),
            _ => (1e-3, "us (cpu)"),
        };
        values.iter_mut().for_each(|v| *v *= f);
        unit
    }
    fn scale_throughputs(&self, _: f64, t: &Throughput, values: &mut [f64]) -> &'static str {
        let n = match t {
            Throughput::Elements(n) | Throughput::Bytes(n) | Throughput::BytesDecimal(n) => *n,
            _ => 1,
        } as f64;
        values.iter_mut().for_each(|v| *v = n * 1e9 / *v);
        "elem/s (cpu)"
    }
    fn scale_for_machines(&self, _: &mut [f64]) -> &'static str {
        "ns"
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().with_measurement(ThreadTime);
    targets = bench
}
criterion_main!(benches);
