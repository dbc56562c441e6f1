//! Vessel files: the shipped example loads as the preset, and any corruption of any number
//! of a vessel file gives either a valid vessel or a typed error, never a panic.

use proptest::prelude::*;
use usv_dynamics::model::Model;
use usv_dynamics::vessel::{PRESETS, Vessel, VesselError};

fn float_paths(v: &toml::Value, path: &mut Vec<String>, out: &mut Vec<Vec<String>>) {
    match v {
        toml::Value::Float(_) => out.push(path.clone()),
        toml::Value::Table(t) => {
            for (k, v) in t {
                path.push(k.clone());
                float_paths(v, path, out);
                path.pop();
            }
        }
        toml::Value::Array(a) => {
            for (i, v) in a.iter().enumerate() {
                path.push(i.to_string());
                float_paths(v, path, out);
                path.pop();
            }
        }
        _ => {}
    }
}

fn leaf<'a>(v: &'a mut toml::Value, path: &[String]) -> &'a mut toml::Value {
    path.iter().fold(v, |v, k| match v {
        toml::Value::Table(t) => t.get_mut(k).unwrap(),
        toml::Value::Array(a) => &mut a[k.parse::<usize>().unwrap()],
        _ => unreachable!(),
    })
}

#[test]
fn the_shipped_file_is_the_preset() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/vessels/gunnerus.toml");
    assert_eq!(
        Vessel::from_toml_file(std::path::Path::new(path)).unwrap(),
        Vessel::gunnerus()
    );
    let e = Vessel::from_toml_file(std::path::Path::new("/nonexistent.toml")).unwrap_err();
    assert!(matches!(e, VesselError::Io { .. }));
}

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(0.0),
        Just(-1.0),
        -1e12..1e12f64,
        -10.0..10.0f64,
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn corrupted_numbers_never_panic(preset in 0..PRESETS.len(), pick in any::<prop::sample::Index>(), value in any_value()) {
        let base = Vessel::preset(PRESETS[preset]).unwrap().to_toml_string();
        let mut doc: toml::Value = toml::from_str(&base).unwrap();
        let mut paths = Vec::new();
        float_paths(&doc, &mut Vec::new(), &mut paths);
        let path = &paths[pick.index(paths.len())];
        *leaf(&mut doc, path) = toml::Value::Float(value);
        let text = toml::to_string(&doc).unwrap();
        match Vessel::from_toml_str(&text) {
            Ok(v) => {
                // accepted: finite and valid, so the model builds
                prop_assert!(Model::new(v).is_ok());
                prop_assert!(value.is_finite());
            }
            Err(e) => {
                // the error names a field (or the matrix property)
                let msg = e.to_string();
                prop_assert!(msg.contains('`'), "{}", msg);
            }
        }
    }

    #[test]
    fn garbage_text_never_panics(text in "[a-z_=\\[\\]\\.0-9 \n\"-]{0,200}") {
        let _ = Vessel::from_toml_str(&text);
    }
}
