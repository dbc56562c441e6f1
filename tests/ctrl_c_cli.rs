//! Ctrl-C at the command line: `usv plan`, `usv apf` and `usv sweep` interrupted while
//! they read their map exit 3 with "cancelled while …" on stderr and write no output.
//!
//! Why the outcome cannot depend on the machine's load. A SIGINT sent too early (before
//! the CLI installs its handler) kills the process by the signal; one sent too late (the
//! work done) finds nothing to cancel. So the test orders the events instead of timing
//! them:
//! 1. the map is a named pipe (FIFO) the test feeds: a valid PGM header, then pixels,
//!    64 KiB a millisecond, never the end of the image, so the CLI cannot get past
//!    reading its map;
//! 2. once 2 MiB are fed (more than the pipe holds), the CLI is inside its reading loop,
//!    which polls the flag once per MiB: the test checks that `/proc/PID/status` lists
//!    SIGINT among the caught signals (`SigCgt`: the handler is installed before any
//!    input is read) and only then sends SIGINT;
//! 3. the CLI can now only stop by being cancelled; it exits, the pipe loses its reader,
//!    the feeding stops.
//!
//! The one assumption left is that the CLI's Ctrl-C thread, which raises the flag, runs
//! within the [`FEED_FOR`] seconds of feeding (else the pipe ends, the CLI refuses the
//! image with exit 4 and the test fails with its message); no step waits on a guessed
//! delay.
#![cfg(target_os = "linux")]

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::mpsc;
use std::thread;
use std::time::{Duration, Instant};

use nix::sys::signal::{Signal, kill};
use nix::sys::stat::Mode;
use nix::unistd::{Pid, mkfifo};

/// How long the map is fed before the test gives up on the cancel (an upper bound, not a
/// delay: a cancelled CLI stops the feeding within a few milliseconds). At most 64 MiB a
/// second, so under the reader's 1 GiB file cap.
const FEED_FOR: Duration = Duration::from_secs(10);

/// The image the pipe claims (20 000 × 20 000); the reader reads the whole file before
/// decoding it, so only a run that is never cancelled gets to the size.
const PGM_HEADER: &[u8] = b"P5\n20000 20000\n255\n";

/// Pixels fed before the SIGINT: more than a pipe holds (64 KiB) and than the reader
/// takes between two polls (1 MiB), so that it has polled, and is reading, by then.
const FED_BEFORE_SIGINT: usize = 2 << 20;

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("usv-ctrl-c-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Whether process `pid` has a handler for SIGINT (bit 1 of `SigCgt`, a hexadecimal mask
/// of the caught signals, bit n−1 for signal n).
fn catches_sigint(pid: u32) -> bool {
    let Ok(status) = std::fs::read_to_string(format!("/proc/{pid}/status")) else {
        return false;
    };
    status
        .lines()
        .find_map(|l| l.strip_prefix("SigCgt:"))
        .and_then(|mask| u64::from_str_radix(mask.trim(), 16).ok())
        .is_some_and(|mask| mask & (1 << (Signal::SIGINT as i32 - 1)) != 0)
}

/// Writes the PGM header and then pixels into `fifo` until the reader goes away (the
/// write fails) or [`FEED_FOR`] passes; says on `fed` when [`FED_BEFORE_SIGINT`] bytes
/// are in.
fn feed(fifo: &Path, fed: mpsc::Sender<()>) {
    // Blocks until the CLI opens the pipe for reading.
    let Ok(mut pipe) = std::fs::OpenOptions::new().write(true).open(fifo) else {
        return;
    };
    if pipe.write_all(PGM_HEADER).is_err() {
        return;
    }
    let pixels = vec![254_u8; 64 << 10];
    let (started, mut written) = (Instant::now(), 0);
    while started.elapsed() < FEED_FOR {
        if pipe.write_all(&pixels).is_err() {
            return;
        }
        written += pixels.len();
        if written == FED_BEFORE_SIGINT {
            let _ = fed.send(());
        }
        thread::sleep(Duration::from_millis(1));
    }
}

/// Ends a [`feed`] of `fifo` whose reader is gone: if the CLI ended before it opened the
/// map (a failure), the feeder still waits in `open` for a reader, so one is opened
/// (without blocking) and closed at once, and the feeder's next write fails.
fn release(fifo: &Path, feeder: thread::JoinHandle<()>) {
    use std::os::unix::fs::OpenOptionsExt;
    drop(
        std::fs::OpenOptions::new()
            .read(true)
            .custom_flags(nix::fcntl::OFlag::O_NONBLOCK.bits())
            .open(fifo)
            .unwrap(),
    );
    feeder.join().unwrap();
}

/// Runs `usv ARGS` in a fresh folder holding `inputs` (name, text) and `map.pgm`, a pipe,
/// interrupts it as the module says, and checks the exit code, the message and that the
/// folder holds nothing new.
fn interrupted_while_reading(name: &str, args: &[&str], inputs: &[(&str, &str)], phase: &str) {
    let dir = temp_dir(name);
    for (file, text) in inputs {
        std::fs::write(dir.join(file), text).unwrap();
    }
    let fifo = dir.join("map.pgm");
    mkfifo(&fifo, Mode::S_IRUSR | Mode::S_IWUSR).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_usv"))
        .args(args)
        .current_dir(&dir)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let pid = child.id();
    let (fed, fed_enough) = mpsc::channel();
    let feeder = {
        let fifo = fifo.clone();
        thread::spawn(move || feed(&fifo, fed))
    };
    let waited = Instant::now();
    while fed_enough.recv_timeout(Duration::from_millis(1)).is_err() {
        let ended = child.try_wait().unwrap();
        if ended.is_some() || waited.elapsed() > FEED_FOR {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            release(&fifo, feeder);
            panic!(
                "usv {name} did not read its map ({ended:?}): {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
    }
    if !catches_sigint(pid) {
        let _ = child.kill();
        let _ = child.wait();
        release(&fifo, feeder);
        panic!("usv {name} reads its map without a Ctrl-C handler");
    }
    kill(Pid::from_raw(pid as i32), Signal::SIGINT).unwrap();
    let out = child.wait_with_output().unwrap();
    // The CLI is gone: the pipe has no reader, and the feeding stops.
    release(&fifo, feeder);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        out.status.code(),
        Some(3),
        "usv {name}: {:?}, stderr {stderr}",
        out.status
    );
    assert!(
        stderr.contains(&format!("cancelled while {phase}")),
        "usv {name}: stderr {stderr}"
    );
    let mut left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    left.sort();
    let mut given: Vec<_> = inputs.iter().map(|(f, _)| f.to_string()).collect();
    given.push("map.pgm".into());
    given.sort();
    assert_eq!(left, given, "usv {name} wrote outputs after Ctrl-C");
    std::fs::remove_dir_all(&dir).unwrap();
}

fn repo(path: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(path)
        .to_str()
        .unwrap()
        .to_owned()
}

#[test]
fn ctrl_c_while_usv_plan_reads_its_map_exits_3_and_writes_nothing() {
    let set = repo("primitives/gunnerus.usvp");
    interrupted_while_reading(
        "plan",
        &[
            "plan",
            "--map",
            "map.pgm",
            "--resolution",
            "1",
            "--primitives",
            &set,
            "--start",
            "100,100,0",
            "--goal",
            "900,900,0",
            "--json",
            "plan.json",
            "--svg",
            "plan.svg",
        ],
        &[],
        "reading the map",
    );
}

#[test]
fn ctrl_c_while_usv_apf_reads_its_map_exits_3_and_writes_nothing() {
    interrupted_while_reading(
        "apf",
        &[
            "apf",
            "--map",
            "map.pgm",
            "--resolution",
            "1",
            "--start",
            "100,100",
            "--goal",
            "900,900",
            "--json",
            "apf.json",
            "--svg",
            "apf.svg",
        ],
        &[],
        "reading the map",
    );
}

#[test]
fn ctrl_c_while_usv_sweep_reads_its_maps_exits_3_and_writes_nothing() {
    let sweep = "name = \"piped\"\nseed = 1\n[[map]]\npath = \"map.pgm\"\nresolution_m = 1.0\n\
                 [scenarios.random]\npairs_per_map = 1\nseparation_m = 100.0\n";
    interrupted_while_reading(
        "sweep",
        &["sweep", "sweep.toml", "--output", "runs.parquet", "--quiet"],
        &[("sweep.toml", sweep)],
        "reading the map",
    );
}
