//! Replays the fuzz corpus: every file of `fuzz/corpus/<target>/` and
//! `fuzz/regressions/<target>/` through the check its fuzz target runs
//! (`usv_engine::fuzz_checks`), so that `cargo test` checks every seed and every crash the
//! fuzzers found (each regression is a past crash, hang or unbounded allocation, fixed).

use std::path::{Path, PathBuf};

use usv_engine::fuzz_checks::{Check, TARGETS};

fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

fn files(dir: &Path) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut files: Vec<PathBuf> = entries
        .map(|e| e.expect("a readable folder entry").path())
        .filter(|p| p.is_file())
        .collect();
    files.sort();
    files
}

#[test]
fn every_target_has_a_fuzz_target_and_a_seed_corpus() {
    let fuzz = fuzz_dir();
    for (name, _) in TARGETS {
        let target = fuzz.join("fuzz_targets").join(format!("{name}.rs"));
        assert!(target.is_file(), "{} is missing", target.display());
        let seeds = files(&fuzz.join("corpus").join(name));
        assert!(!seeds.is_empty(), "fuzz/corpus/{name}/ holds no seed");
    }
    // And no folder names a target that does not exist.
    for kind in ["corpus", "regressions"] {
        for entry in std::fs::read_dir(fuzz.join(kind)).unwrap() {
            let name = entry.unwrap().file_name().into_string().unwrap();
            assert!(
                TARGETS.iter().any(|(t, _)| *t == name),
                "fuzz/{kind}/{name} is no target"
            );
        }
    }
}

#[test]
fn corpus_and_regressions_replay_without_a_failure() {
    let fuzz = fuzz_dir();
    let mut replayed = 0;
    for (name, check) in TARGETS {
        for kind in ["corpus", "regressions"] {
            for file in files(&fuzz.join(kind).join(name)) {
                let data = std::fs::read(&file).unwrap();
                // A panic names the file (the check's own message says what failed).
                let result = std::panic::catch_unwind(|| check(&data));
                assert!(
                    result.is_ok(),
                    "{name}: {} failed its check",
                    file.display()
                );
                replayed += 1;
            }
        }
    }
    assert!(replayed >= TARGETS.len(), "{replayed} files replayed");
}

/// Inputs too large for the fuzzers' length limits (libFuzzer keeps inputs near the seeds'
/// size): nesting 200 000 deep in every text format, and a map YAML nested by indentation
/// up to its 1 MiB cap. Each parser refuses it (a recursion limit, not a stack overflow).
#[test]
fn deep_nesting_in_every_text_format_is_refused_without_a_stack_overflow() {
    let deep = 200_000;
    let checks: [(&str, Check, String); 7] = [
        (
            "ros_yaml",
            usv_engine::fuzz_checks::ros_yaml,
            format!("image: m.pgm\nresolution: {}", "[".repeat(deep)),
        ),
        (
            "ros_yaml",
            usv_engine::fuzz_checks::ros_yaml,
            (0..1300)
                .map(|k| format!("{}- \n", " ".repeat(k)))
                .collect(),
        ),
        (
            "lattice_spec",
            usv_engine::fuzz_checks::lattice_spec,
            format!("name = {}", "[".repeat(deep)),
        ),
        (
            "lattice_spec",
            usv_engine::fuzz_checks::lattice_spec,
            format!("name = {}", "{a = ".repeat(deep / 4)),
        ),
        (
            "vessel_toml",
            usv_engine::fuzz_checks::vessel_toml,
            format!("name = {}", "[".repeat(deep)),
        ),
        (
            "plan_json",
            usv_engine::fuzz_checks::plan_json,
            format!("{{\"poses\": {}", "[".repeat(deep)),
        ),
        (
            "nav2",
            usv_engine::fuzz_checks::nav2,
            format!("{{\"primitives\": {}", "[".repeat(deep)),
        ),
    ];
    for (name, check, text) in checks {
        let result = std::panic::catch_unwind(|| check(text.as_bytes()));
        assert!(result.is_ok(), "{name}: deep nesting failed its check");
    }
}
