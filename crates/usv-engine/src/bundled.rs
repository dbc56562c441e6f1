//! The bundled default scenario, compiled into the engine: the Limfjord crossing map (ROS
//! YAML and its PNG), its scenario (start and goal) and the shipped R/V Gunnerus primitive
//! set. An installed `usv` plans it from any folder, with no source tree beside it.

use std::path::Path;

use usv_lattice::cancel::Cancel;
use usv_lattice::format::{read_usvp, read_usvp_contents_cancellable};
use usv_lattice::map::{LoadOptions, OccupancyMap, RosMapYaml};
use usv_lattice::primitive::PrimitiveSet;

use crate::error::Result;
use crate::files::Scenario;
use crate::pose::MapPose;

/// The names the bundled files had in the source tree (shown in messages and outputs).
pub const CROSSING_MAP: &str = "maps/limfjord_crossing.yaml";
/// See [`CROSSING_MAP`].
pub const CROSSING_SCENARIO: &str = "maps/limfjord_crossing.scenario.json";
/// See [`CROSSING_MAP`].
pub const GUNNERUS_PRIMITIVES: &str = "primitives/gunnerus.usvp";

const CROSSING_YAML_TEXT: &str = include_str!("../../../maps/limfjord_crossing.yaml");
const CROSSING_PNG: &[u8] = include_bytes!("../../../maps/limfjord_crossing.png");
const CROSSING_SCENARIO_TEXT: &str = include_str!("../../../maps/limfjord_crossing.scenario.json");
const GUNNERUS_USVP: &[u8] = include_bytes!("../../../primitives/gunnerus.usvp");

/// A map, a primitive set and a start and goal on it.
#[derive(Debug, Clone)]
pub struct BundledScenario {
    /// The map.
    pub map: OccupancyMap,
    /// The primitive set.
    pub primitives: PrimitiveSet,
    /// Where the plan starts (at rest).
    pub start: MapPose,
    /// Where it ends (at rest).
    pub goal: MapPose,
}

/// The bundled Limfjord crossing with the shipped R/V Gunnerus set: the main job's input.
///
/// ```
/// let s = usv_engine::bundled::crossing().unwrap();
/// assert_eq!(s.primitives.spec.name, "gunnerus");
/// assert_eq!((s.map.width(), s.map.height()), (800, 700));
/// ```
pub fn crossing() -> Result<BundledScenario> {
    let map = map_from_bytes(
        CROSSING_YAML_TEXT,
        CROSSING_PNG,
        Path::new(CROSSING_MAP),
        Cancel::NEVER,
    )?;
    let scenario = Scenario::parse(CROSSING_SCENARIO_TEXT, Path::new(CROSSING_SCENARIO))?;
    Ok(BundledScenario {
        map,
        primitives: read_usvp(GUNNERUS_USVP)?,
        start: scenario.start,
        goal: scenario.goal,
    })
}

/// The shipped R/V Gunnerus primitive set alone (its footprint is the default hull of a
/// closed-loop run).
pub fn gunnerus_primitives() -> Result<PrimitiveSet> {
    Ok(read_usvp(GUNNERUS_USVP)?)
}

/// As [`gunnerus_primitives`], polling `cancel` once per primitive and per MiB of its
/// free-space table.
pub(crate) fn gunnerus_primitives_polling(cancel: Cancel<'_>) -> Result<PrimitiveSet> {
    match read_usvp_contents_cancellable(GUNNERUS_USVP, cancel) {
        Ok(contents) => Ok(contents.set),
        Err(e) if e.is_cancelled() => Err(crate::Error::Cancelled {
            during: "reading the primitive set",
        }),
        Err(e) => Err(e.into()),
    }
}

/// One of the bundled maps with its suggested problem.
#[derive(Debug, Clone)]
pub struct BundledMap {
    /// Its name (the file stem in `maps/`).
    pub name: &'static str,
    /// The map.
    pub map: OccupancyMap,
    /// Its suggested start and goal.
    pub scenario: Scenario,
}

macro_rules! bundled_map {
    ($name:literal) => {
        (
            $name,
            include_str!(concat!("../../../maps/", $name, ".yaml")),
            include_bytes!(concat!("../../../maps/", $name, ".png")).as_slice(),
            include_str!(concat!("../../../maps/", $name, ".scenario.json")),
        )
    };
}

/// Every bundled map (`maps/*.yaml`, compiled in), in a fixed order: the crossing, the
/// harbour, the canal, the cluttered field, the thesis' scene.
///
/// ```
/// let maps = usv_engine::bundled::maps().unwrap();
/// let names: Vec<_> = maps.iter().map(|m| m.name).collect();
/// assert_eq!(names, ["limfjord_crossing", "harbour", "canal", "cluttered", "thesis_scene"]);
/// ```
pub fn maps() -> Result<Vec<BundledMap>> {
    maps_polling(Cancel::NEVER)
}

/// As [`maps`], polling `cancel` once per image row (as reading a map does).
pub(crate) fn maps_polling(cancel: Cancel<'_>) -> Result<Vec<BundledMap>> {
    [
        bundled_map!("limfjord_crossing"),
        bundled_map!("harbour"),
        bundled_map!("canal"),
        bundled_map!("cluttered"),
        bundled_map!("thesis_scene"),
    ]
    .into_iter()
    .map(|(name, yaml, png, scenario)| {
        let map = map_from_bytes(yaml, png, Path::new(&format!("maps/{name}.yaml")), cancel)?;
        let scenario_path = format!("maps/{name}.scenario.json");
        let scenario = Scenario::parse(scenario, Path::new(&scenario_path))?;
        Ok(BundledMap {
            name,
            map,
            scenario,
        })
    })
    .collect()
}

/// A compiled-in map: its YAML text and image bytes, named as if read from `yaml_path`.
fn map_from_bytes(
    yaml: &str,
    png: &[u8],
    yaml_path: &Path,
    cancel: Cancel<'_>,
) -> Result<OccupancyMap> {
    let meta = RosMapYaml::parse(yaml, yaml_path)?;
    Ok(OccupancyMap::from_image_bytes(
        png,
        &meta.image_path(yaml_path),
        meta.resolution,
        meta.origin,
        &meta.interpretation,
        &LoadOptions {
            cancel,
            ..LoadOptions::default()
        },
    )?)
}
