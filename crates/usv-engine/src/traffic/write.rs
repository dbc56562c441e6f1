//! Writing the traffic JSON (docs/traffic-format.md), the form [`Traffic::parse`] reads:
//! for keeping a plan's targets with it (a pickled path or run) and for tools that
//! generate traffic.

use serde_json::{Value, json};

use super::options::{JSON_GROUPS, JSON_NUMBERS};
use super::{TargetMotion, Traffic, TrafficOptions, map_rad_to_compass_deg};

/// The traffic as the file's JSON value.
pub(super) fn to_value(traffic: &Traffic) -> Value {
    let targets: Vec<Value> = traffic
        .targets
        .iter()
        .map(|t| match &t.motion {
            TargetMotion::ConstantVelocity {
                x_m,
                y_m,
                course_rad,
                speed_m_s,
            } => json!({
                "id": t.id, "length_m": t.length_m, "beam_m": t.beam_m,
                "x_m": x_m, "y_m": y_m, "course_deg": map_rad_to_compass_deg(*course_rad),
                "speed_m_s": speed_m_s,
            }),
            TargetMotion::Route(points) => json!({
                "id": t.id, "length_m": t.length_m, "beam_m": t.beam_m,
                "route": points.iter().map(|p| json!({"t_s": p.t_s, "x_m": p.x_m, "y_m": p.y_m}))
                    .collect::<Vec<_>>(),
            }),
        })
        .collect();
    if traffic.options == TrafficOptions::default() {
        json!({ "targets": targets })
    } else {
        json!({ "targets": targets, "options": options_value(&traffic.options) })
    }
}

/// The `options` object with every field.
pub(super) fn options_value(options: &TrafficOptions) -> Value {
    let mut o = options.clone();
    let mut object = serde_json::Map::new();
    for (key, field) in JSON_NUMBERS {
        object.insert((*key).into(), json!(*field(&mut o)));
    }
    for (group, fields) in JSON_GROUPS {
        let inner: serde_json::Map<String, Value> = fields
            .iter()
            .map(|(key, field)| ((*key).into(), json!(*field(&mut o))))
            .collect();
        object.insert((*group).into(), Value::Object(inner));
    }
    object.insert("exact_under_way".into(), json!(options.exact_under_way));
    Value::Object(object)
}
