//! Build a tiny database (two cases, the default settings) in parallel, write it, read it back
//! and look up an entry.
//!
//!     cargo run --release --example tiny_database

use rov_oc::db::build::{build, BuildConfig};
use rov_oc::db::format::Database;
use rov_oc::db::grid::Grid;
use rov_oc::db::lookup::Lookup;

/// Two 3 m cases; `Err` on any failure.
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut cfg = BuildConfig::thesis();
    cfg.grid = Grid::from_toml_str(
        "distances_m = [3.0]\nheadings_deg = [10.0, 5.0]\n\
         initial_speeds_mps = [0.65]\nfinal_speeds_mps = [0.65]\n",
        "tiny-grid.toml",
    )?;
    let db = build(&cfg, false, |entry, took| {
        println!("case {} solved in {:.2} s", entry.index, took.as_secs_f64());
    })?;
    let dir = std::env::temp_dir().join(format!("rov-oc-example-{}", std::process::id()));
    std::fs::create_dir_all(&dir)?;
    let path = dir.join("tiny.rovdb");
    db.write(&path)?;
    let back = Database::read(&path)?;
    std::fs::remove_dir_all(&dir)?;
    assert_eq!(back, db, "the file reads back as written");
    let lookup = Lookup::for_vehicle(&back, &cfg.vehicle)?;
    println!(
        "{} entries, {} good; entry 0 is {}",
        back.entries.len(),
        back.good_count(),
        lookup.key_text(0)
    );
    Ok(())
}
