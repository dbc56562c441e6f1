//! The vessel operations both faces offer: naming a vessel (a preset or a TOML file) and
//! analysing its model.

use std::path::Path;

use usv_dynamics::analysis::{Analysis, AnalysisConfig, analyse};
use usv_dynamics::model::Model;
use usv_dynamics::vessel::{Vessel, VesselError};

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
    Vessel::load(name).map_err(|source| match source {
        VesselError::UnknownVessel { .. } | VesselError::UnknownPreset { .. } => {
            Error::Vessel(source)
        }
        source => Error::VesselFile {
            path: Path::new(name).to_path_buf(),
            source,
        },
    })
}

/// The model analysis of `vessel` with the default settings (what `usv analyse` reports).
pub fn analyse_vessel(vessel: Vessel) -> Result<Analysis> {
    let model = Model::new(vessel)?;
    Ok(analyse(&model, &AnalysisConfig::default()))
}
