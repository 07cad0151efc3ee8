//! The examples of examples/ run as part of the tests (each asserts what it shows).

#[path = "../examples/fly_scenario.rs"]
mod fly_scenario;
#[path = "../examples/lookup_entry.rs"]
mod lookup_entry;
#[path = "../examples/solve_ocp.rs"]
mod solve_ocp;
#[path = "../examples/tiny_database.rs"]
mod tiny_database;

#[test]
fn fly_scenario_runs() {
    fly_scenario::main().unwrap();
}

#[test]
fn lookup_entry_runs() {
    lookup_entry::main().unwrap();
}

#[test]
fn solve_ocp_runs() {
    solve_ocp::main().unwrap();
}

#[test]
fn tiny_database_runs() {
    tiny_database::main().unwrap();
}
