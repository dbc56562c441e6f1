//! The thesis' APF / lattice test scene as data: its seven obstacle polygons and the APF
//! start and goal, in the image coordinates of its code (x = column, y = row downwards, a
//! 500 × 500 canvas at 1 m per pixel). The bundled `thesis_scene` map is drawn from these
//! polygons; the potential-field planner reads them as polygons.

/// The thesis' APF test scene, in image coordinates (x = column, y = row downwards) on a
/// 500 × 500 canvas. Provenance: skaihoj/masters-thesis, `APF test/APF_v2.py` (the active
/// obstacle list), as collected in the project's reference `thesis_apf_obstacles.json`.
pub const THESIS_POLYGONS_IMAGE: [&[(f64, f64)]; 7] = [
    &[(64.0, 2.0), (70.0, 47.0), (145.0, 48.0), (152.0, 4.0)],
    &[(219.0, 56.0), (290.0, 63.0), (291.0, 128.0), (218.0, 128.0)],
    &[
        (497.0, 208.0),
        (404.0, 199.0),
        (422.0, 178.0),
        (374.0, 148.0),
        (342.0, 194.0),
        (225.0, 200.0),
        (224.0, 256.0),
        (301.0, 259.0),
        (345.0, 285.0),
        (358.0, 267.0),
        (497.0, 279.0),
    ],
    &[
        (499.0, 412.0),
        (392.0, 412.0),
        (387.0, 496.0),
        (497.0, 499.0),
    ],
    &[
        (323.0, 376.0),
        (219.0, 382.0),
        (221.0, 329.0),
        (322.0, 326.0),
    ],
    &[(127.0, 355.0), (78.0, 352.0), (76.0, 278.0), (125.0, 280.0)],
    &[
        (154.0, 176.0),
        (104.0, 179.0),
        (97.0, 115.0),
        (152.0, 109.0),
    ],
];

/// The thesis' APF start in image coordinates (where its APF gets stuck in a local
/// minimum): (400, 350).
pub const THESIS_APF_START_IMAGE: (f64, f64) = (400.0, 350.0);
/// The thesis' APF goal in image coordinates: (300, 50).
pub const THESIS_APF_GOAL_IMAGE: (f64, f64) = (300.0, 50.0);

/// Image (column, row-down) to map coordinates at 1 m per pixel: y_map = 500 − y_image.
pub fn thesis_image_to_map(p: (f64, f64)) -> (f64, f64) {
    (p.0, 500.0 - p.1)
}
