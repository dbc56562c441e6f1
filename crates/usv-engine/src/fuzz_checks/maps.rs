//! The checks of the map readers: ROS map YAML, PNG and PGM images.

use std::path::Path;

use usv_lattice::map::{Interpretation, LoadOptions, MapMode, OccupancyMap, Origin, RosMapYaml};

/// ROS map YAML text: parse; a file that parses is written ([`RosMapYaml::to_yaml_string`],
/// what `save_ros_yaml` writes) and parses back to the same contents.
pub fn ros_yaml(data: &[u8]) {
    let text = String::from_utf8_lossy(data);
    let path = Path::new("fuzz.yaml");
    let Ok(meta) = RosMapYaml::parse(&text, path) else {
        return;
    };
    let written = meta.to_yaml_string();
    let back = RosMapYaml::parse(&written, path)
        .unwrap_or_else(|e| panic!("written map YAML {written:?} does not parse: {e}"));
    assert_eq!(back, meta, "parse(write(yaml)) != yaml: {written:?}");
}

/// An image map: byte 0 chooses how it is read (bits 0–1 the mode, bit 2 negate, bit 3
/// unknown cells free), the rest is the file (at most 2¹⁸ cells, 4096 a side). A map that decodes is written as PNG
/// ([`OccupancyMap::to_png_bytes`]) and reads back with the same size and cells.
fn image(data: &[u8]) {
    let Some((&how, file)) = data.split_first() else {
        return;
    };
    let interpretation = Interpretation {
        negate: how & 4 != 0,
        mode: match how & 3 {
            0 | 3 => MapMode::Trinary,
            1 => MapMode::Scale,
            _ => MapMode::Raw,
        },
        ..Interpretation::default()
    };
    // Smaller size limits than the defaults (20 000 a side, 10⁸ cells), so that each input
    // decodes and re-encodes in about a millisecond: the code paths are the same, and the
    // size check itself is exercised at this limit.
    let options = LoadOptions {
        unknown_is_occupied: how & 8 == 0,
        max_side: 4096,
        max_cells: 1 << 18,
        ..LoadOptions::default()
    };
    let name = Path::new("fuzz-image");
    let Ok(map) = OccupancyMap::from_image_bytes(
        file,
        name,
        0.5,
        Origin::default(),
        &interpretation,
        &options,
    ) else {
        return;
    };
    assert_eq!(
        map.cells().len(),
        map.width() as usize * map.height() as usize
    );
    let png = map.to_png_bytes().expect("a decoded map encodes as PNG");
    let back = OccupancyMap::from_image_bytes(
        &png,
        name,
        0.5,
        Origin::default(),
        &Interpretation::default(),
        &options,
    )
    .expect("a written PNG map reads back");
    assert_eq!((back.width(), back.height()), (map.width(), map.height()));
    assert_eq!(
        back.cells(),
        map.cells(),
        "read(write_png(map)) cells differ"
    );
}

/// PNG map image (byte 0: the interpretation, see [`image`]): decode, then the PNG round
/// trip.
pub fn png(data: &[u8]) {
    image(data);
}

/// PGM map image (P5 binary or P2 plain; byte 0: the interpretation): decode, then the PNG
/// round trip.
pub fn pgm(data: &[u8]) {
    image(data);
}
