//! A tiny dependency-free SVG writer: axes with ticks, polylines, polygons and text.
//!
//! ```
//! use usv_engine::output::svg::{Axes, Style, Svg};
//! let mut svg = Svg::new(400.0, 300.0);
//! let axes = Axes::new((50.0, 20.0, 330.0, 240.0), (0.0, 10.0), (0.0, 1.0));
//! axes.draw(&mut svg, "speed (m/s)", "rate (rad/s)");
//! svg.polyline(&axes.map(&[(0.0, 0.0), (10.0, 1.0)]), &Style::stroke("#1f77b4", 2.0));
//! let text = svg.finish();
//! assert!(text.starts_with("<svg") && text.contains("<polyline"));
//! ```

use std::fmt::Write as _;

/// Stroke and fill of a shape.
#[derive(Debug, Clone, PartialEq)]
pub struct Style {
    /// Outline colour (any SVG colour: `#rrggbb`, a name, `rgba(...)`, or `none`).
    pub stroke: String,
    /// Outline width (pixels).
    pub stroke_width: f64,
    /// Fill colour; `None`: not filled.
    pub fill: Option<String>,
    /// An SVG dash array such as "4 3".
    pub dash: Option<String>,
}

impl Style {
    /// A plain stroke.
    pub fn stroke(color: &str, width: f64) -> Self {
        Self {
            stroke: color.to_string(),
            stroke_width: width,
            fill: None,
            dash: None,
        }
    }

    /// A dashed stroke.
    pub fn dashed(color: &str, width: f64, dash: &str) -> Self {
        Self {
            dash: Some(dash.to_string()),
            ..Self::stroke(color, width)
        }
    }

    /// A filled shape with an outline.
    pub fn filled(fill: &str, stroke: &str, width: f64) -> Self {
        Self {
            fill: Some(fill.to_string()),
            ..Self::stroke(stroke, width)
        }
    }

    fn attrs(&self) -> String {
        let mut s = format!(
            r#"stroke="{}" stroke-width="{}" fill="{}""#,
            escape(&self.stroke),
            self.stroke_width,
            self.fill.as_deref().map_or("none".to_string(), escape)
        );
        if let Some(d) = &self.dash {
            let _ = write!(s, r#" stroke-dasharray="{}""#, escape(d));
        }
        s
    }
}

/// Horizontal text alignment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// The text starts at its position (left-aligned).
    Start,
    /// The text is centred on its position.
    Middle,
    /// The text ends at its position (right-aligned).
    End,
}

/// Size, alignment, colour and rotation of a text.
#[derive(Debug, Clone, PartialEq)]
pub struct TextStyle {
    /// Font size (pixels).
    pub size: f64,
    /// Horizontal alignment about the position.
    pub anchor: Anchor,
    /// Text colour (any SVG colour).
    pub color: String,
    /// Rotation about the anchor point (degrees, clockwise).
    pub rotate_deg: f64,
}

impl TextStyle {
    /// Black text of `size` pixels, left-aligned.
    pub fn new(size: f64) -> Self {
        Self {
            size,
            anchor: Anchor::Start,
            color: "#000".to_string(),
            rotate_deg: 0.0,
        }
    }

    /// The same style with another alignment.
    pub fn anchor(mut self, anchor: Anchor) -> Self {
        self.anchor = anchor;
        self
    }

    /// The same style in another colour.
    pub fn color(mut self, color: &str) -> Self {
        self.color = color.to_string();
        self
    }

    /// The same style rotated by `deg` degrees clockwise about the anchor point (-90:
    /// reading upwards, as a y-axis title).
    pub fn rotate(mut self, deg: f64) -> Self {
        self.rotate_deg = deg;
        self
    }
}

/// An SVG document being written.
#[derive(Debug, Clone)]
pub struct Svg {
    width: f64,
    height: f64,
    body: String,
    /// Clip paths defined so far (their ids are `clip0`, `clip1`, ...).
    clips: usize,
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn points(p: &[(f64, f64)]) -> String {
    let mut s = String::new();
    for (i, (x, y)) in p
        .iter()
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .enumerate()
    {
        if i > 0 {
            s.push(' ');
        }
        let _ = write!(s, "{x:.2},{y:.2}");
    }
    s
}

impl Svg {
    /// An empty document of `width` × `height` pixels with a white background.
    pub fn new(width: f64, height: f64) -> Self {
        let mut s = Self {
            width,
            height,
            body: String::new(),
            clips: 0,
        };
        s.rect(
            0.0,
            0.0,
            width,
            height,
            &Style::filled("white", "none", 0.0),
        );
        s
    }

    /// A rectangle.
    pub fn rect(&mut self, x: f64, y: f64, w: f64, h: f64, style: &Style) {
        let _ = writeln!(
            self.body,
            r#"<rect x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}" {}/>"#,
            style.attrs()
        );
    }

    /// Opens a group whose content is clipped to the pixel rectangle `(x, y, w, h)` (what
    /// lies outside is not drawn); close it with [`Self::end_group`].
    ///
    /// ```
    /// use usv_engine::output::svg::{Style, Svg};
    /// let mut svg = Svg::new(100.0, 100.0);
    /// svg.begin_clip((10.0, 10.0, 80.0, 80.0));
    /// svg.line(0.0, 0.0, 100.0, 100.0, &Style::stroke("black", 1.0));
    /// svg.end_group();
    /// let text = svg.finish();
    /// assert!(text.contains(r#"<g clip-path="url(#clip0)">"#) && text.contains("</g>"));
    /// ```
    pub fn begin_clip(&mut self, (x, y, w, h): (f64, f64, f64, f64)) {
        let id = format!("clip{}", self.clips);
        self.clips += 1;
        let _ = writeln!(
            self.body,
            r#"<clipPath id="{id}"><rect x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}"/></clipPath>"#
        );
        let _ = writeln!(self.body, r#"<g clip-path="url(#{id})">"#);
    }

    /// Closes the group of [`Self::begin_clip`].
    pub fn end_group(&mut self) {
        self.body.push_str("</g>\n");
    }

    /// A straight line.
    pub fn line(&mut self, x1: f64, y1: f64, x2: f64, y2: f64, style: &Style) {
        let _ = writeln!(
            self.body,
            r#"<line x1="{x1:.2}" y1="{y1:.2}" x2="{x2:.2}" y2="{y2:.2}" {}/>"#,
            style.attrs()
        );
    }

    /// An open polyline through pixel points (non-finite points are skipped).
    pub fn polyline(&mut self, p: &[(f64, f64)], style: &Style) {
        let _ = writeln!(
            self.body,
            r#"<polyline points="{}" {}/>"#,
            points(p),
            style.attrs()
        );
    }

    /// A closed polygon through pixel points (non-finite points are skipped).
    pub fn polygon(&mut self, p: &[(f64, f64)], style: &Style) {
        let _ = writeln!(
            self.body,
            r#"<polygon points="{}" {}/>"#,
            points(p),
            style.attrs()
        );
    }

    /// A PNG image (its bytes embedded as a data URI) stretched over a pixel rectangle.
    pub fn png_image(&mut self, x: f64, y: f64, w: f64, h: f64, png: &[u8]) {
        use base64::Engine;
        let data = base64::engine::general_purpose::STANDARD.encode(png);
        let _ = writeln!(
            self.body,
            r#"<image x="{x:.2}" y="{y:.2}" width="{w:.2}" height="{h:.2}" preserveAspectRatio="none" style="image-rendering:pixelated" href="data:image/png;base64,{data}"/>"#
        );
    }

    /// A small circle marker.
    pub fn circle(&mut self, x: f64, y: f64, r: f64, style: &Style) {
        let _ = writeln!(
            self.body,
            r#"<circle cx="{x:.2}" cy="{y:.2}" r="{r:.2}" {}/>"#,
            style.attrs()
        );
    }

    /// Text at a pixel position (baseline).
    pub fn text(&mut self, x: f64, y: f64, text: &str, style: &TextStyle) {
        let a = match style.anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let rotate = style.rotate_deg;
        let transform = if rotate != 0.0 {
            format!(r#" transform="rotate({rotate} {x:.2} {y:.2})""#)
        } else {
            String::new()
        };
        let _ = writeln!(
            self.body,
            r#"<text x="{x:.2}" y="{y:.2}" font-family="sans-serif" font-size="{}" text-anchor="{a}" fill="{}"{transform}>{}</text>"#,
            style.size,
            escape(&style.color),
            escape(text)
        );
    }

    /// The finished document.
    pub fn finish(self) -> String {
        format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n{}</svg>\n",
            self.body,
            w = self.width,
            h = self.height
        )
    }
}

/// "Nice" tick values (1, 2, 5 × 10ⁿ) covering [lo, hi] with about `n` ticks.
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || n == 0 {
        return vec![lo];
    }
    let raw = (hi - lo) / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

/// A plot area: a pixel rectangle and the data ranges it shows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axes {
    /// (left, top, width, height) in pixels.
    pub rect: (f64, f64, f64, f64),
    /// The data range shown from left to right edge (data units, low < high).
    pub x_range: (f64, f64),
    /// The data range shown from bottom to top edge (data units, low < high: y points up).
    pub y_range: (f64, f64),
}

impl Axes {
    /// A plot area over pixel `rect` (left, top, width, height) showing `x_range` and
    /// `y_range` (low, high); an empty or reversed range (high ≤ low) becomes
    /// (low, low + 1).
    pub fn new(rect: (f64, f64, f64, f64), x_range: (f64, f64), y_range: (f64, f64)) -> Self {
        let fix = |r: (f64, f64)| if r.1 > r.0 { r } else { (r.0, r.0 + 1.0) };
        Self {
            rect,
            x_range: fix(x_range),
            y_range: fix(y_range),
        }
    }

    /// Data → pixel (x to the right, y up on the page; points outside the ranges map
    /// outside the rectangle, unclipped).
    pub fn to_px(&self, x: f64, y: f64) -> (f64, f64) {
        let (l, t, w, h) = self.rect;
        (
            l + (x - self.x_range.0) / (self.x_range.1 - self.x_range.0) * w,
            t + h - (y - self.y_range.0) / (self.y_range.1 - self.y_range.0) * h,
        )
    }

    /// Maps data points to pixels.
    pub fn map(&self, p: &[(f64, f64)]) -> Vec<(f64, f64)> {
        p.iter().map(|(x, y)| self.to_px(*x, *y)).collect()
    }

    /// Frame, grid, ticks with labels and axis titles.
    pub fn draw(&self, svg: &mut Svg, x_label: &str, y_label: &str) {
        let (l, t, w, h) = self.rect;
        let grid = Style::stroke("#e0e0e0", 1.0);
        for x in nice_ticks(self.x_range.0, self.x_range.1, 6) {
            let (px, _) = self.to_px(x, self.y_range.0);
            svg.line(px, t, px, t + h, &grid);
            svg.text(
                px,
                t + h + 16.0,
                &format_tick(x),
                &TextStyle::new(11.0).anchor(Anchor::Middle).color("#333"),
            );
        }
        for y in nice_ticks(self.y_range.0, self.y_range.1, 5) {
            let (_, py) = self.to_px(self.x_range.0, y);
            svg.line(l, py, l + w, py, &grid);
            svg.text(
                l - 6.0,
                py + 4.0,
                &format_tick(y),
                &TextStyle::new(11.0).anchor(Anchor::End).color("#333"),
            );
        }
        svg.rect(l, t, w, h, &Style::stroke("#333", 1.0));
        svg.text(
            l + w / 2.0,
            t + h + 36.0,
            x_label,
            &TextStyle::new(13.0).anchor(Anchor::Middle).color("#000"),
        );
        svg.text(
            l - 46.0,
            t + h / 2.0,
            y_label,
            &TextStyle::new(13.0)
                .anchor(Anchor::Middle)
                .color("#000")
                .rotate(-90.0),
        );
    }
}

fn format_tick(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_nice_and_cover_the_range() {
        assert_eq!(
            nice_ticks(0.0, 10.0, 5),
            vec![0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
        );
        let t = nice_ticks(0.0, 0.13, 5);
        assert_eq!(t.len(), 3);
        assert!((t[1] - 0.05).abs() < 1e-12 && (t[2] - 0.1).abs() < 1e-12);
    }

    #[test]
    fn text_is_escaped_and_axes_map_corners() {
        let mut s = Svg::new(100.0, 100.0);
        s.text(
            1.0,
            2.0,
            "a < b & \"c\"",
            &TextStyle::new(10.0).anchor(Anchor::Start).color("black"),
        );
        let out = s.finish();
        assert!(out.contains("a &lt; b &amp; &quot;c&quot;"));
        let a = Axes::new((10.0, 10.0, 80.0, 80.0), (0.0, 1.0), (0.0, 2.0));
        assert_eq!(a.to_px(0.0, 0.0), (10.0, 90.0));
        assert_eq!(a.to_px(1.0, 2.0), (90.0, 10.0));
    }
}
