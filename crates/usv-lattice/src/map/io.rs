//! Reading maps from files and bytes (ROS map_server YAML, PNG/PGM images) and writing them.

use std::path::{Path, PathBuf};

use super::{
    Interpretation, LoadOptions, MAX_IMAGE_FILE_BYTES, MapError, OccupancyMap, Origin, RosMapYaml,
    cancelled_in, check_interpretation, check_origin, check_resolution, image,
    read_capped_cancellable,
};

impl OccupancyMap {
    /// Reads a ROS map_server YAML file and the image it names (relative to the YAML file's
    /// folder unless absolute), with the default [`LoadOptions`].
    pub fn load_ros_yaml(path: impl AsRef<Path>) -> Result<Self, MapError> {
        Self::load_ros_yaml_with(path, &LoadOptions::default())
    }

    /// As [`Self::load_ros_yaml`], with explicit options (among them the cancel flag,
    /// polled through the image and the cost image).
    pub fn load_ros_yaml_with(
        path: impl AsRef<Path>,
        options: &LoadOptions,
    ) -> Result<Self, MapError> {
        let path = path.as_ref();
        cancelled_in(path, options.cancel)?;
        let meta = RosMapYaml::load(path)?;
        let image = meta.image_path(path);
        if !image.exists() {
            return Err(MapError::MissingImage {
                yaml: path.to_path_buf(),
                image,
            });
        }
        let mut map = Self::from_image_with(
            &image,
            meta.resolution,
            meta.origin,
            &meta.interpretation,
            options,
        )?;
        map.set_georeference(meta.georeference);
        match meta.cost_image_path(path) {
            None => Ok(map),
            Some(costs) if !costs.exists() => Err(MapError::MissingImage {
                yaml: path.to_path_buf(),
                image: costs,
            }),
            Some(costs) => map.with_cost_image(costs, options),
        }
    }

    /// Reads a plain PNG or PGM image as a map with the given resolution and origin, the
    /// default [`Interpretation`] (trinary, thresholds 0.65 / 0.196) and [`LoadOptions`].
    pub fn from_image(
        path: impl AsRef<Path>,
        resolution_m: f64,
        origin: Origin,
    ) -> Result<Self, MapError> {
        Self::from_image_with(
            path,
            resolution_m,
            origin,
            &Interpretation::default(),
            &LoadOptions::default(),
        )
    }

    /// Reads a PNG or PGM image as a map, with explicit interpretation and options.
    pub fn from_image_with(
        path: impl AsRef<Path>,
        resolution_m: f64,
        origin: Origin,
        interpretation: &Interpretation,
        options: &LoadOptions,
    ) -> Result<Self, MapError> {
        let path = path.as_ref();
        check_resolution(path, resolution_m)?;
        check_origin(path, origin)?;
        check_interpretation(path, interpretation)?;
        let bytes = read_capped_cancellable(path, MAX_IMAGE_FILE_BYTES, options.cancel)?;
        Self::from_image_bytes(&bytes, path, resolution_m, origin, interpretation, options)
    }

    /// Decodes PNG or PGM bytes (told apart by their magic numbers) as a map. `name` is
    /// only used in errors.
    pub fn from_image_bytes(
        bytes: &[u8],
        name: &Path,
        resolution_m: f64,
        origin: Origin,
        interpretation: &Interpretation,
        options: &LoadOptions,
    ) -> Result<Self, MapError> {
        check_resolution(name, resolution_m)?;
        check_origin(name, origin)?;
        check_interpretation(name, interpretation)?;
        let decoded = image::decode(bytes, name, interpretation, options)?;
        // each pass over the cells below polls once a row
        let cancelled = |_| MapError::Cancelled {
            path: name.to_path_buf(),
        };
        let mut map = Self::build_cancellable(
            decoded.width,
            decoded.height,
            resolution_m,
            origin,
            (decoded.cells, decoded.values),
            options.unknown_is_occupied,
            options.cancel,
        )
        .map_err(cancelled)?;
        // Scale and raw maps are graded: their values become Nav2 costs.
        map.costs_from_ros_values_cancellable(options.cancel)
            .map_err(cancelled)?;
        cancelled_in(name, options.cancel)?;
        Ok(map)
    }

    /// The map as an 8-bit grey PNG in ROS map_saver's levels (0 occupied, 254 free,
    /// 205 unknown), image row 0 = the north row. Deterministic.
    pub fn to_png_bytes(&self) -> Result<Vec<u8>, MapError> {
        image::encode_png(self)
    }

    /// Writes the map as a ROS map: `yaml_path` and a PNG beside it with the same stem
    /// (trinary, thresholds 0.65 / 0.196, negate 0), and for a map with a cost layer its
    /// costs as `STEM.cost.png` (the `cost_image` key), and for a georeferenced map its
    /// `crs` and `crs_offset`. Deterministic.
    pub fn save_ros_yaml(&self, yaml_path: impl AsRef<Path>) -> Result<(), MapError> {
        let yaml_path = yaml_path.as_ref();
        let write = |path: &Path, bytes: Vec<u8>| {
            std::fs::write(path, bytes).map_err(|source| MapError::Io {
                path: path.to_path_buf(),
                source,
            })
        };
        let name = |path: &Path| -> PathBuf {
            path.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default()
                .into()
        };
        let png_path = yaml_path.with_extension("png");
        write(&png_path, self.to_png_bytes()?)?;
        let cost_image = match &self.costs {
            Some(costs) => {
                let cost_path = yaml_path.with_extension("cost.png");
                write(&cost_path, image::encode_grey_png(self, costs)?)?;
                Some(name(&cost_path))
            }
            None => None,
        };
        let yaml = RosMapYaml {
            image: name(&png_path),
            resolution: self.resolution,
            origin: self.origin,
            interpretation: Interpretation::default(),
            cost_image,
            georeference: self.georeference,
        }
        .to_yaml_string();
        std::fs::write(yaml_path, yaml).map_err(|source| MapError::Io {
            path: yaml_path.to_path_buf(),
            source,
        })
    }
}
