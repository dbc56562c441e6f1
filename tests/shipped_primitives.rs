//! The shipped primitive sets are what their specs generate, byte for byte.

use std::path::PathBuf;

use usv_lattice::format::usvp::VERSION;
use usv_lattice::format::{read_usvp_contents, write_usvp};
use usv_lattice::generate::generate;
use usv_lattice::lattice::LatticeSpec;

fn regenerate(name: &str) -> (Vec<u8>, Vec<u8>) {
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("primitives");
    let spec = LatticeSpec::from_toml_file(&dir.join(format!("{name}.toml"))).unwrap();
    let generated = generate(&spec, &|_, _| {}).unwrap();
    let mut bytes = Vec::new();
    write_usvp(&generated.set, &mut bytes).unwrap();
    let mut shipped = std::fs::read(dir.join(format!("{name}.usvp"))).unwrap();
    // A file of an older format version is compared in the current encoding (the reader
    // reads old versions; the shipped files are rewritten when the sets next change).
    let contents = read_usvp_contents(&shipped).unwrap();
    if contents.version < VERSION {
        shipped.clear();
        write_usvp(&contents.set, &mut shipped).unwrap();
    }
    (bytes, shipped)
}

#[test]
fn thesis_set_regenerates_byte_identically() {
    let (ours, shipped) = regenerate("thesis");
    assert!(
        ours == shipped,
        "primitives/thesis.usvp is stale: run `usv primitives generate primitives/thesis.toml -o primitives/thesis.usvp --force`"
    );
}

#[test]
fn gunnerus_set_regenerates_byte_identically() {
    let (ours, shipped) = regenerate("gunnerus");
    assert!(
        ours == shipped,
        "primitives/gunnerus.usvp is stale: run `usv primitives generate primitives/gunnerus.toml -o primitives/gunnerus.usvp --force`"
    );
}
