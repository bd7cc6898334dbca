use super::*;
use lidar::Scan;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// A scan from `from` whose beams (one a degree) return from the given world points'
/// bearings at their ranges; every other beam returns nothing.
fn scan_of(from: Pose, points: &[[f64; 2]]) -> Scan {
    let n = 360;
    let increment = std::f64::consts::TAU / n as f64;
    let mut ranges = vec![f32::INFINITY; n];
    for p in points {
        let (dx, dy) = (p[0] - from.x, p[1] - from.y);
        let bearing = wrap_angle(dy.atan2(dx) - from.theta);
        let k = ((bearing + std::f64::consts::PI) / increment).round() as usize % n;
        ranges[k] = ranges[k].min(dx.hypot(dy) as f32);
    }
    Scan {
        time: 0.0,
        pose: from,
        angle_min: -std::f64::consts::PI,
        angle_increment: increment,
        ranges,
    }
}

/// How far a disk of `r` slides from `from` along `heading` before it touches a point:
/// by small steps, the oracle for the closed form.
fn slide(points: &[[f64; 2]], from: Pose, heading: f64, r: f64, cap: f64) -> f64 {
    let step = 1e-4;
    let mut d: f64 = 0.0;
    while d < cap {
        let (x, y) = (from.x + d * heading.cos(), from.y + d * heading.sin());
        if points.iter().any(|p| (p[0] - x).hypot(p[1] - y) < r) {
            return (d - step).max(0.0);
        }
        d += step;
    }
    cap
}

#[test]
fn the_free_corridor_is_where_a_sliding_disk_first_touches() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let from = Pose::new(0.0, 0.0, rng.random_range(-3.0..3.0));
        let points: Vec<[f64; 2]> = (0..6)
            .map(|_| [rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)])
            .filter(|p: &[f64; 2]| p[0].hypot(p[1]) > 0.3)
            .collect();
        let e = Explorer::new(0.3, 3.5, from);
        let heading = rng.random_range(-3.2..3.2);
        let free = e.free(&points, from, heading);
        let oracle = slide(&points, from, heading, 0.3, 3.2);
        assert!((free - oracle).abs() < 2e-4, "{free} {oracle} {points:?}");
    }
}

#[test]
fn a_leg_goes_where_it_is_free_and_away_from_where_it_has_been() {
    // A wall 1 m ahead (east), nothing elsewhere: the leg turns away from it.
    let from = Pose::new(0.0, 0.0, 0.0);
    let wall: Vec<[f64; 2]> = (-40..=40).map(|k| [1.0, f64::from(k) * 0.05]).collect();
    let mut e = Explorer::new(0.3, 3.5, from);
    e.observe(&scan_of(from, &wall), from, false, 0.0);
    let leg = e.leg.expect("a free direction");
    assert!(leg.heading.cos() < 0.5, "{}", leg.heading);
    assert!(leg.length >= MIN_LEG && leg.length <= LEG);
    let end = [
        leg.length * leg.heading.cos(),
        leg.length * leg.heading.sin(),
    ];
    assert!(slide(&wall, from, leg.heading, 0.3, 4.0) >= leg.length);
    // Driven to its end, the next leg does not come straight back.
    let there = Pose::new(end[0], end[1], leg.heading);
    let mut driven = from;
    while progress(&leg, driven) < leg.length {
        let c = e.command(driven, 0.5);
        driven = model::integrate(driven, c, 0.05);
    }
    assert!(driven.distance(&there) < 0.05, "{driven:?} {there:?}");
    e.observe(&scan_of(driven, &wall), driven, false, 10.0);
    let next = e.leg.expect("open floor");
    let back = wrap_angle(next.heading - leg.heading - std::f64::consts::PI);
    assert!(back.abs() > 0.5, "{} then {}", leg.heading, next.heading);
    assert!((e.driven(driven) - leg.length).abs() < 0.05);
}

#[test]
fn boxed_in_it_turns_in_place() {
    let from = Pose::new(0.0, 0.0, 0.0);
    let ring: Vec<[f64; 2]> = (0..120)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::TAU / 120.0;
            [0.8 * a.cos(), 0.8 * a.sin()]
        })
        .collect();
    let mut e = Explorer::new(0.3, 3.5, from);
    e.observe(&scan_of(from, &ring), from, false, 0.0);
    assert!(e.leg.is_none());
    assert_eq!(e.command(from, 0.5), Command::new(0.0, 0.5));
}

#[test]
fn held_by_the_monitor_it_chooses_another_leg() {
    let from = Pose::new(0.0, 0.0, 0.0);
    let mut e = Explorer::new(0.3, 3.5, from);
    e.observe(&scan_of(from, &[]), from, false, 0.0);
    let first = e.leg.unwrap();
    e.observe(&scan_of(from, &[]), from, true, 1.0);
    assert_eq!(e.leg, Some(first));
    e.observe(&scan_of(from, &[]), from, true, 3.5);
    // Ended where it stood (no progress) and another chosen.
    assert_eq!(e.corners.len(), 2);
    assert!(e.leg.is_some());
}

#[test]
fn the_way_back_retraces_the_track_to_the_start() {
    let start = Pose::new(1.0, 2.0, 0.3);
    let mut e = Explorer::new(0.3, 3.5, start);
    e.corners.push(Pose::new(2.0, 2.0, 0.0));
    e.corners.push(Pose::new(2.0, 3.0, 1.57));
    let now = Pose::new(1.5, 3.0, 3.0);
    // The map is the odometry frame moved by a small correction.
    let to_map = Pose::new(0.02, -0.01, 0.01);
    let motions = e.way_back(now, to_map, start);
    let mut at = to_map.compose(now);
    let mut corners = Vec::new();
    for m in &motions {
        at = model::integrate(at, m.command, m.duration);
        if m.command.v != 0.0 {
            corners.push(at);
        }
    }
    assert_eq!(corners.len(), 3);
    for (c, odom) in corners.iter().zip([e.corners[2], e.corners[1]]) {
        assert!(c.distance(&to_map.compose(odom)) < 1e-9);
    }
    assert!(at.distance(&start) < 1e-9);
    assert!(wrap_angle(at.theta - start.theta).abs() < 1e-9);
}

/// The likelihood field of an 8 m × 4 m walled room of 5 cm cells with one box at its
/// east end, (6.5–7, 1.5–2.5 m).
fn room_with_a_box_east() -> Arc<LikelihoodField> {
    use geometry::{Cell, GridObstacles, OccupancyGrid, World};
    let (n, m) = (160, 80);
    let cells = (0..n * m)
        .map(|k| {
            let (i, j) = (k % n, k / n);
            let wall = i == 0 || j == 0 || i == n - 1 || j == m - 1;
            let boxed = (130..140).contains(&i) && (30..50).contains(&j);
            if wall || boxed {
                Cell::Occupied
            } else {
                Cell::Free
            }
        })
        .collect();
    let grid = OccupancyGrid::new(n, m, 0.05, [0.0, 0.0], cells).unwrap();
    let world = World::on_map(GridObstacles::new(grid, false), vec![]);
    let model = localization::SensorModel {
        range_max: 3.5,
        ..localization::LocalizationConfig::DEFAULT.sensor
    };
    Arc::new(LikelihoodField::new(&world, &model).unwrap())
}

#[test]
fn rivals_disagree_where_the_map_differs_between_them() {
    let field = room_with_a_box_east();
    // The robot is at (4, 2) facing east, or, turned half round, at the same spot
    // facing west: the room's walls agree, the box does not.
    let own = Pose::new(4.0, 2.0, 0.0);
    let rival = Pose::new(4.0, 2.0, std::f64::consts::PI);
    let same = Rivals {
        field: field.clone(),
        own,
        rival: own,
    };
    assert_eq!(same.disagreement(Pose::new(0.0, 0.0, 0.0), 3.5), 0.0);
    let rivals = Rivals { field, own, rival };
    // Odometry's origin is where the robot stands. Ahead (towards the box, on the
    // estimate) they differ more than behind.
    let ahead = rivals.disagreement(Pose::new(1.5, 0.0, 0.0), 3.5);
    let behind = rivals.disagreement(Pose::new(-1.5, 0.0, 0.0), 3.5);
    let beside = rivals.disagreement(Pose::new(0.0, 1.0, 0.0), 3.5);
    assert!(ahead > 0.0 && behind > 0.0, "{ahead} {behind}");
    assert!(
        (ahead - behind).abs() < 1e-9,
        "a half turn is symmetric: {ahead} {behind}"
    );
    assert!(ahead > beside, "{ahead} {beside}");
    // And a leg chosen in open floor goes where they differ.
    let from = Pose::new(0.0, 0.0, std::f64::consts::FRAC_PI_2);
    let mut e = Explorer::new(0.3, 3.5, from);
    e.rivals(Some(rivals));
    e.observe(&scan_of(from, &[]), from, false, 0.0);
    let leg = e.leg.unwrap();
    assert!(leg.heading.cos().abs() > 0.7, "{}", leg.heading);
}
