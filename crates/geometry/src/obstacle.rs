//! Obstacles: cylinders, boxes with a yaw and convex polygons, as parry2d shapes, with
//! their exact signed distance, bounding box and ray casts.

use super::*;

/// What an obstacle is, as the scenario file describes it.
#[derive(Debug, Clone, PartialEq)]
pub enum ObstacleKind {
    /// A vertical cylinder.
    Cylinder {
        /// Centre (m).
        center: [f64; 2],
        /// Radius (m).
        radius: f64,
    },
    /// A rectangle of `size = [length, width]` centred at `center`, rotated by `yaw`.
    Box {
        /// Centre (m).
        center: [f64; 2],
        /// Length along the yawed x axis, width along the yawed y axis (m).
        size: [f64; 2],
        /// Rotation (rad).
        yaw: f64,
    },
    /// A convex polygon, vertices counter-clockwise.
    Polygon {
        /// Vertices (m), counter-clockwise.
        vertices: Vec<[f64; 2]>,
    },
}

#[derive(Debug, Clone)]
pub(crate) enum Shape {
    Ball(Ball),
    Cuboid(Cuboid),
    Polygon(ConvexPolygon),
}

/// One obstacle: its description and the parry2d shape placed in the room.
#[derive(Debug, Clone)]
pub struct Obstacle {
    pub(crate) kind: ObstacleKind,
    pub(crate) shape: Shape,
    pub(crate) pose: Iso,
    /// A circle holding the shape, `(centre, radius)`: a ray that misses it misses the
    /// shape, so most shapes need no exact ray cast.
    pub(crate) bound: ([f64; 2], f64),
}

impl Obstacle {
    /// A cylinder of `radius` at `center`.
    ///
    /// # Errors
    /// When the radius is not positive or a coordinate is not finite.
    pub fn cylinder(center: [f64; 2], radius: f64) -> Result<Self, GeometryError> {
        finite("center", center[0])?;
        finite("center", center[1])?;
        positive("radius", radius)?;
        Ok(Self {
            kind: ObstacleKind::Cylinder { center, radius },
            shape: Shape::Ball(Ball::new(radius)),
            pose: Iso::new(Vector::new(center[0], center[1]), 0.0),
            bound: (center, radius),
        })
    }

    /// A `size = [length, width]` rectangle centred at `center`, rotated by `yaw`.
    ///
    /// # Errors
    /// When a side is not positive or a coordinate is not finite.
    pub fn rectangle(center: [f64; 2], size: [f64; 2], yaw: f64) -> Result<Self, GeometryError> {
        finite("center", center[0])?;
        finite("center", center[1])?;
        positive("size", size[0])?;
        positive("size", size[1])?;
        finite("yaw", yaw)?;
        Ok(Self {
            kind: ObstacleKind::Box { center, size, yaw },
            shape: Shape::Cuboid(Cuboid::new(Vector::new(size[0] / 2.0, size[1] / 2.0))),
            pose: Iso::new(Vector::new(center[0], center[1]), yaw),
            bound: (center, 0.5 * size[0].hypot(size[1])),
        })
    }

    /// A convex polygon; the vertices may come in either orientation.
    ///
    /// # Errors
    /// When there are fewer than three vertices, a coordinate is not finite, or the
    /// polygon is not convex or has no area.
    pub fn polygon(vertices: &[[f64; 2]]) -> Result<Self, GeometryError> {
        if vertices.len() < 3 {
            return Err(GeometryError::BadPolygon(format!(
                "{} vertices, need at least 3",
                vertices.len()
            )));
        }
        for v in vertices {
            finite("vertices", v[0])?;
            finite("vertices", v[1])?;
        }
        let mut ccw = vertices.to_vec();
        if signed_area(&ccw) < 0.0 {
            ccw.reverse();
        }
        check_convex(&ccw)?;
        let points = ccw.iter().map(|v| Vector::new(v[0], v[1])).collect();
        let poly = ConvexPolygon::from_convex_polyline(points)
            .ok_or_else(|| GeometryError::BadPolygon("degenerate polygon".into()))?;
        let n = ccw.len() as f64;
        let c = ccw
            .iter()
            .fold([0.0, 0.0], |c, v| [c[0] + v[0] / n, c[1] + v[1] / n]);
        let r = ccw
            .iter()
            .map(|v| (v[0] - c[0]).hypot(v[1] - c[1]))
            .fold(0.0, f64::max);
        Ok(Self {
            kind: ObstacleKind::Polygon { vertices: ccw },
            shape: Shape::Polygon(poly),
            pose: Iso::identity(),
            bound: (c, r),
        })
    }

    /// The obstacle as described.
    pub fn kind(&self) -> &ObstacleKind {
        &self.kind
    }

    /// The smallest axis-aligned box holding the shape.
    pub(crate) fn aabb(&self) -> Aabb {
        match &self.kind {
            ObstacleKind::Cylinder { center, radius } => Aabb {
                lo: [center[0] - radius, center[1] - radius],
                hi: [center[0] + radius, center[1] + radius],
            },
            ObstacleKind::Box { .. } | ObstacleKind::Polygon { .. } => {
                Aabb::around(self.outline(0.0, 8))
            }
        }
    }

    /// Signed distance from (x, y) to the obstacle: positive outside, negative inside.
    pub fn signed_distance(&self, x: f64, y: f64) -> f64 {
        let p = Vector::new(x, y);
        let proj = match &self.shape {
            Shape::Ball(s) => s.project_point(&self.pose, p, false),
            Shape::Cuboid(s) => s.project_point(&self.pose, p, false),
            Shape::Polygon(s) => {
                let proj = s.project_point(&self.pose, p, true);
                if let (true, ObstacleKind::Polygon { vertices }) = (proj.is_inside, &self.kind) {
                    // parry finds the depth by EPA, which on or near an edge can answer
                    // with a far vertex (−1 m for a point on a sliver's edge); a convex
                    // polygon's depth is the distance to its nearest edge's line.
                    return polygon_depth(vertices, x, y);
                }
                proj
            }
        };
        let d = (proj.point - p).length();
        if d.is_nan()
            && let ObstacleKind::Cylinder { center, radius } = &self.kind
        {
            // parry's projection has no direction at the exact centre of a ball.
            return (x - center[0]).hypot(y - center[1]) - radius;
        }
        if proj.is_inside { -d } else { d }
    }

    /// The cells of a grid (`resolution`, lower-left `origin`, `[cols, rows]`, row by
    /// row from the bottom) whose squares meet the bounding box of the outline grown by
    /// `radius` (cylinders as 32-gons): each cell's index and centre. What a raster of
    /// the shape need look at.
    pub fn cells_near(
        &self,
        radius: f64,
        resolution: f64,
        origin: [f64; 2],
        [cols, rows]: [usize; 2],
    ) -> impl Iterator<Item = (usize, [f64; 2])> {
        let (lo, hi) = self.outline(radius, 32).iter().fold(
            ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]),
            |(lo, hi), p| {
                (
                    [lo[0].min(p[0]), lo[1].min(p[1])],
                    [hi[0].max(p[0]), hi[1].max(p[1])],
                )
            },
        );
        let cell = |v: f64, o: f64, n: usize| (((v - o) / resolution).max(0.0) as usize).min(n - 1);
        let (c0, c1) = (cell(lo[0], origin[0], cols), cell(hi[0], origin[0], cols));
        let (r0, r1) = (cell(lo[1], origin[1], rows), cell(hi[1], origin[1], rows));
        (r0..=r1).flat_map(move |r| {
            (c0..=c1).map(move |c| {
                let x = origin[0] + (c as f64 + 0.5) * resolution;
                let y = origin[1] + (r as f64 + 0.5) * resolution;
                (r * cols + c, [x, y])
            })
        })
    }

    /// The outline as a closed polygon, cylinders with `segments` sides, optionally grown
    /// by `radius` (the C-obstacle's boundary: rounded corners, report fig. 2.1).
    pub fn outline(&self, radius: f64, segments: usize) -> Vec<[f64; 2]> {
        let segments = segments.max(8);
        let corners: Vec<[f64; 2]> = match &self.kind {
            ObstacleKind::Cylinder { center, radius: r } => {
                return circle(*center, r + radius, segments);
            }
            ObstacleKind::Box { center, size, yaw } => {
                let (s, c) = yaw.sin_cos();
                [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
                    .iter()
                    .map(|(u, w)| {
                        let (lx, ly) = (u * size[0] / 2.0, w * size[1] / 2.0);
                        [center[0] + c * lx - s * ly, center[1] + s * lx + c * ly]
                    })
                    .collect()
            }
            ObstacleKind::Polygon { vertices } => vertices.clone(),
        };
        if radius <= 0.0 {
            return corners;
        }
        // Minkowski sum of a convex CCW polygon with a disk: each corner becomes an arc
        // between the outward normals of its two edges.
        let n = corners.len();
        let per_corner = (segments / n).max(2);
        let mut out = Vec::with_capacity(n * (per_corner + 1));
        for i in 0..n {
            let prev = corners[(i + n - 1) % n];
            let cur = corners[i];
            let next = corners[(i + 1) % n];
            let a0 = (cur[1] - prev[1]).atan2(cur[0] - prev[0]) - std::f64::consts::FRAC_PI_2;
            let mut a1 = (next[1] - cur[1]).atan2(next[0] - cur[0]) - std::f64::consts::FRAC_PI_2;
            while a1 < a0 {
                a1 += 2.0 * std::f64::consts::PI;
            }
            for k in 0..=per_corner {
                let a = a0 + (a1 - a0) * k as f64 / per_corner as f64;
                out.push([cur[0] + radius * a.cos(), cur[1] + radius * a.sin()]);
            }
        }
        out
    }
}

fn circle(center: [f64; 2], r: f64, segments: usize) -> Vec<[f64; 2]> {
    (0..segments)
        .map(|k| {
            let a = 2.0 * std::f64::consts::PI * k as f64 / segments as f64;
            [center[0] + r * a.cos(), center[1] + r * a.sin()]
        })
        .collect()
}

/// Signed distance from a point inside a convex counter-clockwise polygon to its
/// boundary: the largest of the (negative) distances to its edges' lines, the nearest.
/// Near the boundary on the outside it is a small positive lower bound.
fn polygon_depth(v: &[[f64; 2]], x: f64, y: f64) -> f64 {
    let n = v.len();
    (0..n)
        .map(|i| {
            let (a, b) = (v[i], v[(i + 1) % n]);
            let (ex, ey) = (b[0] - a[0], b[1] - a[1]);
            // (ey, −ex) points out of a counter-clockwise polygon.
            ((x - a[0]) * ey - (y - a[1]) * ex) / ex.hypot(ey)
        })
        .fold(f64::NEG_INFINITY, f64::max)
}

fn signed_area(v: &[[f64; 2]]) -> f64 {
    let n = v.len();
    0.5 * (0..n)
        .map(|i| v[i][0] * v[(i + 1) % n][1] - v[(i + 1) % n][0] * v[i][1])
        .sum::<f64>()
}

/// A CCW polygon is convex when every corner turns left (or goes straight) and the turns
/// add up to one full turn; the second condition rejects self-intersecting stars.
fn check_convex(v: &[[f64; 2]]) -> Result<(), GeometryError> {
    let n = v.len();
    let area = signed_area(v);
    let scale = v
        .iter()
        .map(|p| p[0].abs().max(p[1].abs()))
        .fold(1.0, f64::max);
    if area <= 1e-12 * scale * scale {
        return Err(GeometryError::BadPolygon("the polygon has no area".into()));
    }
    let mut turning = 0.0;
    for i in 0..n {
        let a = v[i];
        let b = v[(i + 1) % n];
        let c = v[(i + 2) % n];
        let (e1, e2) = ([b[0] - a[0], b[1] - a[1]], [c[0] - b[0], c[1] - b[1]]);
        if e1 == [0.0, 0.0] {
            return Err(GeometryError::BadPolygon(format!(
                "vertex {} repeats vertex {}",
                (i + 1) % n,
                i
            )));
        }
        let cross = e1[0] * e2[1] - e1[1] * e2[0];
        let dot = e1[0] * e2[0] + e1[1] * e2[1];
        if cross < -1e-12 * scale * scale {
            return Err(GeometryError::BadPolygon(format!(
                "not convex: it turns inward at vertex {}",
                (i + 1) % n
            )));
        }
        turning += cross.atan2(dot);
    }
    if (turning - 2.0 * std::f64::consts::PI).abs() > 1e-6 {
        return Err(GeometryError::BadPolygon(
            "not convex: the outline crosses itself".into(),
        ));
    }
    Ok(())
}
