//! One Algorithm 2 look-up in the embedded database: which stored optimal manoeuvre to fly from
//! the vehicle's state towards a waypoint, and where it ends in the world.
//!
//!     cargo run --example lookup_entry

use rov_oc::db::lookup::{Lookup, Query, Selection};
use rov_oc::vehicle::VehicleParams;

/// Look up the entry towards a waypoint 60 m away, 50 deg to starboard; `Err` on any failure.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let db = rov_oc::db::embedded::default_database()?;
    // Refuses a database built for another vehicle.
    let lookup = Lookup::for_vehicle(db, &VehicleParams::dst_r100_4())?;
    let bearing = 50f64.to_radians();
    let q = Query {
        x: 0.0,
        y: 0.0,
        psi: 0.0,
        u: 0.6,
        waypoint: [60.0 * bearing.cos(), 60.0 * bearing.sin()],
        final_speed: 0.65,
        kappa: 2.2,
        rho: 3.0,
    };
    let Selection::Entry(e) = lookup.select(&q)? else {
        return Err("expected an entry".into());
    };
    let entry = db.entry(e.index).ok_or("entry not stored")?;
    let end = entry.solution.terminal;
    let [x, y] = e.frame.position(end.x, end.y);
    println!(
        "entry {} ({:.1} J over {:.1} s) ends at x {x:.2} m, y {y:.2} m, heading {:.1} deg",
        lookup.key_text(e.index),
        entry.solution.energy,
        entry.solution.t_f,
        e.frame.heading(end.psi).to_degrees()
    );
    Ok(())
}
