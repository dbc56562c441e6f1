//! The map as the first panel of a picture: the scale every picture of a map is drawn at
//! (900 px on the map's longer side, at most 4 px per metre), the margin round it, and the
//! axes in map metres.

use usv_lattice::map::OccupancyMap;

use super::svg::{Axes, Svg};
use crate::error::Result;

/// Where a map is drawn in a picture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct MapPanel {
    /// The map's width and height in the picture (px).
    pub(crate) size_px: (f64, f64),
    /// The margin left and above it (px).
    pub(crate) margin_px: f64,
    /// Map metres onto the panel's pixels.
    pub(crate) axes: Axes,
}

impl MapPanel {
    /// The panel of `map`.
    pub(crate) fn of(map: &OccupancyMap) -> Self {
        let (w_m, h_m) = map.size_m();
        let origin = map.origin();
        let scale = (900.0 / w_m.max(h_m)).min(4.0);
        let (w_px, h_px) = (w_m * scale, h_m * scale);
        let margin_px = 60.0;
        Self {
            size_px: (w_px, h_px),
            margin_px,
            axes: Axes::new(
                (margin_px, margin_px, w_px, h_px),
                (origin.x_m, origin.x_m + w_m),
                (origin.y_m, origin.y_m + h_m),
            ),
        }
    }

    /// Embeds `map`'s image in the panel.
    pub(crate) fn draw_map(&self, svg: &mut Svg, map: &OccupancyMap) -> Result<()> {
        let (w, h) = self.size_px;
        svg.png_image(self.margin_px, self.margin_px, w, h, &map.to_png_bytes()?);
        Ok(())
    }
}
