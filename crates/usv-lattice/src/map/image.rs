//! Bitmaps: PGM (P5 binary, P2 plain) by hand, PNG with the `png` crate; pixels to
//! occupancy as ROS map_server does (see the module documentation of [`super`]).

use std::path::Path;

use super::{
    Interpretation, LoadOptions, MapError, MapMode, Occupancy, OccupancyMap, cancelled_in,
};
use crate::cancel::Cancel;

/// A decoded map image, rows already flipped (row 0 = south).
pub(crate) struct Decoded {
    pub width: u32,
    pub height: u32,
    pub cells: Vec<Occupancy>,
    pub values: Option<Vec<i8>>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum PixelKind {
    Gray,
    GrayAlpha,
    Rgb,
    Rgba,
}

impl PixelKind {
    fn channels(self) -> usize {
        match self {
            PixelKind::Gray => 1,
            PixelKind::GrayAlpha => 2,
            PixelKind::Rgb => 3,
            PixelKind::Rgba => 4,
        }
    }
}

/// Pixel to (class, ROS value) through a table indexed by the channel sum map_server forms.
struct Classifier {
    kind: PixelKind,
    mode: MapMode,
    /// Whether alpha is averaged in (trinary with an alpha channel).
    alpha_in_avg: bool,
    table: Vec<(Occupancy, i8)>,
}

impl Classifier {
    fn new(kind: PixelKind, interp: &Interpretation) -> Self {
        let has_alpha = matches!(kind, PixelKind::GrayAlpha | PixelKind::Rgba);
        let alpha_in_avg = has_alpha && interp.mode == MapMode::Trinary;
        // Channels map_server averages: grey is RGB to it (SDL expands grey + alpha to RGBA).
        let n: u32 = match (kind, alpha_in_avg) {
            (PixelKind::Gray, _) => 1,
            (PixelKind::GrayAlpha | PixelKind::Rgba, true) => 4,
            _ => 3,
        };
        let table = (0..=255 * n)
            .map(|sum| classify(sum as f64 / n as f64, interp))
            .collect();
        Classifier {
            kind,
            mode: interp.mode,
            alpha_in_avg,
            table,
        }
    }

    #[inline]
    fn pixel(&self, px: &[u8]) -> (Occupancy, i8) {
        let (sum, alpha) = match self.kind {
            PixelKind::Gray => (px[0] as u32, 255),
            PixelKind::GrayAlpha => {
                let g = px[0] as u32;
                if self.alpha_in_avg {
                    (3 * g + px[1] as u32, px[1])
                } else {
                    (3 * g, px[1])
                }
            }
            PixelKind::Rgb => (px[0] as u32 + px[1] as u32 + px[2] as u32, 255),
            PixelKind::Rgba => {
                let s = px[0] as u32 + px[1] as u32 + px[2] as u32;
                if self.alpha_in_avg {
                    (s + px[3] as u32, px[3])
                } else {
                    (s, px[3])
                }
            }
        };
        let (class, value) = self.table[sum as usize];
        if self.mode == MapMode::Scale && alpha == 0 && class == Occupancy::Unknown {
            (Occupancy::Unknown, -1)
        } else {
            (class, value)
        }
    }
}

/// map_server's decision for a colour average (before negation).
fn classify(color_avg: f64, interp: &Interpretation) -> (Occupancy, i8) {
    let avg = if interp.negate {
        255.0 - color_avg
    } else {
        color_avg
    };
    if interp.mode == MapMode::Raw {
        // map_server: `value = color_avg` into an unsigned char, stored in the int8 grid.
        let v = avg as u8;
        let class = if v <= 100 {
            let p = v as f64 / 100.0;
            if p > interp.occupied_thresh {
                Occupancy::Occupied
            } else if p < interp.free_thresh {
                Occupancy::Free
            } else {
                Occupancy::Unknown
            }
        } else {
            Occupancy::Unknown
        };
        return (class, v as i8);
    }
    let occ = (255.0 - avg) / 255.0;
    if occ > interp.occupied_thresh {
        (Occupancy::Occupied, 100)
    } else if occ < interp.free_thresh {
        (Occupancy::Free, 0)
    } else if interp.mode == MapMode::Trinary {
        (Occupancy::Unknown, -1)
    } else {
        let ratio = (occ - interp.free_thresh) / (interp.occupied_thresh - interp.free_thresh);
        (Occupancy::Unknown, (1.0 + 98.0 * ratio) as u8 as i8)
    }
}

fn check_size(path: &Path, w: u64, h: u64, options: &LoadOptions) -> Result<(), MapError> {
    let max_side = options.max_side as u64;
    if w == 0 || h == 0 || w > max_side || h > max_side || w * h > options.max_cells as u64 {
        return Err(MapError::BadImageSize {
            path: path.to_path_buf(),
            width: w,
            height: h,
            max_side: options.max_side,
            max_cells: options.max_cells,
        });
    }
    Ok(())
}

/// Collects classified rows in image order, then flips them; polls the cancel flag once
/// a row.
struct Sink<'a> {
    classifier: Classifier,
    width: usize,
    cells: Vec<Occupancy>,
    values: Option<Vec<i8>>,
    rows: usize,
    path: &'a Path,
    cancel: Cancel<'a>,
}

impl<'a> Sink<'a> {
    fn new(
        kind: PixelKind,
        interp: &Interpretation,
        width: usize,
        path: &'a Path,
        cancel: Cancel<'a>,
    ) -> Self {
        Sink {
            classifier: Classifier::new(kind, interp),
            width,
            cells: Vec::new(),
            values: (interp.mode != MapMode::Trinary).then(Vec::new),
            rows: 0,
            path,
            cancel,
        }
    }

    /// One image row of 8-bit samples, `channels × width` bytes; `Cancelled` if the flag
    /// is raised.
    fn row(&mut self, data: &[u8]) -> Result<(), MapError> {
        cancelled_in(self.path, self.cancel)?;
        let ch = self.classifier.kind.channels();
        self.cells.reserve(self.width);
        if let Some(v) = &mut self.values {
            v.reserve(self.width);
        }
        for px in data.chunks_exact(ch).take(self.width) {
            let (c, v) = self.classifier.pixel(px);
            self.cells.push(c);
            if let Some(vals) = &mut self.values {
                vals.push(v);
            }
        }
        self.rows += 1;
        Ok(())
    }

    fn finish(mut self, width: u32, height: u32) -> Result<Decoded, MapError> {
        cancelled_in(self.path, self.cancel)?;
        let w = self.width;
        let cancelled = |_| MapError::Cancelled {
            path: self.path.to_path_buf(),
        };
        flip_rows_cancellable(&mut self.cells, w, self.cancel).map_err(cancelled)?;
        if let Some(v) = &mut self.values {
            flip_rows_cancellable(v, w, self.cancel).map_err(cancelled)?;
        }
        Ok(Decoded {
            width,
            height,
            cells: self.cells,
            values: self.values,
        })
    }
}

#[cfg(test)]
fn flip_rows<T>(data: &mut [T], w: usize) {
    crate::cancel::never(flip_rows_cancellable(data, w, Cancel::NEVER));
}

/// Puts the rows in the reverse order, polling `cancel` once per pair of rows swapped.
fn flip_rows_cancellable<T>(
    data: &mut [T],
    w: usize,
    cancel: Cancel<'_>,
) -> Result<(), crate::cancel::Cancelled> {
    let h = data.len() / w.max(1);
    for r in 0..h / 2 {
        cancel.check()?;
        let (top, bottom) = data.split_at_mut((h - 1 - r) * w);
        top[r * w..(r + 1) * w].swap_with_slice(&mut bottom[..w]);
    }
    Ok(())
}

const PNG_SIGNATURE: [u8; 8] = [137, 80, 78, 71, 13, 10, 26, 10];

/// Decodes a PNG or PGM image (by magic number).
pub(crate) fn decode(
    bytes: &[u8],
    path: &Path,
    interp: &Interpretation,
    options: &LoadOptions,
) -> Result<Decoded, MapError> {
    if bytes.starts_with(&PNG_SIGNATURE) {
        decode_png(bytes, path, interp, options)
    } else if bytes.starts_with(b"P5") || bytes.starts_with(b"P2") {
        decode_pgm(bytes, path, interp, options)
    } else {
        Err(MapError::UnsupportedImage {
            path: path.to_path_buf(),
            reason: "not a PNG or a PGM (P5/P2) file".into(),
        })
    }
}

fn decode_png(
    bytes: &[u8],
    path: &Path,
    interp: &Interpretation,
    options: &LoadOptions,
) -> Result<Decoded, MapError> {
    let png_err = |source| MapError::Png {
        path: path.to_path_buf(),
        source,
    };
    let mut decoder =
        png::Decoder::new_with_limits(std::io::Cursor::new(bytes), png::Limits { bytes: 64 << 20 });
    decoder.set_transformations(png::Transformations::normalize_to_color8());
    let header = decoder.read_header_info().map_err(png_err)?;
    let (w, h) = (header.width, header.height);
    check_size(path, w as u64, h as u64, options)?;
    let interlaced = header.interlaced;
    let mut reader = decoder.read_info().map_err(png_err)?;
    // the png crate's palette expansion slices the palette in whole RGB entries and
    // panics on a PLTE chunk whose length is not a multiple of 3 (found by fuzzing)
    if let Some(palette) = &reader.info().palette
        && palette.len() % 3 != 0
    {
        return Err(MapError::UnsupportedImage {
            path: path.to_path_buf(),
            reason: format!(
                "palette (PLTE) of {} bytes is not a whole number of RGB entries",
                palette.len()
            ),
        });
    }
    let kind = match reader.output_color_type().0 {
        png::ColorType::Grayscale => PixelKind::Gray,
        png::ColorType::GrayscaleAlpha => PixelKind::GrayAlpha,
        png::ColorType::Rgb => PixelKind::Rgb,
        png::ColorType::Rgba => PixelKind::Rgba,
        png::ColorType::Indexed => {
            return Err(MapError::UnsupportedImage {
                path: path.to_path_buf(),
                reason: "indexed colour was not expanded".into(),
            });
        }
    };
    let width = w as usize;
    let line = width * kind.channels();
    let mut sink = Sink::new(kind, interp, width, path, options.cancel);
    if interlaced {
        // Adam7 needs the whole frame; bound the buffer.
        let size = reader.output_buffer_size().unwrap_or(usize::MAX);
        if size > 256 << 20 {
            return Err(MapError::UnsupportedImage {
                path: path.to_path_buf(),
                reason: format!("interlaced PNG of {size} bytes is above the 256 MiB limit"),
            });
        }
        // Adam7 rows come pass by pass (the png crate's `next_frame` decodes them all in
        // one call): each is polled, then put in place as `next_frame` would.
        let stride = reader
            .output_line_size(w)
            .ok_or(MapError::UnsupportedImage {
                path: path.to_path_buf(),
                reason: "row size overflows".into(),
            })?;
        let bits_per_pixel = (kind.channels() * 8) as u8;
        let mut buf = vec![0u8; size];
        loop {
            cancelled_in(path, options.cancel)?;
            let Some(row) = reader.next_interlaced_row().map_err(png_err)? else {
                break;
            };
            if let png::InterlaceInfo::Adam7(pass) = row.interlace() {
                png::expand_interlaced_row(&mut buf, stride, row.data(), pass, bits_per_pixel);
            }
        }
        for r in 0..h as usize {
            let start = r * stride;
            let row = buf.get(start..start + line).ok_or(MapError::Truncated {
                path: path.to_path_buf(),
                expected: line * h as usize,
                actual: buf.len(),
            })?;
            sink.row(row)?;
        }
    } else {
        while sink.rows < h as usize {
            match reader.next_row().map_err(png_err)? {
                Some(row) => {
                    let data = row.data();
                    if data.len() < line {
                        return Err(MapError::Truncated {
                            path: path.to_path_buf(),
                            expected: line,
                            actual: data.len(),
                        });
                    }
                    sink.row(data)?;
                }
                None => {
                    return Err(MapError::Truncated {
                        path: path.to_path_buf(),
                        expected: line * h as usize,
                        actual: line * sink.rows,
                    });
                }
            }
        }
    }
    sink.finish(w, h)
}

/// A cursor over PGM text: whitespace and `#` comments between tokens.
struct PgmCursor<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl PgmCursor<'_> {
    fn skip_space_and_comments(&mut self) {
        while self.pos < self.bytes.len() {
            let b = self.bytes[self.pos];
            if b == b'#' {
                while self.pos < self.bytes.len()
                    && self.bytes[self.pos] != b'\n'
                    && self.bytes[self.pos] != b'\r'
                {
                    self.pos += 1;
                }
            } else if b.is_ascii_whitespace() {
                self.pos += 1;
            } else {
                break;
            }
        }
    }

    /// A decimal number (saturating above u32::MAX), or None if there is none here.
    fn number(&mut self) -> Option<u64> {
        self.skip_space_and_comments();
        let start = self.pos;
        let mut v: u64 = 0;
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_digit() {
            v = (v * 10 + (self.bytes[self.pos] - b'0') as u64).min(u32::MAX as u64 + 1);
            self.pos += 1;
        }
        // A number must end at whitespace, a comment or the end.
        if self.pos == start
            || (self.pos < self.bytes.len()
                && !self.bytes[self.pos].is_ascii_whitespace()
                && self.bytes[self.pos] != b'#')
        {
            return None;
        }
        Some(v)
    }
}

fn decode_pgm(
    bytes: &[u8],
    path: &Path,
    interp: &Interpretation,
    options: &LoadOptions,
) -> Result<Decoded, MapError> {
    let bad = |field: &'static str, reason: &str| MapError::BadHeader {
        path: path.to_path_buf(),
        field,
        reason: reason.to_string(),
    };
    let plain = bytes.starts_with(b"P2");
    let mut cur = PgmCursor { bytes, pos: 2 };
    if !bytes
        .get(2)
        .is_some_and(|b| b.is_ascii_whitespace() || *b == b'#')
    {
        return Err(bad("magic", "P5/P2 must be followed by whitespace"));
    }
    let w = cur
        .number()
        .ok_or_else(|| bad("width", "missing or not a number"))?;
    let h = cur
        .number()
        .ok_or_else(|| bad("height", "missing or not a number"))?;
    let maxval = cur
        .number()
        .ok_or_else(|| bad("maxval", "missing or not a number"))?;
    if maxval == 0 || maxval > 65535 {
        return Err(bad("maxval", &format!("{maxval} is outside 1..=65535")));
    }
    check_size(path, w, h, options)?;
    let (w, h, maxval) = (w as usize, h as usize, maxval as u32);
    let n = w * h;
    let scale = |v: u32| -> u8 {
        if maxval == 255 {
            v as u8
        } else {
            ((v * 255 + maxval / 2) / maxval) as u8
        }
    };
    let bad_sample = |index: usize, value: u32| MapError::BadSample {
        path: path.to_path_buf(),
        index,
        value,
        maxval,
    };
    let mut sink = Sink::new(PixelKind::Gray, interp, w, path, options.cancel);
    let mut row = Vec::with_capacity(w);
    if plain {
        let mut count = 0usize;
        while count < n {
            let Some(v) = cur.number() else {
                cur.skip_space_and_comments();
                if cur.pos >= bytes.len() {
                    return Err(MapError::Truncated {
                        path: path.to_path_buf(),
                        expected: n,
                        actual: count,
                    });
                }
                return Err(bad("raster", "plain PGM sample is not a number"));
            };
            if v > maxval as u64 {
                return Err(bad_sample(count, v.min(u32::MAX as u64) as u32));
            }
            row.push(scale(v as u32));
            count += 1;
            if row.len() == w {
                sink.row(&row)?;
                row.clear();
            }
        }
    } else {
        // Exactly one whitespace byte separates maxval from the raster.
        if cur.pos >= bytes.len() {
            return Err(MapError::Truncated {
                path: path.to_path_buf(),
                expected: n,
                actual: 0,
            });
        }
        if !bytes[cur.pos].is_ascii_whitespace() {
            return Err(bad(
                "maxval",
                "must be followed by a single whitespace byte",
            ));
        }
        let start = cur.pos + 1;
        let bps = if maxval < 256 { 1 } else { 2 };
        let expected = n * bps;
        let actual = bytes.len().saturating_sub(start);
        if actual < expected {
            return Err(MapError::Truncated {
                path: path.to_path_buf(),
                expected,
                actual,
            });
        }
        let raster = &bytes[start..start + expected];
        for (r, line) in raster.chunks_exact(w * bps).enumerate() {
            row.clear();
            for (c, s) in line.chunks_exact(bps).enumerate() {
                let v = if bps == 1 {
                    s[0] as u32
                } else {
                    u16::from_be_bytes([s[0], s[1]]) as u32
                };
                if v > maxval {
                    return Err(bad_sample(r * w + c, v));
                }
                row.push(scale(v));
            }
            sink.row(&row)?;
        }
    }
    sink.finish(w as u32, h as u32)
}

/// The map as 8-bit grey PNG in map_saver levels, north row first.
pub(crate) fn encode_png(map: &OccupancyMap) -> Result<Vec<u8>, MapError> {
    let grey: Vec<u8> = map.cells().iter().map(|c| c.map_saver_grey()).collect();
    encode_grey_png(map, &grey)
}

/// An 8-bit grey PNG of one byte per cell (row-major from the south), image row 0 north.
pub(crate) fn encode_grey_png(map: &OccupancyMap, grey: &[u8]) -> Result<Vec<u8>, MapError> {
    let name = Path::new("<png>");
    let enc_err = |source| MapError::PngEncode {
        path: name.to_path_buf(),
        source,
    };
    let (w, h) = (map.width() as usize, map.height() as usize);
    let mut pixels = Vec::with_capacity(w * h);
    for row in (0..h).rev() {
        pixels.extend_from_slice(&grey[row * w..(row + 1) * w]);
    }
    let mut out = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut out, map.width(), map.height());
        encoder.set_color(png::ColorType::Grayscale);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_compression(png::Compression::High);
        let mut writer = encoder.write_header().map_err(enc_err)?;
        writer.write_image_data(&pixels).map_err(enc_err)?;
        writer.finish().map_err(enc_err)?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classify_follows_map_server() {
        let i = Interpretation::default();
        assert_eq!(classify(0.0, &i), (Occupancy::Occupied, 100));
        assert_eq!(classify(254.0, &i), (Occupancy::Free, 0));
        assert_eq!(classify(205.0, &i), (Occupancy::Unknown, -1));
        let neg = Interpretation { negate: true, ..i };
        assert_eq!(classify(0.0, &neg), (Occupancy::Free, 0));
        assert_eq!(classify(255.0, &neg), (Occupancy::Occupied, 100));
        let raw = Interpretation {
            mode: MapMode::Raw,
            ..i
        };
        assert_eq!(classify(0.0, &raw), (Occupancy::Free, 0));
        assert_eq!(classify(100.0, &raw), (Occupancy::Occupied, 100));
        assert_eq!(classify(255.0, &raw), (Occupancy::Unknown, -1));
        assert_eq!(classify(150.0, &raw).0, Occupancy::Unknown);
        let scale = Interpretation {
            mode: MapMode::Scale,
            ..i
        };
        // p = 0.5: ratio (0.5 - 0.196) / (0.65 - 0.196) = 0.6696 → 1 + 65.6 → 66.
        let (c, v) = classify(127.5, &scale);
        assert_eq!((c, v), (Occupancy::Unknown, 66));
    }

    /// Found by the `png` fuzz target: an indexed image whose PLTE chunk holds 10 bytes
    /// made the png crate's palette expansion panic; it is a typed error now.
    #[test]
    fn a_palette_of_partial_rgb_entries_is_refused_not_a_panic() {
        // the target's first byte picks the interpretation; the image follows
        let input =
            include_bytes!("../../../../fuzz/regressions/png/plte-not-whole-rgb-entries.png");
        let err = decode_png(
            &input[1..],
            Path::new("crash.png"),
            &Interpretation::default(),
            &LoadOptions::default(),
        )
        .err()
        .expect("refused");
        assert!(
            matches!(&err, MapError::UnsupportedImage { reason, .. } if reason.contains("palette")),
            "{err}"
        );
    }

    #[test]
    fn flip() {
        let mut v = vec![1, 2, 3, 4, 5, 6];
        flip_rows(&mut v, 2);
        assert_eq!(v, vec![5, 6, 3, 4, 1, 2]);
    }
}
