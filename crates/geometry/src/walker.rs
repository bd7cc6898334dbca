//! People walking by: disks that walk a route of waypoints at a steady speed, back and
//! forth. They are part of the world the robot drives in, never of what a planner is told,
//! and they move: the static distance queries leave them out, and the simulator and the
//! lidar ask where they are at a time.

use crate::{GeometryError, finite, positive};

/// A disk walking `waypoints` at `speed`, turning back at either end.
#[derive(Debug, Clone, PartialEq)]
pub struct Walker {
    radius: f64,
    speed: f64,
    waypoints: Vec<[f64; 2]>,
    /// Distance along the route to each waypoint (m).
    along: Vec<f64>,
}

impl Walker {
    /// A walker; one waypoint makes it stand.
    ///
    /// # Errors
    /// When the radius is not positive, the speed negative, a coordinate not finite, or
    /// there is no waypoint.
    pub fn new(radius: f64, speed: f64, waypoints: Vec<[f64; 2]>) -> Result<Self, GeometryError> {
        positive("radius", radius)?;
        if !(speed.is_finite() && speed >= 0.0) {
            return Err(GeometryError::BadWalker(format!(
                "speed must be a finite number of at least 0, got {speed}"
            )));
        }
        if waypoints.is_empty() {
            return Err(GeometryError::BadWalker(
                "waypoints: a walker needs one at least".into(),
            ));
        }
        for w in &waypoints {
            finite("waypoints", w[0])?;
            finite("waypoints", w[1])?;
        }
        let mut along = vec![0.0];
        for w in waypoints.windows(2) {
            let last = *along.last().expect("starts with one");
            along.push(last + (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]));
        }
        Ok(Self {
            radius,
            speed,
            waypoints,
            along,
        })
    }

    /// A walker crossing `point` along `direction` (rad), from `reach` metres on one side
    /// to `reach` on the other and back: a person crossing a path.
    ///
    /// # Errors
    /// As [`Walker::new`].
    pub fn across(
        point: [f64; 2],
        direction: f64,
        reach: f64,
        radius: f64,
        speed: f64,
    ) -> Result<Self, GeometryError> {
        let (s, c) = direction.sin_cos();
        let route = vec![
            [point[0] + reach * c, point[1] + reach * s],
            [point[0] - reach * c, point[1] - reach * s],
        ];
        Self::new(radius, speed, route)
    }

    /// Its radius (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// Its speed (m/s).
    pub fn speed(&self) -> f64 {
        self.speed
    }

    /// Its route.
    pub fn waypoints(&self) -> &[[f64; 2]] {
        &self.waypoints
    }

    /// Where its centre is at time `t` (s).
    pub fn at(&self, t: f64) -> [f64; 2] {
        let total = *self.along.last().expect("at least one waypoint");
        if total == 0.0 || !t.is_finite() {
            return self.waypoints[0];
        }
        // Out along the route and back: a period of twice its length.
        let mut s = (self.speed * t.max(0.0)).rem_euclid(2.0 * total);
        if s > total {
            s = 2.0 * total - s;
        }
        let k = self
            .along
            .partition_point(|&a| a <= s)
            .clamp(1, self.along.len() - 1);
        let (a, b) = (self.waypoints[k - 1], self.waypoints[k]);
        let span = self.along[k] - self.along[k - 1];
        let f = if span > 0.0 {
            (s - self.along[k - 1]) / span
        } else {
            0.0
        };
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }

    /// Where a ray from `origin` along the unit `dir` meets it at time `t`, if within `max`.
    pub fn ray_cast(&self, origin: [f64; 2], dir: [f64; 2], max: f64, t: f64) -> Option<f64> {
        let c = self.at(t);
        let (px, py) = (c[0] - origin[0], c[1] - origin[1]);
        let along = px * dir[0] + py * dir[1];
        let across2 = px * px + py * py - along * along;
        let r2 = self.radius * self.radius;
        if px * px + py * py <= r2 {
            return Some(0.0);
        }
        if along < 0.0 || across2 > r2 {
            return None;
        }
        let hit = along - (r2 - across2).sqrt();
        (hit <= max).then_some(hit)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn walks_out_and_back() {
        let w = Walker::new(0.25, 0.5, vec![[0.0, 0.0], [2.0, 0.0], [2.0, 1.0]]).unwrap();
        assert_eq!(w.at(0.0), [0.0, 0.0]);
        assert_eq!(w.at(2.0), [1.0, 0.0]);
        assert_eq!(w.at(5.0), [2.0, 0.5]);
        assert_eq!(w.at(6.0), [2.0, 1.0]); // the far end after 3 m
        assert_eq!(w.at(8.0), [2.0, 0.0]); // and back
        assert_eq!(w.at(12.0), [0.0, 0.0]);
        let standing = Walker::new(0.3, 1.0, vec![[1.0, 1.0]]).unwrap();
        assert_eq!(standing.at(7.0), [1.0, 1.0]);
    }

    #[test]
    fn a_ray_meets_the_disk_where_it_is() {
        let w = Walker::new(0.5, 1.0, vec![[2.0, 0.0], [2.0, 10.0]]).unwrap();
        assert!((w.ray_cast([0.0, 0.0], [1.0, 0.0], 10.0, 0.0).unwrap() - 1.5).abs() < 1e-12);
        assert_eq!(w.ray_cast([0.0, 0.0], [1.0, 0.0], 10.0, 5.0), None); // it walked away
    }
}
