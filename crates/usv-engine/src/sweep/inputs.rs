//! What a sweep reads: its maps, primitive sets and vessels, loaded once, and packed as
//! plain bytes to be shared with other processes (a Ray task rebuilds them from the bytes,
//! placed once in the object store).

use std::path::Path;

use base64::Engine;
use base64::engine::general_purpose::STANDARD as B64;
use serde::{Deserialize, Serialize};

use usv_dynamics::vessel::Vessel;
use usv_lattice::cancel::Cancel;
use usv_lattice::format::{read_usvp, write_usvp};
use usv_lattice::map::{Occupancy, OccupancyMap, Origin};
use usv_lattice::primitive::PrimitiveSet;

use crate::bundled;
use crate::error::{Error, Result};
use crate::files::map::load_map_polling;
use crate::files::primitives::read_file_polling;
use crate::sweep::spec::{Source, SweepSpec};
use crate::vessel::load_vessel;

/// The phase named when loading a sweep's inputs is cancelled between its files.
pub(crate) const LOADING_THE_SWEEP: &str = "loading the sweep";

/// The loaded inputs of a sweep, each under its table name.
#[derive(Debug, Clone)]
pub struct SweepInputs {
    /// The maps.
    pub maps: Vec<(String, OccupancyMap)>,
    /// The primitive sets.
    pub sets: Vec<(String, PrimitiveSet)>,
    /// The vessels (one, gunnerus, when the spec names none).
    pub vessels: Vec<(String, Vessel)>,
}

fn unique(names: &[String], what: &str, path: &Path) -> Result<()> {
    for (i, n) in names.iter().enumerate() {
        if names[..i].contains(n) {
            return Err(Error::SweepFile {
                path: path.to_path_buf(),
                message: format!("[[{what}]]: the name `{n}` is used twice"),
            });
        }
    }
    Ok(())
}

impl SweepInputs {
    /// Loads what `spec` names; files relative to `base_dir` (the sweep file's folder).
    pub fn load(spec: &SweepSpec, base_dir: &Path, spec_path: &Path) -> Result<Self> {
        Self::load_cancellable(spec, base_dir, spec_path, Cancel::NEVER)
    }

    /// As [`Self::load`], stopping with [`Error::Cancelled`] once `cancel` is raised: each
    /// map and set polls it as it is read (per MiB, per image row, per primitive), and it
    /// is polled between them.
    pub fn load_cancellable(
        spec: &SweepSpec,
        base_dir: &Path,
        spec_path: &Path,
        cancel: Cancel<'_>,
    ) -> Result<Self> {
        let poll = || {
            cancel.check().map_err(|_| Error::Cancelled {
                during: LOADING_THE_SWEEP,
            })
        };
        poll()?;
        let named = |sources: &[Source], what: &str| -> Result<Vec<String>> {
            let names = sources
                .iter()
                .map(|s| s.table_name(what, spec_path))
                .collect::<Result<Vec<_>>>()?;
            unique(&names, what, spec_path)?;
            Ok(names)
        };
        let unknown = |what: &str, name: &str, known: &str| Error::SweepFile {
            path: spec_path.to_path_buf(),
            message: format!(
                "[[{what}]] bundled = `{name}`: no such bundled {what} (bundled: {known})"
            ),
        };
        let bundled_maps = if spec.maps.iter().any(|m| m.bundled.is_some()) {
            bundled::maps_polling(cancel)?
        } else {
            Vec::new()
        };
        let mut maps = Vec::new();
        for (source, name) in spec.maps.iter().zip(named(&spec.maps, "map")?) {
            let map = match (&source.bundled, &source.path) {
                (Some(b), _) => bundled_maps
                    .iter()
                    .find(|m| m.name == b)
                    .map(|m| m.map.clone())
                    .ok_or_else(|| {
                        let known: Vec<_> = bundled_maps.iter().map(|m| m.name).collect();
                        unknown("map", b, &known.join(", "))
                    })?,
                (None, Some(p)) => {
                    load_map_polling(&base_dir.join(p), source.resolution_m, None, cancel)?
                }
                (None, None) => unreachable!("table_name checks one source"),
            };
            poll()?;
            maps.push((name, map));
        }
        if maps.is_empty() {
            return Err(Error::SweepFile {
                path: spec_path.to_path_buf(),
                message: "no [[map]]: a sweep needs at least one map".into(),
            });
        }
        let mut sets = Vec::new();
        for (source, name) in spec
            .primitive_sets
            .iter()
            .zip(named(&spec.primitive_sets, "primitives")?)
        {
            let set = match (&source.bundled, &source.path) {
                (Some(b), _) if b == "gunnerus" => bundled::gunnerus_primitives_polling(cancel)?,
                (Some(b), _) => return Err(unknown("primitives", b, "gunnerus")),
                (None, Some(p)) => read_file_polling(&base_dir.join(p), None, cancel)?,
                (None, None) => unreachable!("table_name checks one source"),
            };
            poll()?;
            sets.push((name, set));
        }
        if sets.is_empty() {
            sets.push((
                "gunnerus".into(),
                bundled::gunnerus_primitives_polling(cancel)?,
            ));
        }
        poll()?;
        let mut vessels = Vec::new();
        for (source, name) in spec.vessels.iter().zip(named(&spec.vessels, "vessel")?) {
            let vessel = match (&source.bundled, &source.path) {
                (Some(b), _) => load_vessel(Some(b))?,
                (None, Some(p)) => load_vessel(Some(&base_dir.join(p).to_string_lossy()))?,
                (None, None) => unreachable!("table_name checks one source"),
            };
            vessels.push((name, vessel));
        }
        if vessels.is_empty() {
            vessels.push(("gunnerus".into(), load_vessel(None)?));
        }
        Ok(Self {
            maps,
            sets,
            vessels,
        })
    }
}

#[derive(Serialize, Deserialize)]
struct PackedMap {
    name: String,
    width: u32,
    height: u32,
    resolution_m: f64,
    origin: [f64; 3],
    unknown_is_occupied: bool,
    /// 0 free, 1 occupied, 2 unknown; base64.
    cells: String,
    /// The Nav2 cost layer, if the map has one; base64.
    costs: Option<String>,
}

/// Everything a worker needs to run any part of a sweep, as plain data.
#[derive(Serialize, Deserialize)]
pub(crate) struct Packed {
    pub spec: SweepSpec,
    maps: Vec<PackedMap>,
    /// `.usvp` bytes (with the free-space table), base64.
    sets: Vec<(String, String)>,
    /// Vessel TOML.
    vessels: Vec<(String, String)>,
}

impl Packed {
    pub fn pack(spec: &SweepSpec, inputs: &SweepInputs) -> Result<Self> {
        let maps = inputs
            .maps
            .iter()
            .map(|(name, m)| {
                let codes: Vec<u8> = m
                    .cells()
                    .iter()
                    .map(|c| match c {
                        Occupancy::Free => 0,
                        Occupancy::Occupied => 1,
                        Occupancy::Unknown => 2,
                    })
                    .collect();
                let o = m.origin();
                PackedMap {
                    name: name.clone(),
                    width: m.width(),
                    height: m.height(),
                    resolution_m: m.resolution(),
                    origin: [o.x_m, o.y_m, o.yaw_rad],
                    unknown_is_occupied: m.unknown_is_occupied(),
                    cells: B64.encode(codes),
                    costs: m.has_cost_layer().then(|| B64.encode(m.costs())),
                }
            })
            .collect();
        let sets = inputs
            .sets
            .iter()
            .map(|(name, s)| {
                let mut bytes = Vec::new();
                write_usvp(s, &mut bytes)?;
                Ok((name.clone(), B64.encode(bytes)))
            })
            .collect::<Result<_>>()?;
        let vessels = inputs
            .vessels
            .iter()
            .map(|(name, v)| (name.clone(), v.to_toml_string()))
            .collect();
        Ok(Self {
            spec: spec.clone(),
            maps,
            sets,
            vessels,
        })
    }

    pub fn unpack(self) -> Result<(SweepSpec, SweepInputs)> {
        let bad = |message: String| Error::SweepFile {
            path: "<packed sweep>".into(),
            message,
        };
        let decode = |s: &str| B64.decode(s).map_err(|e| bad(e.to_string()));
        let maps = self
            .maps
            .into_iter()
            .map(|p| {
                let [x_m, y_m, yaw_rad] = p.origin;
                let origin = Origin { x_m, y_m, yaw_rad };
                let mut map = match &p.costs {
                    Some(c) => OccupancyMap::from_costs(
                        p.width,
                        p.height,
                        p.resolution_m,
                        origin,
                        decode(c)?,
                    )?,
                    None => {
                        let cells = decode(&p.cells)?
                            .into_iter()
                            .map(|c| match c {
                                0 => Occupancy::Free,
                                1 => Occupancy::Occupied,
                                _ => Occupancy::Unknown,
                            })
                            .collect();
                        OccupancyMap::from_cells(p.width, p.height, p.resolution_m, origin, cells)?
                    }
                };
                map.set_unknown_is_occupied(p.unknown_is_occupied);
                Ok((p.name, map))
            })
            .collect::<Result<_>>()?;
        let sets = self
            .sets
            .into_iter()
            .map(|(name, b)| Ok((name, read_usvp(&decode(&b)?)?)))
            .collect::<Result<_>>()?;
        let vessels = self
            .vessels
            .into_iter()
            .map(|(name, t)| Ok((name, Vessel::from_toml_str(&t)?)))
            .collect::<Result<_>>()?;
        Ok((
            self.spec,
            SweepInputs {
                maps,
                sets,
                vessels,
            },
        ))
    }
}
