//! The `.usvp` writer.

use super::*;

pub(super) fn to_bytes(
    set: &PrimitiveSet,
    heuristic: Option<&[u8]>,
) -> Result<Vec<u8>, FormatError> {
    set.spec.validate().map_err(|source| FormatError::Spec {
        format: ".usvp",
        source,
    })?;
    let footprint = Footprint::new(&set.spec.footprint)?;
    let checker = Checker::new(&set.spec, footprint.reach_m())?;
    for (k, p) in set.primitives.iter().enumerate() {
        checker
            .check(p)
            .and_then(|bbox| checker.check_cells(&p.swath, bbox))
            .map_err(|message| invalid(message, Some(k)))?;
    }
    let spec = set.spec.to_toml_string().into_bytes();

    let mut foot = Vec::with_capacity(12 + 16 * footprint.vertices().len());
    put_u32(&mut foot, footprint.vertices().len() as u32);
    for v in footprint.vertices() {
        put_f64(&mut foot, v[0]);
        put_f64(&mut foot, v[1]);
    }
    put_f64(&mut foot, footprint.reach_m());

    let count = u32::try_from(set.primitives.len())
        .map_err(|_| invalid("more than 2^32 − 1 primitives", None))?;
    let mut prim = Vec::new();
    put_u32(&mut prim, count);
    for p in &set.primitives {
        put_u16(&mut prim, p.start.heading);
        prim.push(p.start.curvature);
        prim.push(p.start.speed);
        put_i32(&mut prim, p.end.dx_cells);
        put_i32(&mut prim, p.end.dy_cells);
        put_u16(&mut prim, p.end.heading);
        prim.push(p.end.curvature);
        prim.push(p.end.speed);
        put_f64(&mut prim, p.length_m);
        put_f64(&mut prim, p.duration_s);
        put_f64(&mut prim, p.cost);
        put_u32(&mut prim, p.cost_multiplier);
        put_u32(&mut prim, p.curvature_knots_1_m.len() as u32);
        for &k in &p.curvature_knots_1_m {
            put_f64(&mut prim, k);
        }
        put_u32(&mut prim, p.poses.len() as u32);
        for q in &p.poses {
            for v in q.to_array() {
                put_f64(&mut prim, v);
            }
        }
        let runs = runs_of(&p.swath);
        put_u32(&mut prim, runs.len() as u32);
        for (i, j0, n) in runs {
            prim.extend_from_slice(&i.to_le_bytes());
            prim.extend_from_slice(&j0.to_le_bytes());
            prim.extend_from_slice(&n.to_le_bytes());
        }
    }

    let mut sections: Vec<([u8; 4], u16, &[u8])> = vec![
        (TAG_SPEC, FLAG_REQUIRED, &spec),
        (TAG_FOOT, FLAG_REQUIRED, &foot),
        (TAG_PRIM, FLAG_REQUIRED, &prim),
    ];
    let table = match (heuristic, &set.free_space) {
        (None, Some(t)) => Some(t.to_bytes()),
        _ => None,
    };
    if let Some(h) = heuristic.or(table.as_deref()) {
        sections.push((TAG_HEUR, 0, h));
    }
    let total: usize = HEADER_LEN
        + sections
            .iter()
            .map(|s| SECTION_HEADER_LEN + s.2.len())
            .sum::<usize>();
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&MAGIC);
    put_u16(&mut out, VERSION);
    put_u16(&mut out, 0);
    put_u32(&mut out, sections.len() as u32);
    let crc = crc32fast::hash(&out[..12]);
    put_u32(&mut out, crc);
    for (tag, flags, payload) in sections {
        out.extend_from_slice(&tag);
        put_u16(&mut out, flags);
        put_u16(&mut out, 0);
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        put_u32(&mut out, crc32fast::hash(payload));
        out.extend_from_slice(payload);
    }
    Ok(out)
}

/// Runs of consecutive `j` at one `i`: `(i, j_start, count)`. The swath must be sorted,
/// deduplicated and within `i16` (checked before).
pub(super) fn runs_of(swath: &[[i32; 2]]) -> Vec<(i16, i16, u16)> {
    let mut runs: Vec<(i16, i16, u16)> = Vec::new();
    for &[i, j] in swath {
        if let Some(last) = runs.last_mut()
            && i32::from(last.0) == i
            && i32::from(last.1) + i32::from(last.2) == j
            && last.2 < u16::MAX
        {
            last.2 += 1;
            continue;
        }
        runs.push((i as i16, j as i16, 1));
    }
    runs
}

pub(super) fn put_u16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}
pub(super) fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}
pub(super) fn put_i32(out: &mut Vec<u8>, v: i32) {
    out.extend_from_slice(&v.to_le_bytes());
}
pub(super) fn put_f64(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&v.to_le_bytes());
}
