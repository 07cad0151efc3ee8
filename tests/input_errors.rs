//! A corpus of malformed inputs, one or more per input format (scenario and its `[[obstacle]]`,
//! `[sonar]`, `[avoidance]`, `[nav]` and `[nav_sim]` tables, grid, vehicle parameters, build
//! settings): every one is refused with the one error type, [`InputError`], naming the file
//! and the field (and the line, for parse errors), and renders as `file[:line:col]: field
//! `f`: reason`. Values checked in memory name the field and no file.

use rov_oc::db::build::BuildConfig;
use rov_oc::db::grid::Grid;
use rov_oc::input::{InputError, InputErrorKind, Validate};
use rov_oc::scenario::Scenario;
use rov_oc::vehicle::VehicleParams;
use rov_oc::world::sonar::SonarConfig;

const FILE: &str = "bad.toml";
const ROUTE: &str = "[route]\nwaypoints = [[50.0, 0.0]]\n";

/// One malformed input: the loader, its text, the field the error must name, and the line
/// for parse errors (`None` for values that parse but are invalid).
struct Case {
    what: &'static str,
    load: fn(&str) -> Result<(), InputError>,
    text: String,
    field: &'static str,
    line: Option<usize>,
}

fn scenario(text: &str) -> Result<(), InputError> {
    Scenario::from_toml_str(text, FILE).map(drop)
}

fn grid(text: &str) -> Result<(), InputError> {
    Grid::from_toml_str(text, FILE).map(drop)
}

fn params(text: &str) -> Result<(), InputError> {
    VehicleParams::from_toml_str(text, FILE).map(drop)
}

fn settings(text: &str) -> Result<(), InputError> {
    BuildConfig::thesis()
        .with_settings_toml(text, FILE)
        .map(drop)
}

/// The preset's parameter file with `key = value` replacing the first line of that key.
fn params_with(key: &str, value: &str) -> String {
    let text = VehicleParams::dst_r100_4().to_toml();
    let prefix = format!("{key} = ");
    let line = text
        .lines()
        .find(|l| l.starts_with(&prefix))
        .unwrap_or_else(|| panic!("no line for {key}"));
    text.replacen(line, &format!("{prefix}{value}"), 1)
}

fn case(
    what: &'static str,
    load: fn(&str) -> Result<(), InputError>,
    text: impl Into<String>,
    field: &'static str,
    line: Option<usize>,
) -> Case {
    Case {
        what,
        load,
        text: text.into(),
        field,
        line,
    }
}

fn corpus() -> Vec<Case> {
    let s = |extra: &str| format!("{ROUTE}{extra}");
    let grid_ok = "distances_m = [3.0]\nheadings_deg = [10.0]\ninitial_speeds_mps = [0.65]\n";
    vec![
        case("scenario syntax", scenario, "[route\n", "route", Some(1)),
        case("scenario type", scenario, s("acceptance_radius = \"x\"\n"), "route.acceptance_radius", Some(3)),
        case("scenario unknown", scenario, s("[sim]\nfoo = 1\n"), "sim.foo", Some(4)),
        case("scenario missing", scenario, "name = \"x\"\n", "route", Some(1)),
        case("scenario value", scenario, s("cruise_speed = 3.0\n"), "route.cruise_speed", None),
        case("scenario waypoint", scenario, "[route]\nwaypoints = [[1.0, 0.0, -1.0]]\n", "route.waypoints[0][2]", None),
        case("scenario final", scenario, s("[final]\nw = 0.1\n"), "final.w", None),
        case("obstacle", scenario, s("[[obstacle]]\ncenter = [10.0, 0.0]\nradius = -1.0\n"), "obstacle[0].radius", None),
        case("obstacle covers", scenario, s("[[obstacle]]\ncenter = [50.0, 0.0]\nradius = 2.0\n"), "obstacle[0]", None),
        case("sonar", scenario, s("[sonar]\nrange_m = 0.0\n"), "sonar.range_m", None),
        case("avoidance", scenario, s("[avoidance]\nstep_deg = -5.0\n"), "avoidance.step_deg", None),
        case("nav", scenario, s("[nav]\nposition = { std_m = -1.0, rate_hz = 1.0 }\n"), "nav.position.std_m", None),
        case("nav unknown", scenario, s("[nav]\ngps = 1.0\n"), "nav.gps", Some(4)),
        case("nav_sim", scenario, s("[nav_sim]\nfilter_rate_hz = 0.0\n"), "nav_sim.filter_rate_hz", None),
        case("grid missing", grid, grid_ok, "final_speeds_mps", Some(1)),
        case("grid value", grid, format!("{grid_ok}final_speeds_mps = [2.0]\n"), "final_speeds_mps[0]", None),
        case("grid order", grid, "distances_m = [3.0, 20.0]\nheadings_deg = [10.0]\ninitial_speeds_mps = [0.65]\nfinal_speeds_mps = [0.65]\n", "distances_m[1]", None),
        case("params value", params, params_with("mass", "-15.5"), "mass", None),
        case("params matrix", params, params_with("diagonal", "[20.0, -15.8, -43.2, -0.56, -0.25, -0.56]"), "added_mass", None),
        case("params unknown", params, format!("surprise = 1\n{}", VehicleParams::dst_r100_4().to_toml()), "surprise", Some(1)),
        case("settings unknown", settings, "[ga]\nmax_generatons = 5\n", "ga.max_generatons", None),
        case("settings value", settings, "[ocp]\ndt = -1.0\n", "ocp.dt", None),
        case("settings optimizer", settings, "[ga]\npopulation_size = 1\n", "ga.population_size", None),
        case("settings retry", settings, "[retry]\nattempts = 0\n", "retry.attempts", None),
    ]
}

#[test]
fn every_malformed_input_names_its_file_and_field() {
    for c in corpus() {
        let e = (c.load)(&c.text).expect_err(c.what);
        let kind = if c.line.is_some() {
            InputErrorKind::Parse
        } else {
            InputErrorKind::Invalid
        };
        assert_eq!(e.kind, kind, "{}: {e}", c.what);
        assert_eq!(e.file.as_deref(), Some(FILE), "{}: {e}", c.what);
        assert_eq!(e.field.as_deref(), Some(c.field), "{}: {e}", c.what);
        if c.line.is_some() {
            assert_eq!(e.line, c.line, "{}: {e}", c.what);
        }
        let text = e.to_string();
        let at = match e.line {
            Some(l) => format!("{FILE}:{l}:"),
            None => format!("{FILE}: field `{}`: ", c.field),
        };
        assert!(text.starts_with(&at), "{}: {text}", c.what);
        assert!(!e.reason.is_empty(), "{}", c.what);
    }
}

#[test]
fn values_checked_in_memory_name_the_field_and_no_file() {
    let mut p = VehicleParams::dst_r100_4();
    p.thrusters = p.thrusters.with_units(|u| u.forward_max = 0.0);
    let e = p.validate().unwrap_err();
    assert_eq!(
        (e.file.as_deref(), e.field.as_deref()),
        (None, Some("thrusters.unit[0].forward_max"))
    );
    assert_eq!(
        e.to_string(),
        "field `thrusters.unit[0].forward_max`: must be positive"
    );
    let sonar = SonarConfig {
        beam_deg: 400.0,
        ..SonarConfig::default()
    };
    let e = sonar.validate().unwrap_err();
    assert_eq!((e.file, e.field.as_deref()), (None, Some("beam_deg")));
    let mut g = Grid::thesis();
    g.headings_deg.push(0.0);
    assert_eq!(
        g.validate().unwrap_err().field.as_deref(),
        Some("headings_deg[5]")
    );
}

#[test]
fn a_file_that_cannot_be_read_is_named() {
    let e = Grid::from_toml_file(std::path::Path::new("/nonexistent/grid.toml")).unwrap_err();
    assert_eq!(e.kind, InputErrorKind::Unreadable);
    assert_eq!(e.field, None);
    assert!(
        e.to_string()
            .starts_with("/nonexistent/grid.toml: cannot read file"),
        "{e}"
    );
}
