//! `usv primitives generate|inspect|convert` end to end.

use std::path::PathBuf;
use std::process::Command;

fn data(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn usv(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_usv"))
        .args(args)
        .output()
        .unwrap()
}

/// A `.usvp` file's bytes as the current writer writes its set (a shipped file may be of an
/// older format version until the sets are next regenerated).
fn in_current_encoding(bytes: Vec<u8>) -> Vec<u8> {
    use usv_lattice::format::{read_usvp_contents, usvp::VERSION, write_usvp};
    let contents = read_usvp_contents(&bytes).unwrap();
    if contents.version == VERSION {
        return bytes;
    }
    let mut out = Vec::new();
    write_usvp(&contents.set, &mut out).unwrap();
    out
}

#[test]
fn convert_inspect_and_generate_round_trip_the_thesis_set() {
    let dir = std::env::temp_dir().join(format!("usv-primitives-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mprim = data("crates/usv-lattice/tests/data/thesis_test1.mprim");
    let spec = data("primitives/thesis.toml");
    let usvp = dir.join("thesis_from_sbpl.usvp");
    let back = dir.join("back.mprim");

    // SBPL → .usvp with the thesis spec's footprint, and back to SBPL.
    let out = usv(&[
        "primitives".as_ref(),
        "convert".as_ref(),
        mprim.as_os_str(),
        usvp.as_os_str(),
        "--spec".as_ref(),
        spec.as_os_str(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = usv(&[
        "primitives".as_ref(),
        "convert".as_ref(),
        usvp.as_os_str(),
        back.as_os_str(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&back).unwrap();
    assert!(text.contains("numberofangles: 8") && text.contains("totalnumberofprimitives: 72"));

    // Converting again without --force refuses to overwrite.
    let out = usv(&[
        "primitives".as_ref(),
        "convert".as_ref(),
        usvp.as_os_str(),
        back.as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(4));

    // Inspect: 72 primitives, 9 from each of 8 start states; a drawing of one heading.
    let svg = dir.join("heading0.svg");
    let out = usv(&[
        "primitives".as_ref(),
        "inspect".as_ref(),
        usvp.as_os_str(),
        "--json".as_ref(),
        "--svg".as_ref(),
        svg.as_os_str(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(summary["primitives"], 72);
    assert_eq!(summary["start_states"], 8);
    // Converted from .mprim: no free-space table; the shipped set carries one.
    assert!(summary["free_space_table"].is_null());
    let shipped = usv(&[
        "primitives".as_ref(),
        "inspect".as_ref(),
        data("primitives/thesis.usvp").as_os_str(),
        "--json".as_ref(),
    ]);
    let shipped: serde_json::Value = serde_json::from_slice(&shipped.stdout).unwrap();
    assert_eq!(shipped["free_space_table"]["radius_lattice_cells"], 24);
    assert!(
        summary["per_start_state"]
            .as_array()
            .unwrap()
            .iter()
            .all(|s| s["primitives"] == 9)
    );
    let drawing = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(
        drawing.matches("<polyline").count(),
        9,
        "one path per primitive"
    );

    // Generate from the spec: the same 72 end states as the shipped file.
    let generated = dir.join("generated.usvp");
    let out = usv(&[
        "primitives".as_ref(),
        "generate".as_ref(),
        spec.as_os_str(),
        "-o".as_ref(),
        generated.as_os_str(),
        "--quiet".as_ref(),
    ]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(&generated).unwrap(),
        in_current_encoding(std::fs::read(data("primitives/thesis.usvp")).unwrap())
    );

    // A bad spec is bad input, and the message names the field.
    let bad = dir.join("bad.toml");
    std::fs::write(
        &bad,
        std::fs::read_to_string(&spec)
            .unwrap()
            .replace("resolution_m = 1.0", "resolution_m = -1.0"),
    )
    .unwrap();
    let out = usv(&[
        "primitives".as_ref(),
        "generate".as_ref(),
        bad.as_os_str(),
        "-o".as_ref(),
        dir.join("x.usvp").as_os_str(),
    ]);
    assert_eq!(out.status.code(), Some(4));
    assert!(String::from_utf8_lossy(&out.stderr).contains("resolution_m"));
    std::fs::remove_dir_all(&dir).unwrap();
}

fn check(args: &[&std::ffi::OsStr]) -> (Option<i32>, String, String) {
    let mut all: Vec<&std::ffi::OsStr> = vec!["primitives".as_ref(), "check".as_ref()];
    all.extend_from_slice(args);
    let out = usv(&all);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn check_passes_the_gunnerus_spec_and_flags_the_thesis_curvature() {
    let gunnerus = data("primitives/gunnerus.toml");
    let (code, stdout, stderr) = check(&[gunnerus.as_os_str()]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(
        stdout.contains("Every limit is within the model"),
        "{stdout}"
    );

    // the thesis' small vessel turns far tighter than the Gunnerus: exit 5, named limits
    let thesis = data("primitives/thesis.toml");
    let (code, stdout, _) = check(&[thesis.as_os_str(), "--vessel".as_ref(), "gunnerus".as_ref()]);
    assert_eq!(code, Some(5), "{stdout}");
    assert!(stdout.contains("EXCEEDS") && stdout.contains("speeds[0].max_curvature_1_m"));

    let (code, stdout, _) = check(&[thesis.as_os_str(), "--json".as_ref()]);
    assert_eq!(code, Some(5));
    let json: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(json["vessel"], "gunnerus");
    let flagged: Vec<&str> = json["checks"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["exceeds"] == true)
        .map(|c| c["field"].as_str().unwrap())
        .collect();
    assert_eq!(
        flagged,
        [
            "speeds[0].max_curvature_1_m",
            "speeds[0].max_curvature_rate_1_m2"
        ]
    );
    let curvature = &json["checks"][1];
    assert_eq!(curvature["limit"], "curvature");
    assert_eq!(curvature["spec"], 0.2);
    assert!(curvature["ratio"].as_f64().unwrap() > 5.0);

    // the spec a shipped set stores
    let set = data("primitives/gunnerus.usvp");
    let (code, stdout, stderr) = check(&[set.as_os_str()]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
}

#[test]
fn check_and_generate_reject_bad_limits_with_exit_4() {
    let dir = std::env::temp_dir().join(format!("usv-check-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let base = std::fs::read_to_string(data("primitives/thesis.toml"))
        .unwrap()
        .replace("max_curvature_1_m = 0.2\n", "");
    let with_limits = |limits: &str| format!("{base}\n[limits]\n{limits}\n");
    let cases = [
        (
            "nan.toml",
            with_limits("vessel = \"gunnerus\"\nfraction = nan"),
            "limits.fraction",
        ),
        (
            "zero.toml",
            with_limits("vessel = \"gunnerus\"\nfraction = 0.0"),
            "limits.fraction",
        ),
        (
            "big.toml",
            with_limits("vessel = \"gunnerus\"\nfraction = 1.5"),
            "limits.fraction",
        ),
        (
            "unknown.toml",
            with_limits("vessel = \"dinghy\"\nfraction = 0.8"),
            "limits.vessel",
        ),
        (
            "broken.toml",
            with_limits("vessel = \"broken_vessel.toml\"\nfraction = 0.8"),
            "limits.vessel",
        ),
    ];
    std::fs::write(dir.join("broken_vessel.toml"), "this is [not a vessel").unwrap();
    for (file, text, field) in &cases {
        let path = dir.join(file);
        std::fs::write(&path, text).unwrap();
        let (code, stdout, stderr) = check(&[path.as_os_str()]);
        assert_eq!(code, Some(4), "{file}: {stdout}{stderr}");
        assert!(stderr.contains(field), "{file}: {stderr}");
        let out = usv(&[
            "primitives".as_ref(),
            "generate".as_ref(),
            path.as_os_str(),
            "-o".as_ref(),
            dir.join("never.usvp").as_os_str(),
        ]);
        assert_eq!(out.status.code(), Some(4), "{file}");
    }
    // an unknown --vessel
    let thesis = data("primitives/thesis.toml");
    let (code, _, stderr) = check(&[thesis.as_os_str(), "--vessel".as_ref(), "dinghy".as_ref()]);
    assert_eq!(code, Some(4));
    assert!(stderr.contains("dinghy"), "{stderr}");

    // a spec that takes its limits from the model at 0.8 is within it
    let ok = dir.join("ok.toml");
    std::fs::write(&ok, with_limits("vessel = \"gunnerus\"\nfraction = 0.8")).unwrap();
    let (code, stdout, stderr) = check(&[ok.as_os_str()]);
    assert_eq!(code, Some(0), "{stdout}{stderr}");
    assert!(stdout.contains("80.0 %"), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}
