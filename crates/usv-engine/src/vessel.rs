//! The vessel operations both faces offer: naming a vessel (a preset or a TOML file) and
//! analysing its model.

use std::path::Path;

use usv_dynamics::analysis::{Analysis, AnalysisConfig, analyse};
use usv_dynamics::model::Model;
use usv_dynamics::vessel::{PRESETS, Vessel, VesselError};

use crate::error::{Error, Result};

/// The vessel a name means: a preset (`gunnerus`, `gunnerus-2019`), else a vessel TOML
/// file; `None` is the calibrated R/V Gunnerus.
///
/// ```
/// let v = usv_engine::vessel::load_vessel(Some("gunnerus")).unwrap();
/// assert!(!v.thrusters.is_empty());
/// assert!(usv_engine::vessel::load_vessel(Some("no-such-vessel")).is_err());
/// ```
pub fn load_vessel(name_or_path: Option<&str>) -> Result<Vessel> {
    let name = name_or_path.unwrap_or("gunnerus");
    if PRESETS.contains(&name) {
        return Ok(Vessel::preset(name)?);
    }
    let path = Path::new(name);
    if path.exists() || name.ends_with(".toml") {
        return Vessel::from_toml_file(path).map_err(|source| Error::VesselFile {
            path: path.to_path_buf(),
            source,
        });
    }
    Err(VesselError::UnknownPreset {
        name: format!("{name} (and no such TOML file)"),
        known: PRESETS.join(", "),
    }
    .into())
}

/// The model analysis of `vessel` with the default settings (what `usv analyse` reports).
pub fn analyse_vessel(vessel: Vessel) -> Result<Analysis> {
    let model = Model::new(vessel)?;
    Ok(analyse(&model, &AnalysisConfig::default()))
}
