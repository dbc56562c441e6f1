//! Plane geometry the traffic tests need: distances between points, segments and polygons.

/// A point (x east, y north; metres).
pub type Point = (f64, f64);

/// The length of `(x, y)`. Not `f64::hypot`: the search asks this millions of times, and
/// hypot's guard against overflow (which metres on a chart never reach) costs several times
/// a square root.
#[inline]
pub fn norm(x: f64, y: f64) -> f64 {
    (x * x + y * y).sqrt()
}

fn sub(a: Point, b: Point) -> Point {
    (a.0 - b.0, a.1 - b.1)
}

fn dot(a: Point, b: Point) -> f64 {
    a.0 * b.0 + a.1 * b.1
}

fn cross(a: Point, b: Point) -> f64 {
    a.0 * b.1 - a.1 * b.0
}

/// Distance from `p` to the segment `a`–`b`.
pub fn point_segment_distance(p: Point, a: Point, b: Point) -> f64 {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    let t = if len2 > 0.0 {
        (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    let q = (a.0 + t * ab.0, a.1 + t * ab.1);
    norm(p.0 - q.0, p.1 - q.1)
}

fn orientation(a: Point, b: Point, c: Point) -> f64 {
    cross(sub(b, a), sub(c, a))
}

fn segments_intersect(a: Point, b: Point, c: Point, d: Point) -> bool {
    let (d1, d2) = (orientation(c, d, a), orientation(c, d, b));
    let (d3, d4) = (orientation(a, b, c), orientation(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    // Touching or collinear cases are caught by the zero point-segment distance below.
    false
}

/// Distance between the segments `a`–`b` and `c`–`d` (0 when they cross).
pub fn segment_segment_distance(a: Point, b: Point, c: Point, d: Point) -> f64 {
    if segments_intersect(a, b, c, d) {
        return 0.0;
    }
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

/// True when `p` lies inside the simple polygon `poly` (even-odd rule; boundary counts as
/// either, callers treat distance 0 as touching).
pub fn point_in_polygon(p: Point, poly: &[Point]) -> bool {
    let mut inside = false;
    let n = poly.len();
    for i in 0..n {
        let (a, b) = (poly[i], poly[(i + 1) % n]);
        if (a.1 > p.1) != (b.1 > p.1) {
            let x = a.0 + (p.1 - a.1) / (b.1 - a.1) * (b.0 - a.0);
            if p.0 < x {
                inside = !inside;
            }
        }
    }
    inside
}

/// Distance from the segment `a`–`b` to the (filled) simple polygon `poly`: 0 when they
/// meet.
pub fn segment_polygon_distance(a: Point, b: Point, poly: &[Point]) -> f64 {
    if poly.is_empty() {
        return f64::INFINITY;
    }
    if point_in_polygon(a, poly) || point_in_polygon(b, poly) {
        return 0.0;
    }
    let n = poly.len();
    (0..n)
        .map(|i| segment_segment_distance(a, b, poly[i], poly[(i + 1) % n]))
        .fold(f64::INFINITY, f64::min)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn distances_of_known_configurations() {
        assert_eq!(
            point_segment_distance((0.0, 1.0), (-1.0, 0.0), (1.0, 0.0)),
            1.0
        );
        assert_eq!(
            point_segment_distance((3.0, 0.0), (-1.0, 0.0), (1.0, 0.0)),
            2.0
        );
        assert_eq!(
            segment_segment_distance((0.0, -1.0), (0.0, 1.0), (-1.0, 0.0), (1.0, 0.0)),
            0.0
        );
        let square = [(0.0, 0.0), (2.0, 0.0), (2.0, 2.0), (0.0, 2.0)];
        assert_eq!(
            segment_polygon_distance((3.0, 1.0), (5.0, 1.0), &square),
            1.0
        );
        assert_eq!(
            segment_polygon_distance((1.0, 1.0), (1.5, 1.0), &square),
            0.0
        );
        assert_eq!(
            segment_polygon_distance((-1.0, 1.0), (3.0, 1.0), &square),
            0.0
        );
    }
}
