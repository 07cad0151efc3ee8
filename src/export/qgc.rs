//! An [`ArduSubMission`] as QGroundControl saves it: a `.plan` file ([`plan_json`], JSON, keys in
//! QGroundControl's order, 4-space indent) or `QGC WPL 110` text ([`wpl`], tab-separated, the
//! home position as item 0). Each point is a `NAV_WAYPOINT` in the relative-altitude frame,
//! preceded by its leg's `DO_CHANGE_SPEED` (param 1 = 1, ground speed; param 2 the speed;
//! param 3 = -1, throttle unchanged: QGroundControl's values, which ArduSub accepts,
//! docs/ardusub.md). The writers and `rov_oc::import` share [`crate::import::mavlink`].

use super::ArduSubMission;
use crate::import::mavlink::{
    yaw_param, AUTOPILOT_ARDUPILOTMEGA, DO_CHANGE_SPEED, FRAME_GLOBAL, FRAME_GLOBAL_RELATIVE_ALT,
    FRAME_MISSION, NAV_WAYPOINT, SPEED_TYPE_GROUND, THROTTLE_UNCHANGED, TYPE_SUBMARINE,
};
use serde_json::{json, Value};

/// A mission item to write.
struct Item {
    command: u32,
    frame: u32,
    /// Params 1-7; `None` is QGroundControl's `null` (NaN), written 0 in WPL text.
    params: [Option<f64>; 7],
}

/// `-depth`, with no negative zero.
fn altitude(depth: f64) -> f64 {
    -depth + 0.0
}

/// The items of `m`, in order (module docs).
fn items(m: &ArduSubMission) -> Vec<Item> {
    let mut out = Vec::new();
    for p in &m.points {
        if let Some(u) = p.speed_mps {
            out.push(Item {
                command: DO_CHANGE_SPEED,
                frame: FRAME_MISSION,
                params: [
                    Some(SPEED_TYPE_GROUND),
                    Some(u),
                    Some(THROTTLE_UNCHANGED),
                    Some(0.0),
                    Some(0.0),
                    Some(0.0),
                    Some(0.0),
                ],
            });
        }
        out.push(Item {
            command: NAV_WAYPOINT,
            frame: FRAME_GLOBAL_RELATIVE_ALT,
            params: [
                Some(0.0),
                Some(m.acceptance_radius_m),
                Some(0.0),
                p.heading_deg.map(yaw_param),
                Some(p.lat_deg),
                Some(p.lon_deg),
                Some(altitude(p.ned_m[2])),
            ],
        });
    }
    out
}

/// `m` as a QGroundControl `.plan` file (JSON).
pub fn plan_json(m: &ArduSubMission) -> String {
    let items: Vec<Value> = items(m)
        .iter()
        .enumerate()
        .map(|(k, it)| plan_item(it, k + 1))
        .collect();
    let v = json!({
        "fileType": "Plan",
        "geoFence": {"circles": [], "polygons": [], "version": 2},
        "groundStation": "rov-oc",
        "mission": {
            "cruiseSpeed": m.cruise_speed_mps,
            "firmwareType": AUTOPILOT_ARDUPILOTMEGA,
            "globalPlanAltitudeMode": 1,
            "hoverSpeed": m.cruise_speed_mps,
            "items": items,
            "plannedHomePosition": [m.home.lat_deg, m.home.lon_deg, 0.0],
            "vehicleType": TYPE_SUBMARINE,
            "version": 2
        },
        "rallyPoints": {"points": [], "version": 2},
        "version": 1
    });
    let mut out = Vec::new();
    let fmt = serde_json::ser::PrettyFormatter::with_indent(b"    ");
    let mut ser = serde_json::Serializer::with_formatter(&mut out, fmt);
    serde::Serialize::serialize(&v, &mut ser).expect("a JSON value serializes");
    out.push(b'\n');
    String::from_utf8(out).expect("JSON is UTF-8")
}

/// One `SimpleItem` (sequence `seq`), with QGroundControl's altitude keys on a waypoint.
fn plan_item(it: &Item, seq: usize) -> Value {
    let mut v = serde_json::Map::new();
    if it.command == NAV_WAYPOINT {
        v.insert("AMSLAltAboveTerrain".into(), Value::Null);
        v.insert("Altitude".into(), json!(it.params[6]));
        v.insert("AltitudeMode".into(), json!(1));
    }
    v.insert("autoContinue".into(), json!(true));
    v.insert("command".into(), json!(it.command));
    v.insert("doJumpId".into(), json!(seq));
    v.insert("frame".into(), json!(it.frame));
    v.insert("params".into(), json!(it.params));
    v.insert("type".into(), json!("SimpleItem"));
    Value::Object(v)
}

/// `m` as `QGC WPL 110` text.
pub fn wpl(m: &ArduSubMission) -> String {
    let mut out = String::from("QGC WPL 110\n");
    out.push_str(&format!(
        "0\t1\t{FRAME_GLOBAL}\t{NAV_WAYPOINT}\t0\t0\t0\t0\t{:.9}\t{:.9}\t0.000000\t1\n",
        m.home.lat_deg, m.home.lon_deg
    ));
    for (k, it) in items(m).iter().enumerate() {
        let p = it.params.map(|v| v.unwrap_or(0.0));
        out.push_str(&format!(
            "{}\t0\t{}\t{}\t{:.6}\t{:.6}\t{:.6}\t{:.6}\t{:.9}\t{:.9}\t{:.6}\t1\n",
            k + 1,
            it.frame,
            it.command,
            p[0],
            p[1],
            p[2],
            p[3],
            p[4],
            p[5],
            p[6]
        ));
    }
    out
}
