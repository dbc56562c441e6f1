//! Cancelling the readers mid-way: a map's file, its image rows (PGM, PNG), its cost image
//! and a free-space table poll the flag as they go. A countdown flag
//! ([`Cancel::after_polls`]) cancels at a chosen poll, so every test is the same on a busy
//! machine: the number of polls a reading makes is counted first, then the reading is
//! cancelled at polls spread over that count (each must end with the cancelled error), and
//! given all its polls it gives the uncancelled answer. Behaviour only, never timing.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicU64;

use usv_lattice::cancel::Cancel;
use usv_lattice::cancel::polls::{count as count_polls, spread as spread_polls};
use usv_lattice::map::{
    Interpretation, LoadOptions, MapError, Occupancy, OccupancyMap, Origin, south_first_rows,
};
use usv_lattice::search::{FreeSpaceTable, TableError};

/// A `width × height` P5 PGM whose grey levels make free, occupied and unknown cells.
fn pgm(width: usize, height: usize) -> Vec<u8> {
    let mut bytes = format!("P5\n{width} {height}\n255\n").into_bytes();
    bytes.extend((0..width * height).map(|i| [254u8, 0, 205][(i / 7 + i / width) % 3]));
    bytes
}

fn decode(bytes: &[u8], cancel: Cancel<'_>) -> Result<OccupancyMap, MapError> {
    let options = LoadOptions {
        cancel,
        ..LoadOptions::default()
    };
    OccupancyMap::from_image_bytes(
        bytes,
        Path::new("big.pgm"),
        0.5,
        Origin::default(),
        &Interpretation::default(),
        &options,
    )
}

fn assert_cancelled_in(r: Result<OccupancyMap, MapError>, file: &str, at: u64) {
    match r {
        Err(MapError::Cancelled { path }) => assert!(path.ends_with(file), "{path:?}"),
        other => panic!("cancelled at poll {at}: {:?}", other.map(|m| m.width())),
    }
}

#[test]
fn a_pgm_is_cancelled_at_every_row_and_decodes_whole_when_not() {
    let (width, height) = (300, 2000);
    let bytes = pgm(width, height);
    let plain = decode(&bytes, Cancel::NEVER).unwrap();
    let (total, whole) = count_polls(|c| decode(&bytes, c));
    assert_eq!(whole.unwrap(), plain);
    // once a row at least: the wait after a raise is one row's work
    assert!(total >= height as u64, "{total} polls for {height} rows");
    for at in spread_polls(total) {
        let left = AtomicU64::new(at);
        assert_cancelled_in(decode(&bytes, Cancel::after_polls(&left)), "big.pgm", at);
    }
    let left = AtomicU64::new(total);
    assert_eq!(decode(&bytes, Cancel::after_polls(&left)).unwrap(), plain);
}

#[test]
fn a_plain_pgm_and_a_png_poll_once_a_row() {
    let (width, height) = (40, 600);
    let cells: Vec<Occupancy> = (0..width * height)
        .map(|i| [Occupancy::Free, Occupancy::Occupied, Occupancy::Unknown][i % 3])
        .collect();
    let map = OccupancyMap::from_cells(width as u32, height as u32, 0.5, Origin::default(), cells)
        .unwrap();
    let png = map.to_png_bytes().unwrap();
    let mut plain_pgm = format!("P2\n{width} {height}\n255\n").into_bytes();
    for i in 0..width * height {
        plain_pgm.extend(format!("{}\n", [254, 0, 205][i % 3]).bytes());
    }
    for bytes in [&png, &plain_pgm] {
        let (total, whole) = count_polls(|c| decode(bytes, c));
        let whole = whole.unwrap();
        assert_eq!(whole.cells().len(), width * height);
        assert!(total >= height as u64, "{total} polls for {height} rows");
        for at in spread_polls(total) {
            let left = AtomicU64::new(at);
            assert_cancelled_in(decode(bytes, Cancel::after_polls(&left)), "big.pgm", at);
        }
    }
}

fn temp_dir(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("usv-cancel-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_ros_map_with_a_cost_image_is_cancelled_in_the_file_the_image_and_the_costs() {
    let (width, height) = (1200u32, 900u32);
    let costs: Vec<u8> = (0..width * height)
        .map(|i| [0u8, 40, 120, 252, 254, 255][(i as usize / 5 + i as usize / 1200) % 6])
        .collect();
    let graded = OccupancyMap::from_costs(width, height, 1.0, Origin::default(), costs).unwrap();
    let dir = temp_dir("ros");
    let yaml = dir.join("graded.yaml");
    graded.save_ros_yaml(&yaml).unwrap();
    let load = |cancel: Cancel<'_>| {
        let options = LoadOptions {
            cancel,
            ..LoadOptions::default()
        };
        OccupancyMap::load_ros_yaml_with(&yaml, &options)
    };
    let plain = OccupancyMap::load_ros_yaml(&yaml).unwrap();
    assert_eq!(plain.costs(), graded.costs());
    let (total, whole) = count_polls(load);
    assert_eq!(whole.unwrap(), plain);
    // both images' rows
    assert!(total >= 2 * u64::from(height), "{total} polls");
    for at in spread_polls(total) {
        let left = AtomicU64::new(at);
        assert!(
            matches!(
                load(Cancel::after_polls(&left)),
                Err(MapError::Cancelled { .. })
            ),
            "poll {at} of {total}"
        );
    }
    // the last polls are in the cost image, after the occupancy is decoded
    let left = AtomicU64::new(total - u64::from(height) / 2);
    match load(Cancel::after_polls(&left)) {
        Err(MapError::Cancelled { path }) => assert!(path.ends_with("graded.cost.png"), "{path:?}"),
        other => panic!("{:?}", other.map(|m| m.width())),
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_large_image_file_is_read_a_mib_at_a_time() {
    // 3000 × 2000 bytes of raster: about 5.7 MiB read before the decoding starts
    let bytes = pgm(3000, 2000);
    let dir = temp_dir("file");
    let path = dir.join("big.pgm");
    std::fs::write(&path, &bytes).unwrap();
    let load = |cancel: Cancel<'_>| {
        let options = LoadOptions {
            cancel,
            ..LoadOptions::default()
        };
        let plain = Interpretation::default();
        OccupancyMap::from_image_with(&path, 0.5, Origin::default(), &plain, &options)
    };
    let (total, whole) = count_polls(load);
    assert_eq!(whole.unwrap(), decode(&bytes, Cancel::NEVER).unwrap());
    let mib = bytes.len() as u64 >> 20;
    assert!(total >= 2000 + mib, "{total} polls");
    // cancelled while the file is read: the first polls, before any row
    for at in 0..=mib {
        let left = AtomicU64::new(at);
        assert_cancelled_in(load(Cancel::after_polls(&left)), "big.pgm", at);
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn array_rows_are_flipped_with_a_poll_a_row() {
    let values: Vec<u16> = (0..50 * 400).map(|i| i as u16).collect();
    let (total, rows) = count_polls(|c| south_first_rows(&values, 50, |&v| v, c));
    let rows = rows.unwrap();
    assert_eq!(&rows[..50], &values[values.len() - 50..]);
    assert!(total >= 400);
    for at in spread_polls(total) {
        let left = AtomicU64::new(at);
        assert!(south_first_rows(&values, 50, |&v| v, Cancel::after_polls(&left)).is_err());
    }
}

#[test]
fn a_free_space_table_is_cancelled_while_checksummed_and_decoded() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../primitives/gunnerus.usvp");
    let contents = usv_lattice::format::read_usvp_contents(&std::fs::read(path).unwrap()).unwrap();
    let table = contents
        .set
        .free_space
        .expect("the shipped set has its table");
    let bytes = table.to_bytes();
    let (total, whole) = count_polls(|c| FreeSpaceTable::parse_cancellable(&bytes, c));
    assert_eq!(&whole.unwrap(), &*table);
    // a poll per MiB checksummed and per MiB of values, and one before and after
    let mib = bytes.len() as u64 >> 20;
    assert!(
        total > 2 * mib + 1,
        "{total} polls for {} bytes",
        bytes.len()
    );
    for at in spread_polls(total) {
        let left = AtomicU64::new(at);
        assert_eq!(
            FreeSpaceTable::parse_cancellable(&bytes, Cancel::after_polls(&left)),
            Err(TableError::Cancelled),
            "poll {at} of {total}"
        );
    }
}

#[test]
fn an_interlaced_png_is_cancelled_in_its_passes_and_decodes_as_the_plain_image() {
    let (width, height) = (300, 400);
    let grey = pgm(width, height);
    let px = &grey[grey.len() - width * height..];
    let bytes = usv_lattice::map::interlaced_png::interlaced_grey_png(width, height, px);
    let plain = decode(&grey, Cancel::NEVER).unwrap();
    let (total, whole) = count_polls(|c| decode(&bytes, c));
    assert_eq!(whole.unwrap(), plain);
    // Adam7's 15 rows per 8 image rows are each polled, then the image rows
    let pass_rows = (height as u64 * 15).div_ceil(8);
    assert!(total >= pass_rows + height as u64, "{total} polls");
    for at in spread_polls(total) {
        let left = AtomicU64::new(at);
        assert_cancelled_in(decode(&bytes, Cancel::after_polls(&left)), "big.pgm", at);
    }
    // cancelled in the passes, before the first image row
    let left = AtomicU64::new(pass_rows / 2);
    assert_cancelled_in(
        decode(&bytes, Cancel::after_polls(&left)),
        "big.pgm",
        pass_rows / 2,
    );
}
