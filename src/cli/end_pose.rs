//! Start and goal poses as the command line gives them: in map metres (`--start`), or on
//! the Earth (`--start-geo`) for a georeferenced map, which the engine projects.

use usv_engine::MapPose;
use usv_engine::geo::GeoPose;
use usv_engine::lattice::map::OccupancyMap;

use super::CliError;

/// Parses `X,Y,HEADING_DEG[,SPEED]` with at least `min` numbers (2: the heading may be left
/// out, 0°); the engine checks the numbers are finite.
pub fn parse_pose_from(text: &str, what: &str, min: usize) -> Result<MapPose, CliError> {
    let form = if min < 3 {
        "X,Y[,HEADING_DEG[,SPEED]]"
    } else {
        "X,Y,HEADING_DEG[,SPEED]"
    };
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| CliError::bad_input(format!("--{what} {text:?}: {e} (expected {form})")))?;
    if !(min..=4).contains(&values.len()) {
        return Err(CliError::bad_input(format!(
            "--{what} {text:?}: expected {min} to 4 numbers {form}"
        )));
    }
    Ok(MapPose {
        x_m: values[0],
        y_m: values[1],
        heading_rad: values.get(2).copied().unwrap_or(0.0).to_radians(),
        speed_m_s: values.get(3).copied().unwrap_or(0.0),
    })
}

/// A start or goal as given: in map metres (`--start`), or on the Earth (`--start-geo`),
/// which needs the map's CRS.
pub enum EndPose {
    Map(MapPose),
    Geo(GeoPose, String, &'static str),
}

impl EndPose {
    /// One of `--{what}` (`X,Y,HEADING_DEG[,SPEED]`, or with `min_map = 2` the heading
    /// optional) and `--{what}-geo` (`LAT,LON,COURSE_DEG[,SPEED]`).
    pub fn parse(
        map: &Option<String>,
        geo: &Option<String>,
        what: &'static str,
        min_map: usize,
    ) -> Result<Self, CliError> {
        match (map, geo) {
            (Some(text), None) => Ok(EndPose::Map(parse_pose_from(text, what, min_map)?)),
            (None, Some(text)) => Ok(EndPose::Geo(
                parse_geo_pose(text, what)?,
                text.clone(),
                what,
            )),
            _ => Err(CliError::bad_input(format!(
                "give one of --{what} and --{what}-geo"
            ))),
        }
    }

    /// The map-frame pose (the engine projects a position on the Earth).
    pub fn on(self, map: &OccupancyMap) -> Result<MapPose, CliError> {
        match self {
            EndPose::Map(pose) => Ok(pose),
            EndPose::Geo(pose, text, what) => pose.to_map_pose(map).map_err(|e| {
                let e = CliError::from(e);
                CliError {
                    code: e.code,
                    message: format!("--{what}-geo {text:?}: {}", e.message),
                }
            }),
        }
    }
}

/// Parses `LAT,LON,COURSE_DEG[,SPEED]` (the engine checks the numbers).
fn parse_geo_pose(text: &str, what: &str) -> Result<GeoPose, CliError> {
    const FORM: &str = "LAT,LON,COURSE_DEG[,SPEED]";
    let values: Vec<f64> = text
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|e| {
            CliError::bad_input(format!("--{what}-geo {text:?}: {e} (expected {FORM})"))
        })?;
    if !(3..=4).contains(&values.len()) {
        return Err(CliError::bad_input(format!(
            "--{what}-geo {text:?}: expected 3 or 4 numbers {FORM}"
        )));
    }
    Ok(GeoPose {
        lat_deg: values[0],
        lon_deg: values[1],
        course_deg: values[2],
        speed_m_s: values.get(3).copied().unwrap_or(0.0),
    })
}
