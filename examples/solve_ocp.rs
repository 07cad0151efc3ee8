//! Solve one energy-optimal control problem (Eq 5.11-5.14): the GA, then the SCP stage on
//! clarabel, and print the end state and the energy.
//!
//!     cargo run --release --example solve_ocp

use rov_oc::control::AutopilotGains;
use rov_oc::ocp::problem::{Endpoint, OcpSettings, Problem, Space};
use rov_oc::ocp::scp::ScpSettings;
use rov_oc::ocp::solve::{default_ga_settings, solve, Outcome};
use rov_oc::vehicle::VehicleParams;

/// From rest at the origin to 8 m north, 2 m east at 0.3 m/s heading 20 deg; `Err` on failure.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let from = Endpoint::default();
    let to = Endpoint {
        x: 8.0,
        y: 2.0,
        u: 0.3,
        psi: 20f64.to_radians(),
        ..Endpoint::default()
    };
    let vehicle = VehicleParams::dst_r100_4();
    let problem = Problem::new(
        from,
        to,
        Space::YawPlane,
        OcpSettings::default(),
        &vehicle,
        AutopilotGains::default(),
    )?;
    let s = solve(&problem, &default_ga_settings(), &ScpSettings::default())?;
    println!(
        "t_f {:.1} s: ends at ({:.3}, {:.3}) m, {:.2} deg, {:.3} m/s; energy {:.1} J (GA {:.1} J)",
        s.t_f,
        s.terminal.x,
        s.terminal.y,
        s.terminal.psi.to_degrees(),
        s.terminal.u,
        s.energy,
        s.ga.energy
    );
    assert_eq!(s.outcome, Outcome::Reached);
    assert!(
        s.energy <= s.ga.energy,
        "the SCP stage never ends above the GA"
    );
    Ok(())
}
