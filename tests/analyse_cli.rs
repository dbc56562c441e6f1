//! `usv analyse` end to end: the binary, its outputs and its exit codes.

use std::path::PathBuf;
use std::process::Command;

fn usv() -> Command {
    Command::new(env!("CARGO_BIN_EXE_usv"))
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("usv-analyse-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn analyse_writes_table_json_and_svg() {
    let dir = temp_dir("ok");
    let (json, svg) = (dir.join("a.json"), dir.join("a.svg"));
    let out = usv()
        .args(["analyse", "--json"])
        .arg(&json)
        .arg("--svg")
        .arg(&svg)
        .output()
        .unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        stdout.contains("top speed")
            && stdout.contains("Turning circle")
            && stdout.contains("Zig-zag")
    );

    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    let top = v["top_speed_m_s"].as_f64().unwrap();
    assert!(
        (top / (1852.0 / 3600.0) - 12.6).abs() < 0.378,
        "calibrated to 12.6 kn: {top}"
    );
    assert_eq!(v["vessel"], "gunnerus");
    let rows = v["turn_rate"].as_array().unwrap();
    assert!(rows.len() >= 5);
    for r in rows {
        assert!(r["speed_m_s"].is_f64() && r["max_turn_rate_rad_s"].is_f64());
        assert!(r.get("turn_radius_m").is_some());
    }
    for key in [
        "turning_circle",
        "zigzag",
        "acceleration",
        "stopping",
        "lattice_limits",
        "course_stability",
    ] {
        assert!(v.get(key).is_some(), "JSON lacks {key}");
    }
    assert!(v["turning_circle"]["tactical_diameter_m"].as_f64().unwrap() > 0.0);
    assert!(
        v["lattice_limits"]["per_speed"][3]["max_curvature_1_m"]
            .as_f64()
            .unwrap()
            > 0.0
    );

    let svg = std::fs::read_to_string(&svg).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>") && svg.contains("<polyline")
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn analyse_other_preset_and_a_vessel_file() {
    let out = usv()
        .args(["analyse", "--vessel", "gunnerus-2019"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&out.stdout).contains("gunnerus-2019"));
    let file = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/usv-dynamics/vessels/gunnerus.toml"
    );
    let out = usv().args(["analyse", "--vessel", file]).output().unwrap();
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn bad_vessels_exit_with_code_4_and_name_the_problem() {
    let dir = temp_dir("bad");
    let good = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/crates/usv-dynamics/vessels/gunnerus.toml"
    ))
    .unwrap();
    let bad = dir.join("negative_mass.toml");
    std::fs::write(
        &bad,
        good.replace("mass_kg = 418000.0", "mass_kg = -418000.0"),
    )
    .unwrap();
    let out = usv()
        .args(["analyse", "--vessel"])
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(4));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("negative_mass.toml") && err.contains("mass.mass_kg"),
        "{err}"
    );

    let missing = dir.join("missing.toml");
    std::fs::write(&missing, good.replace("gm_t_m = 2.663\n", "")).unwrap();
    let out = usv()
        .args(["analyse", "--vessel"])
        .arg(&missing)
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(4));
    assert!(String::from_utf8_lossy(&out.stderr).contains("gm_t_m"));

    let out = usv()
        .args(["analyse", "--vessel", "no-such-boat"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(4));
    assert!(String::from_utf8_lossy(&out.stderr).contains("no-such-boat"));
    let out = usv()
        .args(["analyse", "--vessel", "/nonexistent/boat.toml"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(4));
    std::fs::remove_dir_all(&dir).ok();
}
