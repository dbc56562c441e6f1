//! ROS map_server YAML (a flat mapping), read with `saphyr`, written by hand (it is flat).
//!
//! ```yaml
//! image: harbour.png          # relative to this file unless absolute
//! resolution: 1.0             # metres per cell
//! origin: [0.0, 0.0, 0.0]     # x, y, yaw of the lower-left cell's corner
//! negate: 0                   # 0/1 or false/true (optional, default 0)
//! occupied_thresh: 0.65
//! free_thresh: 0.196
//! mode: trinary               # optional: trinary (default), scale, raw
//! cost_image: harbour_cost.png # optional (usv's own key): a grey level per cell, its cost
//! crs: EPSG:25832             # optional (usv's own): the projected CRS of the map frame
//! crs_offset: [552000.0, 6318000.0] # optional with crs: easting, northing of the frame's (0, 0)
//! ```
//!
//! ROS map_server (ROS 1's and Nav2's `map_io`) reads each key it knows by name and never
//! walks the document, so usv's own keys do not disturb it; a map without them is written
//! exactly as before.

use std::path::{Path, PathBuf};

use saphyr::{Scalar, Yaml, YamlLoader};
use saphyr_parser::{Event, Parser, SpannedEventReceiver};

use super::{
    Georeference, Interpretation, MAX_YAML_BYTES, MapError, MapMode, Origin, check_interpretation,
    check_origin, check_resolution, read_capped,
};

/// The contents of a ROS map_server YAML file, validated.
#[derive(Debug, Clone, PartialEq)]
pub struct RosMapYaml {
    /// The image as written in the file (relative to the YAML file's folder unless absolute).
    pub image: PathBuf,
    /// Metres per cell (finite, > 0).
    pub resolution: f64,
    /// `origin`: the pose of the lower-left cell's outer corner in the map frame.
    pub origin: Origin,
    /// `negate`, thresholds (in [0, 1], free < occupied) and `mode`.
    pub interpretation: Interpretation,
    /// `cost_image`: an image of the map's size whose grey levels are Nav2 cell costs
    /// (relative to the YAML file's folder unless absolute), laid over the occupancy.
    pub cost_image: Option<PathBuf>,
    /// `crs` and `crs_offset`: the projected CRS of the map frame (see [`Georeference`]).
    pub georeference: Option<Georeference>,
}

/// The deepest nesting of sequences and mappings a map YAML may have. The format is flat
/// (depth 2: the mapping, then `origin`'s list); the limit keeps a hostile file from
/// building a tree whose recursive drop, hash and comparison overflow the stack (20 000
/// nested `- ` on one line, 40 kB, did in `saphyr`'s loader).
pub const MAX_YAML_DEPTH: usize = 32;

/// Every document of `text`, or the parser's error, or a nesting deeper than
/// [`MAX_YAML_DEPTH`] (as a message with its line and column). The parser's events are fed
/// to `saphyr`'s loader one by one, not through `Parser::load` (which recurses once per
/// level), and the first event too deep stops the load, so no deep tree is ever built.
/// (The one difference from `Parser::load`: an alias in a later document may name an
/// anchor of an earlier one; only the first document is read.)
fn load_documents(text: &str) -> Result<Vec<Yaml<'_>>, String> {
    let mut loader: YamlLoader<'_, Yaml<'_>> = YamlLoader::default();
    let mut depth = 0_usize;
    for event in Parser::new_from_str(text) {
        let (event, span) = event.map_err(|e| e.to_string())?;
        match event {
            Event::SequenceStart(..) | Event::MappingStart(..) => {
                depth += 1;
                if depth > MAX_YAML_DEPTH {
                    return Err(format!(
                        "nested deeper than {MAX_YAML_DEPTH} levels at line {} column {}",
                        span.start.line(),
                        span.start.col() + 1
                    ));
                }
            }
            Event::SequenceEnd | Event::MappingEnd => depth = depth.saturating_sub(1),
            _ => {}
        }
        loader.on_event(event, span);
        if let Some(e) = loader.error() {
            return Err(e.to_string());
        }
    }
    Ok(loader.into_documents())
}

fn describe(v: &Yaml) -> String {
    match v {
        Yaml::Value(Scalar::String(s)) => format!("{s:?}"),
        Yaml::Value(Scalar::Integer(i)) => i.to_string(),
        Yaml::Value(Scalar::FloatingPoint(f)) => f.to_string(),
        Yaml::Value(Scalar::Boolean(b)) => b.to_string(),
        Yaml::Value(Scalar::Null) => "null".into(),
        Yaml::Sequence(s) => format!("a sequence of {} items", s.len()),
        Yaml::Mapping(m) => format!("a mapping of {} keys", m.len()),
        _ => "an unsupported YAML node".into(),
    }
}

impl RosMapYaml {
    /// Reads and validates a map YAML file (at most [`MAX_YAML_BYTES`]).
    pub fn load(path: &Path) -> Result<Self, MapError> {
        let bytes = read_capped(path, MAX_YAML_BYTES)?;
        let text = std::str::from_utf8(&bytes).map_err(|e| MapError::Yaml {
            path: path.to_path_buf(),
            message: format!("not UTF-8: {e}"),
        })?;
        Self::parse(text, path)
    }

    /// Parses and validates map YAML text; `path` is used in errors only.
    pub fn parse(text: &str, path: &Path) -> Result<Self, MapError> {
        let p = || path.to_path_buf();
        let docs = load_documents(text).map_err(|message| MapError::Yaml { path: p(), message })?;
        let doc = match docs.first() {
            Some(d) if d.is_mapping() => d,
            _ => return Err(MapError::NotAMapping { path: p() }),
        };
        let get = |key: &'static str| doc.as_mapping_get(key);
        let require = |key: &'static str| get(key).ok_or(MapError::MissingKey { path: p(), key });
        let bad = |key: &'static str, v: &Yaml, reason: &'static str| MapError::BadValue {
            path: p(),
            key,
            value: describe(v),
            reason,
        };
        let number = |key: &'static str, v: &Yaml| -> Result<f64, MapError> {
            match v {
                Yaml::Value(Scalar::Integer(i)) => Ok(*i as f64),
                Yaml::Value(Scalar::FloatingPoint(f)) => Ok(f.into_inner()),
                _ => Err(bad(key, v, "expected a number")),
            }
        };

        let image_node = require("image")?;
        let image = match image_node {
            Yaml::Value(Scalar::String(s)) if !s.is_empty() => PathBuf::from(s.as_ref()),
            _ => return Err(bad("image", image_node, "expected a file name")),
        };

        let resolution = number("resolution", require("resolution")?)?;
        check_resolution(path, resolution)?;

        let origin_node = require("origin")?;
        let origin = match origin_node {
            Yaml::Sequence(s) if s.len() == 3 => Origin {
                x_m: number("origin", &s[0])?,
                y_m: number("origin", &s[1])?,
                yaw_rad: number("origin", &s[2])?,
            },
            _ => return Err(bad("origin", origin_node, "expected [x, y, yaw]")),
        };
        check_origin(path, origin)?;

        let negate = match get("negate") {
            None => false,
            Some(Yaml::Value(Scalar::Integer(i))) => *i != 0,
            Some(Yaml::Value(Scalar::Boolean(b))) => *b,
            Some(v) => return Err(bad("negate", v, "expected 0, 1, true or false")),
        };
        let occupied_thresh = number("occupied_thresh", require("occupied_thresh")?)?;
        let free_thresh = number("free_thresh", require("free_thresh")?)?;
        let mode = match get("mode") {
            None => MapMode::Trinary,
            Some(Yaml::Value(Scalar::String(s))) => match s.as_ref() {
                "trinary" => MapMode::Trinary,
                "scale" => MapMode::Scale,
                "raw" => MapMode::Raw,
                other => {
                    return Err(MapError::UnknownMode {
                        path: p(),
                        mode: other.to_string(),
                    });
                }
            },
            Some(v) => return Err(bad("mode", v, "expected trinary, scale or raw")),
        };
        let interpretation = Interpretation {
            negate,
            occupied_thresh,
            free_thresh,
            mode,
        };
        check_interpretation(path, &interpretation)?;
        let cost_image = match get("cost_image") {
            None => None,
            Some(Yaml::Value(Scalar::String(s))) if !s.is_empty() => {
                Some(PathBuf::from(s.as_ref()))
            }
            Some(v) => return Err(bad("cost_image", v, "expected a file name")),
        };
        let offset = match get("crs_offset") {
            None => None,
            Some(Yaml::Sequence(s)) if s.len() == 2 => {
                Some((number("crs_offset", &s[0])?, number("crs_offset", &s[1])?))
            }
            Some(v) => return Err(bad("crs_offset", v, "expected [easting, northing]")),
        };
        let georeference = match (get("crs"), offset) {
            (None, None) => None,
            (None, Some(_)) => {
                return Err(MapError::MissingKey {
                    path: p(),
                    key: "crs",
                });
            }
            (Some(Yaml::Value(Scalar::String(s))), offset) => {
                let (e, n) = offset.unwrap_or((0.0, 0.0));
                Some(
                    Georeference::new(s, e, n)
                        .map_err(|source| MapError::Georeference { path: p(), source })?,
                )
            }
            (Some(v), _) => return Err(bad("crs", v, "expected EPSG:<code>")),
        };
        Ok(RosMapYaml {
            image,
            resolution,
            origin,
            interpretation,
            cost_image,
            georeference,
        })
    }

    /// The image path resolved against the folder of `yaml_path`.
    pub fn image_path(&self, yaml_path: &Path) -> PathBuf {
        resolve(&self.image, yaml_path)
    }

    /// The cost image path, if any, resolved against the folder of `yaml_path`.
    pub fn cost_image_path(&self, yaml_path: &Path) -> Option<PathBuf> {
        self.cost_image.as_ref().map(|c| resolve(c, yaml_path))
    }

    /// The YAML text (keys in map_saver's order, then `cost_image`, `crs` and `crs_offset`
    /// if the map has them).
    pub fn to_yaml_string(&self) -> String {
        let i = &self.interpretation;
        let mut costs = match &self.cost_image {
            Some(c) => format!("cost_image: {}\n", yaml_path_scalar(c)),
            None => String::new(),
        };
        if let Some(g) = &self.georeference {
            let (e, n) = g.offset_m();
            costs += &format!("crs: {}\ncrs_offset: [{e:?}, {n:?}]\n", g.crs());
        }
        format!(
            "image: {}\nresolution: {:?}\norigin: [{:?}, {:?}, {:?}]\nnegate: {}\noccupied_thresh: {:?}\nfree_thresh: {:?}\nmode: {}\n{costs}",
            yaml_path_scalar(&self.image),
            self.resolution,
            self.origin.x_m,
            self.origin.y_m,
            self.origin.yaw_rad,
            u8::from(i.negate),
            i.occupied_thresh,
            i.free_thresh,
            i.mode.as_str(),
        )
    }
}

fn resolve(file: &Path, yaml_path: &Path) -> PathBuf {
    if file.is_absolute() {
        file.to_path_buf()
    } else {
        yaml_path
            .parent()
            .unwrap_or_else(|| Path::new(""))
            .join(file)
    }
}

/// A path as a YAML scalar that reads back as itself: plain, as map_saver writes it, when
/// it holds only characters that cannot start or end a YAML construct, else double-quoted
/// (a JSON string is a valid YAML double-quoted scalar). A path with a line break written
/// plain read back as another path (found by the ros_yaml fuzz target).
fn yaml_path_scalar(path: &Path) -> String {
    let text = path.to_string_lossy();
    let safe = |c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '/' | '-' | '+');
    // a scalar YAML would read as something else than a string: a number, a boolean, null
    let typed = text.parse::<f64>().is_ok()
        || ["true", "false", "null", "yes", "no", "on", "off", "~"]
            .iter()
            .any(|w| text.eq_ignore_ascii_case(w));
    let plain = text.chars().all(safe)
        && text.starts_with(|c: char| c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '/'))
        && !typed;
    if plain {
        text.into_owned()
    } else {
        serde_json::to_string(&text).expect("a string serialises")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const OK: &str = "image: m.pgm\nresolution: 0.05\norigin: [-1, 2.5, 0.1]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";

    /// Found by the `ros_yaml` fuzz target: an image path holding line breaks, a number,
    /// a YAML word or an indicator was written plain and read back as another value.
    #[test]
    fn image_paths_that_are_not_plain_yaml_are_quoted_and_round_trip() {
        for image in [
            "/\u{fffd}\r\r >tmp/m.pgm",
            "a b: c.pgm",
            "1.5",
            "null",
            "-x.pgm",
            "é.pgm",
            "#m",
        ] {
            let text = OK.replace(
                "image: m.pgm",
                &format!("image: {}", serde_json::to_string(image).unwrap()),
            );
            let m = RosMapYaml::parse(&text, Path::new("x")).unwrap();
            assert_eq!(m.image, PathBuf::from(image));
            let written = m.to_yaml_string();
            let again = RosMapYaml::parse(&written, Path::new("x"))
                .unwrap_or_else(|e| panic!("{written:?}: {e}"));
            assert_eq!(again, m, "{written:?}");
        }
        // map_saver's plain form stays plain
        let m = RosMapYaml::parse(OK, Path::new("x")).unwrap();
        assert!(m.to_yaml_string().starts_with("image: m.pgm\n"));
    }

    /// A sequence nested 20 000 deep (40 kB, `- - - … x`) overflowed the stack in the
    /// loaded tree's recursive drop; flow nesting (`[[[…]]]`) and a mapping at the limit too.
    #[test]
    fn nesting_deeper_than_the_limit_is_a_yaml_error_not_a_stack_overflow() {
        let path = Path::new("deep.yaml");
        let deep = |open: &str, close: &str, n: usize| {
            format!("{OK}k: {}1{}\n", open.repeat(n), close.repeat(n))
        };
        for text in [
            "- ".repeat(20_000) + "x\n",
            deep("[", "]", MAX_YAML_DEPTH),
            deep("{a: ", "}", MAX_YAML_DEPTH),
        ] {
            match RosMapYaml::parse(&text, path) {
                Err(MapError::Yaml { message, .. }) => {
                    assert!(
                        message.contains("nested deeper than 32 levels"),
                        "{message}"
                    )
                }
                other => panic!("{:?}…: {other:?}", &text[..40]),
            }
        }
        // at the limit (the document's mapping is level 1) it loads
        let m = RosMapYaml::parse(&deep("[", "]", MAX_YAML_DEPTH - 1), path).unwrap();
        assert_eq!(m, RosMapYaml::parse(OK, path).unwrap());
    }

    #[test]
    fn parses_and_round_trips() {
        let m = RosMapYaml::parse(OK, Path::new("a/b.yaml")).unwrap();
        assert_eq!(m.image, PathBuf::from("m.pgm"));
        assert_eq!(m.resolution, 0.05);
        assert_eq!(m.origin.x_m, -1.0);
        assert_eq!(m.origin.yaw_rad, 0.1);
        assert_eq!(m.interpretation.mode, MapMode::Trinary);
        assert_eq!(
            m.image_path(Path::new("a/b.yaml")),
            PathBuf::from("a/m.pgm")
        );
        let again = RosMapYaml::parse(&m.to_yaml_string(), Path::new("x")).unwrap();
        assert_eq!(again, m);
    }

    #[test]
    fn named_errors() {
        let path = Path::new("t.yaml");
        let cases: &[(&str, &str)] = &[
            ("image: m.pgm\n", "ros_missing_resolution"),
            ("resolution: 1\n", "missing_image"),
        ];
        for (text, what) in cases {
            assert!(RosMapYaml::parse(text, path).is_err(), "{what}");
        }
        let e = RosMapYaml::parse(&OK.replace("resolution: 0.05", "resolution: -1"), path);
        assert!(matches!(e, Err(MapError::BadResolution { .. })));
        let e = RosMapYaml::parse(&OK.replace("resolution: 0.05", "resolution: .nan"), path);
        assert!(matches!(e, Err(MapError::BadResolution { .. })));
        let e = RosMapYaml::parse(&format!("{OK}mode: fancy\n"), path);
        assert!(matches!(e, Err(MapError::UnknownMode { .. })));
        let e = RosMapYaml::parse(&OK.replace("free_thresh: 0.196", "free_thresh: 0.7"), path);
        assert!(matches!(e, Err(MapError::ThresholdOrder { .. })));
        let e = RosMapYaml::parse(
            &OK.replace("occupied_thresh: 0.65", "occupied_thresh: 1.5"),
            path,
        );
        assert!(matches!(
            e,
            Err(MapError::ThresholdOutOfRange {
                key: "occupied_thresh",
                ..
            })
        ));
        let e = RosMapYaml::parse(&OK.replace("free_thresh: 0.196\n", ""), path);
        assert!(matches!(
            e,
            Err(MapError::MissingKey {
                key: "free_thresh",
                ..
            })
        ));
        let e = RosMapYaml::parse(&OK.replace("[-1, 2.5, 0.1]", "[1, 2]"), path);
        assert!(matches!(e, Err(MapError::BadValue { key: "origin", .. })));
        let e = RosMapYaml::parse("[1, 2]", path);
        assert!(matches!(e, Err(MapError::NotAMapping { .. })));
        let e = RosMapYaml::parse("a: [", path);
        assert!(matches!(e, Err(MapError::Yaml { .. })));
    }
}
