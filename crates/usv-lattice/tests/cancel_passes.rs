//! Cancelling the passes over a map's cells mid-way: building a map from costs, its
//! blocked cells, the cost layer's distance field the search prepares, the obstacles of a
//! potential field, and reading an SBPL environment's grid and an `.mprim` set. Each poll a
//! row (or a primitive, or 1024 poses), so
//! the wait after a raise is a row's work whatever the map's size. A countdown flag
//! ([`Cancel::after_polls`]) cancels at a chosen poll: the polls of an uncancelled run are
//! counted, then the run is cancelled at polls spread over them (each must end with the
//! cancelled error) and given all of them it gives the uncancelled answer. Behaviour only,
//! never timing.

use usv_lattice::cancel::polls::{at as poll_at, count as count_polls, spread as spread_polls};
use usv_lattice::cancel::{Cancel, Cancelled};
use usv_lattice::format::{
    MAX_MPRIM_BYTES, read_mprim, read_mprim_cancellable, read_mprim_file, read_sbpl_env,
    read_sbpl_env_cancellable, sbpl_env_to_string,
};
use usv_lattice::map::{MapError, ObstacleComponents, OccupancyMap, Origin};
use usv_lattice::search::MapObstacles;

const W: u32 = 240;
const H: u32 = 300;

/// Graded costs with lethal islands: free water, shallows of costs 1..=200, obstacles.
fn graded_costs() -> Vec<u8> {
    (0..W * H)
        .map(|i| {
            let (c, r) = (i % W, i / W);
            if (c / 20 + r / 25).is_multiple_of(5) && c % 20 > 4 {
                254
            } else if (c + r).is_multiple_of(7) {
                ((c * 3 + r) % 200 + 1) as u8
            } else {
                0
            }
        })
        .collect()
}

fn binary(costs: &[u8]) -> Vec<u8> {
    costs
        .iter()
        .map(|&c| if c == 254 { 254 } else { 0 })
        .collect()
}

fn from_costs(costs: &[u8], cancel: Cancel<'_>) -> Result<OccupancyMap, MapError> {
    OccupancyMap::from_costs_cancellable(W, H, 1.0, Origin::default(), costs.to_vec(), cancel)
}

#[test]
fn a_map_from_costs_polls_in_each_pass_over_its_cells() {
    let costs = graded_costs();
    let plain = OccupancyMap::from_costs(W, H, 1.0, Origin::default(), costs.clone()).unwrap();
    let (total, whole) = count_polls(|c| from_costs(&costs, c));
    assert_eq!(whole.unwrap(), plain);
    // the classes and the blocked cells: a poll a row each
    assert!(total >= 2 * u64::from(H), "{total} polls");
    for at in spread_polls(total) {
        match poll_at(at, |c| from_costs(&costs, c)) {
            Err(MapError::Cancelled { path }) => assert!(path.ends_with("<costs>"), "{path:?}"),
            other => panic!("poll {at} of {total}: {:?}", other.map(|m| m.width())),
        }
    }
    assert_eq!(poll_at(total, |c| from_costs(&costs, c)).unwrap(), plain);
}

#[test]
fn the_cost_layer_the_search_prepares_is_polled_a_row_at_a_time() {
    let graded = OccupancyMap::from_costs(W, H, 1.0, Origin::default(), graded_costs()).unwrap();
    let plain =
        OccupancyMap::from_costs(W, H, 1.0, Origin::default(), binary(&graded_costs())).unwrap();
    let prepare = |map: &OccupancyMap, c: Cancel<'_>| MapObstacles::new_cancellable(map.clone(), c);
    let (binary_polls, _) = count_polls(|c| prepare(&plain, c).map(|_| ()));
    let (graded_polls, whole) = count_polls(|c| prepare(&graded, c).map(|o| o.map().clone()));
    assert_eq!(whole.unwrap(), graded);
    // beyond the clearance field: the traversal costs, the mask and the cost field's passes
    assert!(
        graded_polls >= binary_polls + 3 * u64::from(H),
        "{graded_polls} polls graded, {binary_polls} binary"
    );
    for at in spread_polls(graded_polls) {
        assert!(
            matches!(
                poll_at(at, |c| prepare(&graded, c).map(|_| ())),
                Err(Cancelled)
            ),
            "poll {at} of {graded_polls}"
        );
    }
    // the last polls are in the cost layer, after the clearance field
    for at in [graded_polls - u64::from(H), graded_polls - u64::from(H) / 2] {
        assert!(poll_at(at, |c| prepare(&graded, c).map(|_| ())).is_err());
    }
}

#[test]
fn the_obstacles_of_a_potential_field_are_cancelled_in_the_map_and_in_each_obstacle() {
    let map =
        OccupancyMap::from_costs(W, H, 1.0, Origin::default(), binary(&graded_costs())).unwrap();
    let plain = ObstacleComponents::new(&map, 40.0);
    assert!(plain.len() > 10, "{} obstacles", plain.len());
    let (total, whole) = count_polls(|c| ObstacleComponents::new_cancellable(&map, 40.0, c));
    assert_eq!(whole.unwrap(), plain);
    // the map's rows, and each obstacle's closest-point field row by row
    assert!(
        total >= u64::from(H) + plain.len() as u64 * 3,
        "{total} polls"
    );
    for at in spread_polls(total) {
        assert_eq!(
            poll_at(at, |c| ObstacleComponents::new_cancellable(&map, 40.0, c)),
            Err(Cancelled),
            "poll {at} of {total}"
        );
    }
}

#[test]
fn an_sbpl_grid_is_cancelled_line_by_line_and_its_cost_map_row_by_row() {
    let (w, h) = (200usize, 350usize);
    let mut text = format!(
        "discretization(cells): {w} {h}\nobsthresh: 254\ncost_inscribed_thresh: 253\n\
         cost_possibly_circumscribed_thresh: 128\ncellsize(meters): 0.5\n\
         nominalvel(mpersecs): 1.0\ntimetoturn45degsinplace(secs): 2.0\n\
         start(meters,rads): 1.0 1.0 0\nend(meters,rads): 90.0 150.0 0\nenvironment:\n"
    );
    for r in 0..h {
        let row: Vec<String> = (0..w)
            .map(|c| {
                if (c / 9 + r / 11) % 6 == 5 {
                    "254"
                } else {
                    ["0", "12", "0", "40"][(c + r) % 4]
                }
                .to_string()
            })
            .collect();
        text.push_str(&row.join(" "));
        text.push('\n');
    }
    let plain = read_sbpl_env(&text).unwrap();
    assert_eq!(
        sbpl_env_to_string(&plain).lines().count(),
        text.lines().count()
    );
    let (total, whole) = count_polls(|c| read_sbpl_env_cancellable(&text, c));
    let whole = whole.unwrap();
    assert_eq!(whole.cells, plain.cells);
    assert!(total >= h as u64, "{total} polls for {h} lines");
    for at in spread_polls(total) {
        let e = poll_at(at, |c| read_sbpl_env_cancellable(&text, c)).unwrap_err();
        assert!(e.is_cancelled(), "poll {at} of {total}: {e}");
    }
    let map = plain.cost_map(false).unwrap();
    let (total, built) = count_polls(|c| plain.cost_map_cancellable(false, c));
    assert_eq!(built.unwrap(), map);
    // the values' pass, the classes' and the blocked cells'
    assert!(total >= 3 * h as u64, "{total} polls");
    for at in spread_polls(total) {
        let e = poll_at(at, |c| plain.cost_map_cancellable(false, c)).unwrap_err();
        assert!(e.is_cancelled(), "poll {at} of {total}: {e}");
    }
}

/// Three straight primitives of 2 500 poses each: polled once a primitive and every 1 024
/// poses, so a long primitive is no longer than 1 024 poses' work between polls.
#[test]
fn an_mprim_set_is_cancelled_per_primitive_and_within_long_primitives() {
    let np = 2500;
    let mut text =
        String::from("resolution_m: 1.0\nnumberofangles: 1\ntotalnumberofprimitives: 3\n");
    for id in 0..3 {
        text.push_str(&format!(
            "primID: {id}\nstartangle_c: 0\nendpose_c: {} 0 0\nadditionalactioncostmult: 1\n\
             intermediateposes: {np}\n",
            10 + id
        ));
        for i in 0..np {
            let x = f64::from(10 + id) * i as f64 / (np - 1) as f64;
            text.push_str(&format!("{x} 0.0 0.0\n"));
        }
    }
    let plain = read_mprim(&text).unwrap();
    let (total, whole) = count_polls(|c| read_mprim_cancellable(&text, c));
    assert_eq!(whole.unwrap(), plain);
    // one before the header, one a primitive, two within each primitive's poses
    assert_eq!(total, 1 + 3 + 3 * 2, "{total} polls");
    for at in spread_polls(total) {
        let e = poll_at(at, |c| read_mprim_cancellable(&text, c)).unwrap_err();
        assert!(e.is_cancelled(), "poll {at} of {total}: {e}");
    }
}

/// A file over the cap is refused from its size, before any of it is read (a sparse file:
/// no disk is used).
#[test]
fn an_mprim_file_over_the_cap_is_refused_unread() {
    let path = std::env::temp_dir().join(format!("usv-big-{}.mprim", std::process::id()));
    let file = std::fs::File::create(&path).unwrap();
    file.set_len(MAX_MPRIM_BYTES + 1).unwrap();
    let e = read_mprim_file(&path).unwrap_err();
    std::fs::remove_file(&path).unwrap();
    assert!(!e.is_cancelled());
    assert!(e.to_string().contains("byte limit"), "{e}");
}
