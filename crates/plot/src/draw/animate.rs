//! A replay of a run as an animated GIF: the tree growing, then the robot's footprint
//! driving the planned path, its trail behind it, odometry's ghost where odometry has
//! drifted from the truth, and the localizer's particles when it localized. Small enough for a README: each frame stores only the
//! rectangle that changed since the one before.

use gif::{DisposalMethod, Encoder, Frame, Repeat};

use super::{
    Area, Figures, Kind, Map, ODOM, PATH, TRUTH, draw_clouds, draw_err, draw_planned, draw_tree,
};
use crate::{PlotError, Track, Tree};
use plotters::prelude::*;

/// Frames of the tree growing, at most.
const TREE_FRAMES: usize = 16;
/// Frames of the drive, at most.
const DRIVE_FRAMES: usize = 72;
/// Time per frame (hundredths of a second), and on the last one.
const DELAY: u16 = 8;
const LAST_DELAY: u16 = 250;
/// Odometry's ghost is drawn once it is this far from the truth (m).
const GHOST: f64 = 0.01;

/// The replay's width unless told otherwise (pixels): small enough for a README.
pub const DEFAULT_GIF_WIDTH: u32 = 480;

/// The smallest and largest side of a replay's frame (pixels).
pub const GIF_WIDTHS: (u32, u32) = (64, 2000);

/// What one frame shows.
#[derive(Debug, Clone, Copy)]
enum Moment {
    /// The first `n` edges of the tree.
    Growing(usize),
    /// The robot at row `k` of the track log.
    Driving(usize),
}

impl Figures<'_> {
    /// The run as an animated GIF `width` pixels wide (the height follows the room).
    ///
    /// # Errors
    /// [`PlotError::Draw`] when a frame cannot be drawn or encoded.
    pub fn animate(&self, width: u32) -> Result<Vec<u8>, PlotError> {
        super::register_font();
        let moments = self.moments();
        let (fw, fh) = self.size(Kind::Trajectory);
        let height = (f64::from(width) * f64::from(fh) / f64::from(fw)).round() as u32;
        let (w, h) = (
            width.clamp(GIF_WIDTHS.0, GIF_WIDTHS.1),
            height.clamp(GIF_WIDTHS.0, GIF_WIDTHS.1),
        );
        let err = draw_err(Kind::Trajectory);
        let mut out = Vec::new();
        {
            let mut encoder =
                Encoder::new(&mut out, w as u16, h as u16, &[]).map_err(|e| err(e.to_string()))?;
            encoder
                .set_repeat(Repeat::Infinite)
                .map_err(|e| err(e.to_string()))?;
            let mut previous: Option<Vec<u8>> = None;
            for (i, m) in moments.iter().enumerate() {
                let mut rgb = vec![0u8; w as usize * h as usize * 3];
                {
                    let root = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
                    self.draw_moment(*m, &root).map_err(&err)?;
                    root.present().map_err(|e| err(format!("{e:?}")))?;
                }
                let delay = if i + 1 == moments.len() {
                    LAST_DELAY
                } else {
                    DELAY
                };
                let frame = changed_frame(previous.as_deref(), &rgb, (w, h), delay);
                encoder
                    .write_frame(&frame)
                    .map_err(|e| err(e.to_string()))?;
                previous = Some(rgb);
            }
        }
        Ok(out)
    }

    /// The frames: the tree in up to [`TREE_FRAMES`] steps, the drive in up to
    /// [`DRIVE_FRAMES`], the last row always.
    fn moments(&self) -> Vec<Moment> {
        let mut moments = Vec::new();
        if let Some(tree) = self.tree {
            let n = tree.edges.len();
            let steps = TREE_FRAMES.min(n);
            moments.extend((1..=steps).map(|k| Moment::Growing(n * k / steps)));
        }
        if let Some(track) = self.track {
            let rows = track.t.len();
            let steps = DRIVE_FRAMES.min(rows);
            moments
                .extend((0..steps).map(|k| Moment::Driving(k * (rows - 1) / (steps - 1).max(1))));
        }
        if moments.is_empty() {
            moments.push(Moment::Growing(0));
        }
        moments
    }

    fn draw_moment<DB: DrawingBackend>(&self, m: Moment, root: &Area<DB>) -> Result<(), String> {
        root.fill(&WHITE).map_err(|e| format!("{e:?}"))?;
        let ([x0, y0], [x1, y1]) = self.view();
        let caption = match (m, self.track) {
            (Moment::Driving(k), Some(track)) => {
                format!("{}: t = {:.1} s", self.scene.name, track.t[k])
            }
            _ => format!("{}: planning", self.scene.name),
        };
        let mut chart = ChartBuilder::on(root)
            .caption(caption, ("sans-serif", 16))
            .margin(8)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| format!("{e:?}"))?;
        self.draw_room(&mut chart)?;
        match m {
            Moment::Growing(n) => {
                if let Some(tree) = self.tree {
                    let grown = Tree {
                        edges: tree.edges[..n].to_vec(),
                        nodes: tree.nodes[..(n + 1).min(tree.nodes.len())].to_vec(),
                    };
                    draw_tree(&mut chart, &grown, Kind::Tree)?;
                }
            }
            Moment::Driving(k) => {
                if let Some(path) = self.path {
                    draw_planned(&mut chart, path, Kind::Trajectory)?;
                }
                if let (Some(track), Some(loc)) = (self.track, self.localization) {
                    // The cloud as the localizer last left it.
                    let shown = loc.clouds.partition_point(|(t, _)| *t <= track.t[k]);
                    let latest = shown.checked_sub(1).map(|i| &loc.clouds[i..=i]);
                    draw_clouds(&mut chart, latest.unwrap_or_default(), 1)?;
                }
                if let Some(track) = self.track {
                    self.draw_robot(&mut chart, track, k)?;
                }
            }
        }
        self.draw_ends(&mut chart)
    }

    /// The trail to row `k`, the footprint and heading there, and odometry's ghost.
    fn draw_robot<DB: DrawingBackend>(
        &self,
        chart: &mut Map<'_, DB>,
        track: &Track,
        k: usize,
    ) -> Result<(), String> {
        let r = self.scene.footprint;
        let trail: Vec<(f64, f64)> = track.x[..=k]
            .iter()
            .copied()
            .zip(track.y[..=k].iter().copied())
            .collect();
        let ring = |c: (f64, f64)| -> Vec<(f64, f64)> {
            (0..=40)
                .map(|j| {
                    let a = j as f64 / 40.0 * std::f64::consts::TAU;
                    (c.0 + r * a.cos(), c.1 + r * a.sin())
                })
                .collect()
        };
        chart
            .draw_series(std::iter::once(PathElement::new(
                trail,
                TRUTH.stroke_width(2),
            )))
            .map_err(|e| format!("{e:?}"))?;
        let c = (track.x[k], track.y[k]);
        if let Some((ox, oy)) = &track.odometry {
            let o = (ox[k], oy[k]);
            if (o.0 - c.0).hypot(o.1 - c.1) > GHOST {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        ring(o),
                        ODOM.stroke_width(1),
                    )))
                    .map_err(|e| format!("{e:?}"))?;
            }
        }
        chart
            .draw_series(std::iter::once(Polygon::new(
                ring(c),
                TRUTH.mix(0.45).filled(),
            )))
            .map_err(|e| format!("{e:?}"))?;
        chart
            .draw_series(std::iter::once(PathElement::new(
                ring(c),
                TRUTH.stroke_width(2),
            )))
            .map_err(|e| format!("{e:?}"))?;
        let th = track.theta[k];
        let nose = (c.0 + r * th.cos(), c.1 + r * th.sin());
        chart
            .draw_series(std::iter::once(PathElement::new(
                vec![c, nose],
                PATH.stroke_width(2),
            )))
            .map_err(|e| format!("{e:?}"))?;
        Ok(())
    }
}

/// The frame of `rgb`: only the rectangle that differs from `previous` (the whole image
/// for the first), kept under the next.
fn changed_frame(
    previous: Option<&[u8]>,
    rgb: &[u8],
    (w, h): (u32, u32),
    delay: u16,
) -> Frame<'static> {
    let (w, h) = (w as usize, h as usize);
    let (mut lo, mut hi) = ((w, h), (0, 0));
    for y in 0..h {
        for x in 0..w {
            let i = 3 * (y * w + x);
            if previous.is_none_or(|p| p[i..i + 3] != rgb[i..i + 3]) {
                lo = (lo.0.min(x), lo.1.min(y));
                hi = (hi.0.max(x), hi.1.max(y));
            }
        }
    }
    if lo.0 > hi.0 {
        // Nothing changed: one pixel, redrawn as it was.
        (lo, hi) = ((0, 0), (0, 0));
    }
    let (cw, ch) = (hi.0 - lo.0 + 1, hi.1 - lo.1 + 1);
    let mut crop = Vec::with_capacity(cw * ch * 3);
    for y in lo.1..=hi.1 {
        crop.extend_from_slice(&rgb[3 * (y * w + lo.0)..3 * (y * w + hi.0 + 1)]);
    }
    let mut frame = Frame::from_rgb_speed(cw as u16, ch as u16, &crop, 10);
    frame.left = lo.0 as u16;
    frame.top = lo.1 as u16;
    frame.delay = delay;
    frame.dispose = DisposalMethod::Keep;
    frame
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_holds_only_what_changed() {
        let (w, h) = (8u32, 6u32);
        let a = vec![255u8; 8 * 6 * 3];
        let mut b = a.clone();
        for (x, y) in [(2usize, 1usize), (5, 3)] {
            b[3 * (y * 8 + x)] = 0;
        }
        let f = changed_frame(Some(&a), &b, (w, h), 8);
        assert_eq!((f.left, f.top, f.width, f.height), (2, 1, 4, 3));
        let first = changed_frame(None, &a, (w, h), 8);
        assert_eq!((first.width, first.height), (8, 6));
    }
}
