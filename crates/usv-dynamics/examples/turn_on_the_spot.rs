//! The turn rate on the spot: the two aft azimuths push in opposite directions (full
//! thrust, ahead and astern), which gives a yaw moment and no net force. Prints the steady
//! yaw rate and the drift of the midships point after 10 minutes:
//! `cargo run --release -p usv-dynamics --example turn_on_the_spot`.

use usv_dynamics::environment::{Environment, EnvironmentSchedule};
use usv_dynamics::model::{Command, Model, State};
use usv_dynamics::simulate::{SimOptions, simulate};
use usv_dynamics::vessel::{PRESETS, Vessel};

fn main() {
    for name in PRESETS {
        let vessel = Vessel::preset(name).expect("a preset");
        let model = Model::new(vessel).expect("a valid preset");
        let f = model.vessel().thrusters[0].max_thrust_n;
        // Port thruster ahead, starboard thruster astern: a turn to starboard in NED.
        let mut command = Command::uniform(f, 0.0);
        command.thrusters[1].thrust_n = -f;
        let options = SimOptions {
            dt_s: 0.05,
            record_every: 20,
        };
        let trajectory = simulate(
            &model,
            State::at_rest(model.equilibrium()),
            600.0,
            options,
            &EnvironmentSchedule::constant(Environment::CALM),
            |_, _| command,
        );
        let last = trajectory.samples.last().expect("samples");
        let drift_m = last.eta[0].hypot(last.eta[1]);
        println!(
            "{name}: steady yaw rate {:.4} rad/s ({:.2}°/s), midships drift {:.1} m after 600 s",
            last.nu[5].abs(),
            last.nu[5].abs().to_degrees(),
            drift_m
        );
    }
}
