//! Where a path first meets what was seen, the map left out.
//!
//! The path being followed was planned on the map (every replan too, on the map and what
//! was seen): the planner proved it clear of the map at the inflation it used. Checking it
//! against the map again proves nothing new and can refute the proof: on a map the
//! distance is a lower bound up to a cell below the truth, and not a continuous one, so
//! the same stretch stepped from other points may dip under the inflation the planner's
//! steps stayed above. On coarse cells it does, and the robot held still on the path the
//! planner gave it. So only what the map does not hold blocks the path.

use geometry::{PathContact, Shapes};
use model::{Path, Pose};

/// Where a disk of `radius` following `path` from its time `from` first comes within
/// [`CONTACT_EPS`] of one of `shapes`, as [`geometry::World::path_contact`] gives it.
/// `None` when it touches none.
pub(crate) fn path_contact(
    shapes: &Shapes,
    path: &Path,
    from: f64,
    radius: f64,
) -> Option<PathContact> {
    if shapes.is_empty() {
        return None;
    }
    let clearance = |p: Pose| shapes.signed_distance(p.x, p.y) - radius;
    geometry::path_contact_along(path, from, |pose, command, dt| {
        geometry::advance(pose, command, dt, clearance)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::{Obstacle, World};
    use model::{Command, Motion};

    #[test]
    fn agrees_with_the_world_on_shapes() {
        let shapes = vec![
            Obstacle::rectangle([4.0, 4.0], [0.4, 0.4], 0.3).unwrap(),
            Obstacle::cylinder([6.0, 3.2], 0.2).unwrap(),
        ];
        let world = World::new(12.0, 8.0, shapes.clone()).unwrap();
        // Through the box, round to the right past the cylinder, and down.
        let motions = [
            Motion::new(Command::new(1.0, 0.0), 4.0),
            Motion::new(Command::new(1.0, -1.5), 1.0),
            Motion::new(Command::new(1.0, 0.0), 2.0),
        ];
        let robot = model::Robot::TURTLEBOT3_WAFFLE;
        let (path, _) = trajectory::time_path(Pose::new(1.0, 4.0, 0.0), &motions, &robot, 0.05);
        let past_box = path.duration() * 0.7;
        for (from, radius) in [(0.0, 0.3), (0.0, 0.05), (past_box, 0.3), (past_box, 0.05)] {
            assert_eq!(
                path_contact(&Shapes::new(shapes.clone()), &path, from, radius),
                world.path_contact(&path, from, radius),
                "from {from}, radius {radius}"
            );
        }
        let indexed = Shapes::new(shapes);
        assert!(path_contact(&indexed, &path, past_box, 0.05).is_none());
        assert!(path_contact(&indexed, &path, past_box, 0.3).is_some());
        assert_eq!(
            path_contact(&Shapes::new(Vec::new()), &path, 0.0, 0.3),
            None
        );
    }
}
