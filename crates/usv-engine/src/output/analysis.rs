//! A vessel's model analysis as a readable table (stdout), JSON and an SVG plot of turn
//! rate and radius against speed.

use std::fmt::Write as _;
use std::path::Path;

use usv_dynamics::analysis::{Analysis, M_S_PER_KNOT};

use super::svg::{Anchor, Axes, Style, Svg, TextStyle};
use crate::error::{Error, Result};

/// Which files to write (each optional).
#[derive(Debug, Clone, Copy, Default)]
pub struct AnalysisOutputs<'a> {
    /// The analysis as JSON.
    pub json: Option<&'a Path>,
    /// The turn-rate plot.
    pub svg: Option<&'a Path>,
}

/// The analysis as pretty-printed JSON (what `usv analyse --json` writes).
pub fn json(a: &Analysis) -> String {
    // An analysis holds only numbers, strings and arrays: serialising cannot fail.
    serde_json::to_string_pretty(a).unwrap_or_default()
}

/// Writes the requested outputs of an analysis.
pub fn write_analysis_outputs(a: &Analysis, outputs: AnalysisOutputs<'_>) -> Result<()> {
    let write = |path: &Path, text: String| {
        std::fs::write(path, text).map_err(|source| Error::Write {
            path: path.to_path_buf(),
            source,
        })
    };
    if let Some(path) = outputs.json {
        write(path, json(a))?;
    }
    if let Some(path) = outputs.svg {
        write(path, plot(a))?;
    }
    Ok(())
}

fn opt_deg(v: Option<f64>) -> String {
    v.map_or("n/a".to_string(), |x| format!("{:.2}°", x.to_degrees()))
}

/// The readable table on stdout.
pub fn report(a: &Analysis) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Model analysis of `{}` (RK4, dt = {} s, calm water)",
        a.vessel, a.config.dt_s
    );
    let _ = writeln!(
        s,
        "  top speed (full thrust ahead): {:.3} m/s = {:.2} kn",
        a.top_speed_m_s, a.top_speed_kn
    );
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "  Steady turning (full thrust, azimuth swept; max sustained turn rate at each speed)"
    );
    let _ = writeln!(
        s,
        "  {:>8} {:>6} {:>12} {:>9} {:>10} {:>9} {:>8} {:>7}",
        "v (m/s)",
        "v (kn)",
        "r_max (rad/s)",
        "r (°/s)",
        "radius (m)",
        "κ (1/m)",
        "azimuth",
        "thrust"
    );
    for (row, lim) in a.turn_rate.iter().zip(&a.lattice_limits.per_speed) {
        let _ = writeln!(
            s,
            "  {:>8.3} {:>6.2} {:>13.4} {:>9.2} {:>10} {:>9.4} {:>7.1}° {:>6.0}%{}",
            row.speed_m_s,
            row.speed_m_s / M_S_PER_KNOT,
            row.max_turn_rate_rad_s,
            row.max_turn_rate_rad_s.to_degrees(),
            row.turn_radius_m
                .map_or("-".to_string(), |r| format!("{r:.1}")),
            lim.max_curvature_1_m,
            row.azimuth_rad.to_degrees(),
            100.0 * row.thrust_fraction,
            if row.open_loop_steady { "" } else { "  *" }
        );
    }
    if a.turn_rate.iter().any(|r| !r.open_loop_steady) {
        let _ = writeln!(
            s,
            "  * interpolated between the straight run and the gentlest steady turn: no open-loop \
             steady turn exists there (course-unstable vessel)"
        );
    }
    let _ = writeln!(
        s,
        "  largest sustained turn rate: {:.4} rad/s ({:.2}°/s)",
        a.max_turn_rate_rad_s,
        a.max_turn_rate_rad_s.to_degrees()
    );
    let spot = &a.turn_on_the_spot;
    let _ = writeln!(
        s,
        "  turn on the spot (differential thrust ±{:.0} N): {:.4} rad/s ({:.2}°/s), drift {:.3} m/s",
        spot.thrust_n,
        spot.turn_rate_rad_s,
        spot.turn_rate_rad_s.to_degrees(),
        spot.drift_speed_m_s
    );
    let tc = &a.turning_circle;
    let _ = writeln!(s);
    let _ = writeln!(
        s,
        "  Turning circle ({:.0}° azimuth from {:.2} m/s): advance {:.1} m, transfer {:.1} m, tactical diameter {:.1} m",
        tc.azimuth_rad.to_degrees(),
        tc.approach_speed_m_s,
        tc.advance_m,
        tc.transfer_m,
        tc.tactical_diameter_m
    );
    let _ = writeln!(
        s,
        "    90° after {:.1} s, 180° after {:.1} s; steady: {:.2} m/s, {:.4} rad/s, diameter {:.1} m",
        tc.time_to_90_deg_s,
        tc.time_to_180_deg_s,
        tc.steady_speed_m_s,
        tc.steady_turn_rate_rad_s,
        tc.steady_diameter_m
    );
    let z = &a.zigzag;
    let _ = writeln!(
        s,
        "  Zig-zag {0:.0}°/{0:.0}°: first overshoot {1}, second overshoot {2}",
        z.angle_rad.to_degrees(),
        opt_deg(z.first_overshoot_rad),
        opt_deg(z.second_overshoot_rad)
    );
    let cs = &a.course_stability;
    let _ = writeln!(
        s,
        "  Course stability at top speed: {} (largest eigenvalue of ∂ν'/∂ν: {:+.4} 1/s)",
        if cs.stable {
            "stable"
        } else {
            "UNSTABLE, the vessel needs active steering to hold a straight course"
        },
        cs.max_real_eigenvalue_1_s
    );
    let ac = &a.acceleration;
    let _ = writeln!(
        s,
        "  Acceleration: max {:.4} m/s²; from rest to 90 % of top speed in {:.1} s over {:.1} m",
        ac.max_accel_m_s2, ac.time_to_90_percent_s, ac.distance_to_90_percent_m
    );
    let st = &a.stopping;
    let _ = writeln!(
        s,
        "  Crash stop from {:.2} m/s: {:.1} m in {:.1} s (lateral {:.1} m), max deceleration {:.4} m/s²",
        st.initial_speed_m_s,
        st.stopping_distance_m,
        st.stopping_time_s,
        st.lateral_deviation_m,
        st.max_decel_m_s2
    );
    s
}

/// Turn rate and radius against speed, two panels.
pub fn plot(a: &Analysis) -> String {
    let (w, h) = (760.0, 640.0);
    let mut svg = Svg::new(w, h);
    svg.text(
        w / 2.0,
        24.0,
        &format!(
            "Model analysis of {}: steady turning at full thrust",
            a.vessel
        ),
        &TextStyle::new(15.0).anchor(Anchor::Middle).color("#000"),
    );
    let vmax = a.top_speed_m_s;
    let rates: Vec<(f64, f64)> = a
        .turn_rate
        .iter()
        .map(|r| (r.speed_m_s, r.max_turn_rate_rad_s))
        .collect();
    let rmax = rates.iter().map(|p| p.1).fold(0.0, f64::max).max(0.3) * 1.1;
    let top = Axes::new((80.0, 50.0, 640.0, 230.0), (0.0, vmax * 1.05), (0.0, rmax));
    top.draw(&mut svg, "speed (m/s)", "max turn rate (rad/s)");
    // the thesis' reading, 0.3 rad/s, and the published r_max ≈ 6°/s
    let (x0, y03) = top.to_px(0.0, 0.3);
    let (x1, _) = top.to_px(vmax * 1.05, 0.3);
    svg.line(x0, y03, x1, y03, &Style::dashed("#d62728", 1.5, "6 4"));
    svg.text(
        x1 - 4.0,
        y03 - 6.0,
        "thesis: 0.3 rad/s",
        &TextStyle::new(11.0).anchor(Anchor::End).color("#d62728"),
    );
    let (_, y6) = top.to_px(0.0, 6f64.to_radians());
    svg.line(x0, y6, x1, y6, &Style::dashed("#2ca02c", 1.5, "2 3"));
    svg.text(
        x1 - 4.0,
        y6 - 6.0,
        "published r_max ≈ 6°/s",
        &TextStyle::new(11.0).anchor(Anchor::End).color("#2ca02c"),
    );
    let px = top.map(&rates);
    svg.polyline(&px, &Style::stroke("#1f77b4", 2.0));
    for (x, y) in &px {
        svg.circle(*x, *y, 3.0, &Style::filled("#1f77b4", "#1f77b4", 1.0));
    }
    let radii: Vec<(f64, f64)> = a
        .turn_rate
        .iter()
        .filter_map(|r| r.turn_radius_m.map(|m| (r.speed_m_s, m)))
        .collect();
    let rad_max = radii
        .iter()
        .map(|p| p.1)
        .filter(|v| v.is_finite())
        .fold(1.0, f64::max);
    let rad_top = rad_max.min(2000.0) * 1.1;
    let bottom = Axes::new(
        (80.0, 350.0, 640.0, 230.0),
        (0.0, vmax * 1.05),
        (0.0, rad_top),
    );
    bottom.draw(&mut svg, "speed (m/s)", "turning radius (m)");
    let clipped: Vec<(f64, f64)> = radii.iter().map(|(v, r)| (*v, r.min(rad_top))).collect();
    let px = bottom.map(&clipped);
    svg.polyline(&px, &Style::stroke("#ff7f0e", 2.0));
    for (x, y) in &px {
        svg.circle(*x, *y, 3.0, &Style::filled("#ff7f0e", "#ff7f0e", 1.0));
    }
    svg.text(
        80.0,
        h - 16.0,
        &format!(
            "top speed {:.2} m/s ({:.2} kn); tactical diameter {:.0} m at {:.0}° azimuth",
            a.top_speed_m_s,
            a.top_speed_kn,
            a.turning_circle.tactical_diameter_m,
            a.turning_circle.azimuth_rad.to_degrees()
        ),
        &TextStyle::new(12.0).anchor(Anchor::Start).color("#333"),
    );
    svg.finish()
}
