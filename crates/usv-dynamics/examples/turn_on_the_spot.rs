//! The turn rate on the spot: the two aft azimuths push in opposite directions (full
//! thrust, ahead and astern), which gives a yaw moment and no net force. Prints the steady
//! yaw rate and drift of every preset (`usv_dynamics::analysis::turn_on_the_spot`, the
//! figure a lattice spec's speed-0 level takes from the model):
//! `cargo run --release -p usv-dynamics --example turn_on_the_spot`.

use usv_dynamics::analysis::{AnalysisConfig, turn_on_the_spot};
use usv_dynamics::model::Model;
use usv_dynamics::vessel::{PRESETS, Vessel};

fn main() {
    for name in PRESETS {
        let vessel = Vessel::preset(name).expect("a preset");
        let model = Model::new(vessel).expect("a valid preset");
        let t = turn_on_the_spot(&model, &AnalysisConfig::default());
        println!(
            "{name}: steady yaw rate {:.4} rad/s ({:.2}°/s), drift {:.3} m/s{}",
            t.turn_rate_rad_s,
            t.turn_rate_rad_s.to_degrees(),
            t.drift_speed_m_s,
            if t.converged { "" } else { " (not steady)" }
        );
    }
}
