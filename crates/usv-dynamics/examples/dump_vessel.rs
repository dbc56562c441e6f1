//! Prints a vessel preset as TOML: `cargo run -p usv-dynamics --example dump_vessel -- gunnerus`.
//! The output is a valid vessel file to edit (see `vessels/gunnerus.toml`).

fn main() {
    let name = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "gunnerus".to_string());
    match usv_dynamics::Vessel::preset(&name) {
        Ok(v) => print!("{}", v.to_toml_string()),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(4);
        }
    }
}
