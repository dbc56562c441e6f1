//! `usv apf` and `usv compare` at the command line: the thesis' scene stuck (exit 2, its
//! outputs written), bad input refused with `usv plan`'s exit codes and messages, outputs
//! never replaced unasked, and a sampled comparison's table.

mod support;

use std::process::{Command, Output};

use support::data;

fn usv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_usv"))
        .args(args)
        .output()
        .unwrap()
}

fn apf(map: &str, start: &str, goal: &str, extra: &[&str]) -> Output {
    let map = data(map);
    let mut args = vec![
        "apf",
        "--map",
        map.to_str().unwrap(),
        "--start",
        start,
        "--goal",
        goal,
    ];
    args.extend_from_slice(extra);
    usv(&args)
}

fn plan(map: &str, start: &str, goal: &str) -> Output {
    let (map, set) = (data(map), data("primitives/gunnerus.usvp"));
    usv(&[
        "plan",
        "--map",
        map.to_str().unwrap(),
        "--primitives",
        set.to_str().unwrap(),
        "--start",
        start,
        "--goal",
        goal,
    ])
}

#[test]
fn the_thesis_scene_is_stuck_and_says_where() {
    let dir = std::env::temp_dir().join(format!("usv-apf-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (json, svg) = (dir.join("apf.json"), dir.join("apf.svg"));
    let _ = std::fs::remove_file(&json);
    let _ = std::fs::remove_file(&svg);
    let args = [
        "--json",
        json.to_str().unwrap(),
        "--svg",
        svg.to_str().unwrap(),
    ];
    let out = apf("maps/thesis_scene.yaml", "400,150", "300,450", &args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(out.status.code(), Some(2), "{stdout}");
    assert!(stdout.contains("stuck at ("), "{stdout}");
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(report["outcome"], "stuck");
    assert_eq!(report["detail"]["kind"], "stuck");
    assert!(report["detail"]["y_m"].as_f64().unwrap() < 240.0);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));
    // the outputs exist now: not replaced without --force
    let again = apf("maps/thesis_scene.yaml", "400,150", "300,450", &args);
    assert_eq!(again.status.code(), Some(4));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--force"));
    let mut forced = args.to_vec();
    forced.push("--force");
    assert_eq!(
        apf("maps/thesis_scene.yaml", "400,150", "300,450", &forced)
            .status
            .code(),
        Some(2)
    );
    // a pair the field can do exits 0
    let ok = apf(
        "maps/limfjord_crossing.yaml",
        "300,140,90",
        "520,560,90",
        &[],
    );
    assert_eq!(
        ok.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bad_input_exits_as_usv_plan_does() {
    let map = "maps/limfjord_crossing.yaml";
    for (what, start, goal, says) in [
        (
            "start on land",
            "300,5,0",
            "520,560,90",
            "start state is in collision",
        ),
        (
            "goal on land",
            "300,140,90",
            "300,695,0",
            "goal state is in collision",
        ),
        ("start off the map", "-50,300,0", "520,560,90", "start cell"),
        ("goal off the map", "300,140,90", "300,900,0", "goal cell"),
        ("NaN start", "nan,300,0", "520,560,90", "--start"),
        ("not a number", "300,x,0", "520,560,90", "--start"),
    ] {
        let (a, p) = (apf(map, start, goal, &[]), plan(map, start, goal));
        let (ea, ep) = (
            String::from_utf8_lossy(&a.stderr),
            String::from_utf8_lossy(&p.stderr),
        );
        assert_eq!(p.status.code(), Some(4), "{what}: usv plan {ep}");
        assert_eq!(a.status.code(), p.status.code(), "{what}: usv apf {ea}");
        assert!(
            ea.contains(says) && ep.contains(says),
            "{what}: {ea} / {ep}"
        );
    }
    for (flag, value) in [
        ("--step", "nan"),
        ("--step", "0"),
        ("--gain", "-1"),
        ("--width-px", "inf"),
        ("--metres-per-pixel", "0"),
        ("--kappa-max", "nan"),
        ("--goal-tolerance", "-2"),
        ("--max-steps", "0"),
        ("--stuck-window", "0"),
    ] {
        let out = apf(
            map,
            "300,140,90",
            "520,560,90",
            &[&format!("{flag}={value}")],
        );
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(4), "{flag}={value}: {err}");
        assert!(err.contains(flag), "{flag}={value}: {err}");
    }
}

#[test]
fn a_sampled_comparison_prints_its_table() {
    let out = usv(&[
        "compare",
        "--pairs",
        "1",
        "--maps",
        "thesis_scene",
        "--no-follow",
    ]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for row in [
        "| `thesis_scene` | lattice | 1/1 |",
        "| `thesis_scene` | APF |",
        "| **all** | APF, κ-limited |",
    ] {
        assert!(stdout.contains(row), "{row} not in\n{stdout}");
    }
    let bad = usv(&["compare", "--maps", "atlantis"]);
    assert_eq!(bad.status.code(), Some(4));
    let zero = usv(&["compare", "--pairs", "0"]);
    assert_eq!(zero.status.code(), Some(4));
    assert!(String::from_utf8_lossy(&zero.stderr).contains("--pairs"));
}
