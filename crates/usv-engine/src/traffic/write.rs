//! Writing the traffic JSON (docs/traffic-format.md), the form [`Traffic::parse`] reads:
//! for keeping a plan's targets with it (a pickled path or run) and for tools that
//! generate traffic.

use serde_json::{Value, json};

use super::{TargetMotion, Traffic, map_rad_to_compass_deg};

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
    json!({ "targets": targets })
}
