//! Fly a shipped scenario with line-of-sight guidance on the DST-R-100-4 and print its summary.
//!
//!     cargo run --example fly_scenario

use rov_oc::report::MissionSummary;
use rov_oc::scenario::{run_scenario, Scenario};
use rov_oc::vehicle::VehicleParams;
use std::path::Path;

/// Fly Fig 5.4's yaw-plane mission; `Err` on any failure.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/fig5_4_yaw_final_values.toml");
    let scenario = Scenario::from_file(&path)?;
    // The vehicle of the scenario's [vehicle] table; here none, so the DST-R-100-4.
    let vehicle: VehicleParams = scenario.vehicle_params()?;
    let run = run_scenario(&scenario, &vehicle, &mut scenario.los_guidance())?;
    let summary = MissionSummary::new(&scenario, "los", &run);
    print!("{}", summary.to_text());
    assert_eq!(summary.reached, summary.waypoints, "every waypoint reached");
    Ok(())
}
