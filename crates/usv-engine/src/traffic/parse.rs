//! Reading the traffic JSON (docs/traffic-format.md): every key checked, every error naming
//! the target and field.

use std::path::Path;

use serde_json::{Map, Value};

use super::error::{TrafficError, TrafficProblem, validate};
use super::options::{JSON_GROUPS, JSON_NUMBERS};
use super::{Target, TargetMotion, Traffic, TrafficOptions, Waypoint, compass_deg_to_map_rad};
use crate::Result;

/// The largest traffic file read (bytes).
pub const MAX_FILE_BYTES: u64 = 16 << 20;

const TOP_KEYS: &[&str] = &["description", "targets", "options"];
const TARGET_KEYS: &[&str] = &[
    "id",
    "length_m",
    "beam_m",
    "x_m",
    "y_m",
    "course_deg",
    "speed_m_s",
    "route",
];
const CV_KEYS: &[&str] = &["x_m", "y_m", "course_deg", "speed_m_s"];
/// The non-finite numbers an API value may carry as strings.
pub const NON_FINITE: [&str; 3] = ["NaN", "inf", "-inf"];
const WAYPOINT_KEYS: &[&str] = &["t_s", "x_m", "y_m"];

struct Ctx<'a> {
    path: Option<&'a Path>,
    /// Read the strings `"NaN"`, `"inf"` and `"-inf"` as numbers (values from an API,
    /// whose non-finite numbers JSON cannot hold: they are then refused by the validation,
    /// naming the target and field, as the invalid values they are).
    non_finite_strings: bool,
}

impl Ctx<'_> {
    fn malformed(&self, target: Option<&str>, field: Option<&str>, reason: String) -> crate::Error {
        TrafficError::new(self.path, target, field, reason, TrafficProblem::Malformed).into()
    }

    fn check_keys(
        &self,
        object: &Map<String, Value>,
        allowed: &[&str],
        target: Option<&str>,
        prefix: &str,
    ) -> Result<()> {
        if let Some(key) = object.keys().find(|k| !allowed.contains(&k.as_str())) {
            return Err(self.malformed(
                target,
                Some(&format!("{prefix}{key}")),
                format!("unknown key (expected one of: {})", allowed.join(", ")),
            ));
        }
        Ok(())
    }

    fn number(
        &self,
        object: &Map<String, Value>,
        key: &str,
        target: Option<&str>,
        prefix: &str,
    ) -> Result<f64> {
        let field = format!("{prefix}{key}");
        match object.get(key) {
            None => Err(self.malformed(target, Some(&field), "missing".into())),
            Some(Value::Number(n)) => n.as_f64().ok_or_else(|| {
                self.malformed(target, Some(&field), format!("{n} is not a number"))
            }),
            Some(Value::String(s))
                if self.non_finite_strings && NON_FINITE.contains(&s.as_str()) =>
            {
                Ok(match s.as_str() {
                    "NaN" => f64::NAN,
                    "inf" => f64::INFINITY,
                    _ => f64::NEG_INFINITY,
                })
            }
            Some(other) => {
                Err(self.malformed(target, Some(&field), format!("{other} is not a number")))
            }
        }
    }
}

pub(super) fn load(path: &Path) -> Result<Traffic> {
    let unreadable = |reason: String| -> crate::Error {
        TrafficError::new(Some(path), None, None, reason, TrafficProblem::Unparsable).into()
    };
    let size = std::fs::metadata(path)
        .map_err(|e| unreadable(format!("cannot read: {e}")))?
        .len();
    if size > MAX_FILE_BYTES {
        return Err(unreadable(format!(
            "{size} bytes: traffic files are read up to {MAX_FILE_BYTES} bytes"
        )));
    }
    let text =
        std::fs::read_to_string(path).map_err(|e| unreadable(format!("cannot read: {e}")))?;
    parse_text(&text, Some(path))
}

pub(super) fn parse_text(text: &str, path: Option<&Path>) -> Result<Traffic> {
    let value: Value = serde_json::from_str(text).map_err(|e| -> crate::Error {
        TrafficError::new(
            path,
            None,
            None,
            format!("not JSON: {e}"),
            TrafficProblem::Unparsable,
        )
        .into()
    })?;
    parse_value(&value, path)
}

pub(super) fn parse_value(value: &Value, path: Option<&Path>) -> Result<Traffic> {
    parse_with(
        value,
        Ctx {
            path,
            non_finite_strings: false,
        },
    )
}

pub(super) fn parse_api_value(value: &Value) -> Result<Traffic> {
    parse_with(
        value,
        Ctx {
            path: None,
            non_finite_strings: true,
        },
    )
}

pub(super) fn parse_api_options(value: &Value) -> Result<TrafficOptions> {
    parse_options(
        &Ctx {
            path: None,
            non_finite_strings: true,
        },
        value,
    )
}

fn parse_with(value: &Value, ctx: Ctx<'_>) -> Result<Traffic> {
    let Value::Object(top) = value else {
        return Err(ctx.malformed(None, None, "expected an object with `targets`".into()));
    };
    ctx.check_keys(top, TOP_KEYS, None, "")?;
    if let Some(d) = top.get("description")
        && !d.is_string()
    {
        return Err(ctx.malformed(None, Some("description"), "must be a string".into()));
    }
    let Some(list) = top.get("targets") else {
        return Err(ctx.malformed(None, Some("targets"), "missing".into()));
    };
    let Value::Array(list) = list else {
        return Err(ctx.malformed(None, Some("targets"), "must be an array".into()));
    };
    let targets = list
        .iter()
        .enumerate()
        .map(|(i, v)| parse_target(&ctx, i, v))
        .collect::<Result<Vec<_>>>()?;
    validate(&targets, ctx.path)?;
    let options = match top.get("options") {
        Some(value) => parse_options(&ctx, value)?,
        None => TrafficOptions::default(),
    };
    Ok(Traffic { targets, options })
}

/// The `options` object: any of [`TrafficOptions`]' fields by name (the nested
/// `uncertainty`, `domain` and `risk` as objects), the others at their defaults; every key
/// checked, every value validated, errors naming `options.<field>`.
fn parse_options(ctx: &Ctx<'_>, value: &Value) -> Result<TrafficOptions> {
    const PREFIX: &str = "options.";
    let Value::Object(object) = value else {
        return Err(ctx.malformed(None, Some("options"), "must be an object".into()));
    };
    let mut o = TrafficOptions::default();
    let keys: Vec<&str> = JSON_NUMBERS
        .iter()
        .map(|(k, _)| *k)
        .chain(JSON_GROUPS.iter().map(|(k, _)| *k))
        .chain(["exact_under_way"])
        .collect();
    ctx.check_keys(object, &keys, None, PREFIX)?;
    for (key, field) in JSON_NUMBERS {
        if object.contains_key(*key) {
            *field(&mut o) = ctx.number(object, key, None, PREFIX)?;
        }
    }
    for (group, fields) in JSON_GROUPS {
        let Some(inner) = object.get(*group) else {
            continue;
        };
        let prefix = format!("{PREFIX}{group}.");
        let Value::Object(inner) = inner else {
            return Err(ctx.malformed(
                None,
                Some(&format!("{PREFIX}{group}")),
                "must be an object".into(),
            ));
        };
        let names: Vec<&str> = fields.iter().map(|(k, _)| *k).collect();
        ctx.check_keys(inner, &names, None, &prefix)?;
        for (key, field) in *fields {
            if inner.contains_key(*key) {
                *field(&mut o) = ctx.number(inner, key, None, &prefix)?;
            }
        }
    }
    match object.get("exact_under_way") {
        None => {}
        Some(Value::Bool(b)) => o.exact_under_way = *b,
        Some(other) => {
            return Err(ctx.malformed(
                None,
                Some("options.exact_under_way"),
                format!("{other} is not true or false"),
            ));
        }
    }
    o.validate().map_err(|e| match e {
        crate::Error::Traffic(mut t) => {
            t.path = ctx.path.map(Path::to_path_buf);
            t.field = t.field.map(|f| format!("{PREFIX}{f}"));
            crate::Error::Traffic(t)
        }
        other => other,
    })?;
    Ok(o)
}

fn parse_target(ctx: &Ctx<'_>, index: usize, value: &Value) -> Result<Target> {
    let anonymous = format!("#{index}");
    let Value::Object(object) = value else {
        return Err(ctx.malformed(Some(&anonymous), None, "a target must be an object".into()));
    };
    let id = match object.get("id") {
        Some(Value::String(s)) => s.clone(),
        Some(other) => {
            return Err(ctx.malformed(
                Some(&anonymous),
                Some("id"),
                format!("{other} is not a string"),
            ));
        }
        None => return Err(ctx.malformed(Some(&anonymous), Some("id"), "missing".into())),
    };
    let name = if id.is_empty() { &anonymous } else { &id };
    ctx.check_keys(object, TARGET_KEYS, Some(name), "")?;
    let length_m = ctx.number(object, "length_m", Some(name), "")?;
    let beam_m = ctx.number(object, "beam_m", Some(name), "")?;
    let motion = match object.get("route") {
        Some(route) => {
            if let Some(key) = CV_KEYS.iter().find(|k| object.contains_key(**k)) {
                return Err(ctx.malformed(
                    Some(name),
                    Some(key),
                    "a target has either a route or x_m, y_m, course_deg and speed_m_s, not both"
                        .into(),
                ));
            }
            let Value::Array(points) = route else {
                return Err(ctx.malformed(Some(name), Some("route"), "must be an array".into()));
            };
            let waypoints = points
                .iter()
                .enumerate()
                .map(|(k, p)| {
                    let prefix = format!("route[{k}].");
                    let Value::Object(p) = p else {
                        return Err(ctx.malformed(
                            Some(name),
                            Some(&format!("route[{k}]")),
                            "a waypoint must be an object with t_s, x_m, y_m".into(),
                        ));
                    };
                    ctx.check_keys(p, WAYPOINT_KEYS, Some(name), &prefix)?;
                    Ok(Waypoint {
                        t_s: ctx.number(p, "t_s", Some(name), &prefix)?,
                        x_m: ctx.number(p, "x_m", Some(name), &prefix)?,
                        y_m: ctx.number(p, "y_m", Some(name), &prefix)?,
                    })
                })
                .collect::<Result<Vec<_>>>()?;
            TargetMotion::Route(waypoints)
        }
        None => TargetMotion::ConstantVelocity {
            x_m: ctx.number(object, "x_m", Some(name), "")?,
            y_m: ctx.number(object, "y_m", Some(name), "")?,
            course_rad: compass_deg_to_map_rad(ctx.number(object, "course_deg", Some(name), "")?),
            speed_m_s: ctx.number(object, "speed_m_s", Some(name), "")?,
        },
    };
    Ok(Target {
        id,
        length_m,
        beam_m,
        motion,
    })
}
