use std::path::{Path as FsPath, PathBuf};
use std::sync::Once;

use model::{Path, Pose, integrate};
use plotters::coord::Shift;
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

use crate::{PlotError, Track, Tree};

mod figures;

pub use figures::{Figures, Kind, Limits, Localization, Navigation, Scene};

static FONT: Once = Once::new();

/// DejaVu Sans for PNG text, registered once; SVG text needs no font file.
fn register_font() {
    FONT.call_once(|| {
        static DEJAVU: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
        // The font is compiled in and known to parse; a failure would only lose PNG text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, DEJAVU);
    });
}

const OBSTACLE: RGBColor = RGBColor(80, 80, 80);
const C_OBSTACLE: RGBColor = RGBColor(245, 190, 140);
const UNKNOWN: RGBColor = RGBColor(190, 190, 190);
const HIDDEN: RGBColor = RGBColor(140, 40, 160);
const TREE: RGBColor = RGBColor(150, 175, 225);
const PATH: RGBColor = RGBColor(215, 40, 40);
const TRUTH: RGBColor = RGBColor(30, 90, 200);
const ODOM: RGBColor = RGBColor(40, 160, 70);
const START: RGBColor = RGBColor(20, 150, 60);
const GOAL: RGBColor = RGBColor(200, 30, 30);
const REPLAN: RGBColor = RGBColor(240, 140, 20);
const SCAN: RGBColor = RGBColor(230, 0, 120);
const CLOUD: RGBColor = RGBColor(120, 60, 200);
const ESTIMATE: RGBColor = RGBColor(0, 170, 170);

type Area<DB> = DrawingArea<DB, Shift>;

/// Clouds figure 4 shows, evenly spread over the run.
const FIGURE_CLOUDS: usize = 4;

fn draw_err(figure: Kind) -> impl Fn(String) -> PlotError {
    move |message| PlotError::Draw {
        figure: figure.file().to_string(),
        message,
    }
}

macro_rules! tri {
    ($e:expr) => {
        $e.map_err(|e| format!("{e:?}"))?
    };
}

mod animate;
pub use animate::{DEFAULT_GIF_WIDTH, GIF_WIDTHS};
mod parts;

use parts::{
    arrow_lines, draw_clouds, draw_estimate, draw_legend, draw_mean_and_limits, draw_navigation,
    draw_planned, draw_signal, draw_tree, min_clearance_row, path_points, png, tri_present, write,
};

impl Figures<'_> {
    fn available(&self, kind: Kind) -> bool {
        match kind {
            Kind::Scenario => true,
            Kind::Tree => self.tree.is_some(),
            Kind::Path => self.path.is_some(),
            Kind::Comparison => !self.comparison.is_empty(),
            Kind::Controllers => !self.controllers.is_empty(),
            Kind::Trajectory
            | Kind::PositionError
            | Kind::HeadingError
            | Kind::DrivingVelocity
            | Kind::SteeringVelocity => self.track.is_some(),
        }
    }

    fn is_map(kind: Kind) -> bool {
        matches!(
            kind,
            Kind::Scenario | Kind::Tree | Kind::Path | Kind::Trajectory | Kind::Comparison
        )
    }

    /// The part of the room the map figures show: all of it, or on a map the cells it
    /// knows (free or occupied), with the start and goal, and a margin.
    fn view(&self) -> ([f64; 2], [f64; 2]) {
        let w = &self.scene.world;
        let [ox, oy] = w.origin();
        let room = ([ox, oy], [ox + w.width(), oy + w.height()]);
        let Some(known) = w.map().and_then(crate::background::known_extent) else {
            return room;
        };
        let (mut lo, mut hi) = known;
        for p in [self.scene.start, self.scene.goal] {
            lo = [lo[0].min(p.x), lo[1].min(p.y)];
            hi = [hi[0].max(p.x), hi[1].max(p.y)];
        }
        let margin = 0.05 * (hi[0] - lo[0]).max(hi[1] - lo[1]);
        (
            [
                (lo[0] - margin).max(room.0[0]),
                (lo[1] - margin).max(room.0[1]),
            ],
            [
                (hi[0] + margin).min(room.1[0]),
                (hi[1] + margin).min(room.1[1]),
            ],
        )
    }

    /// Pixel size of a figure: maps keep the room's aspect ratio.
    fn size(&self, kind: Kind) -> (u32, u32) {
        if Self::is_map(kind) {
            let ([x0, y0], [x1, y1]) = self.view();
            let (w, h) = (x1 - x0, y1 - y0);
            let plot = 820.0;
            let (pw, ph) = if w >= h {
                (plot, plot * h / w)
            } else {
                (plot * w / h, plot)
            };
            (pw.round() as u32 + 110, ph.round() as u32 + 115)
        } else {
            (1000, 480)
        }
    }

    /// Writes every figure whose data is present as `DIR/STEM.N-name.svg` and `.png`,
    /// each atomically; returns the files written.
    ///
    /// # Errors
    /// [`PlotError::Draw`] or [`PlotError::Io`].
    pub fn write(&self, dir: &FsPath, stem: &str) -> Result<Vec<PathBuf>, PlotError> {
        self.write_only(dir, stem, &Kind::ALL)
    }

    /// Writes the figures of `kinds` whose data is present, as [`Figures::write`] does.
    ///
    /// # Errors
    /// [`PlotError::Draw`] or [`PlotError::Io`].
    pub fn write_only(
        &self,
        dir: &FsPath,
        stem: &str,
        kinds: &[Kind],
    ) -> Result<Vec<PathBuf>, PlotError> {
        let mut written = Vec::new();
        for (name, bytes) in self.render(stem, kinds)? {
            let path = dir.join(name);
            write(&path, &bytes)?;
            written.push(path);
        }
        Ok(written)
    }

    /// The figures of `kinds` whose data is present, as (file name, bytes):
    /// `STEM.N-name.svg` and `.png` for each, for a caller that writes them itself.
    ///
    /// # Errors
    /// [`PlotError::Draw`].
    pub fn render(&self, stem: &str, kinds: &[Kind]) -> Result<Vec<(String, Vec<u8>)>, PlotError> {
        register_font();
        let mut out = Vec::new();
        for &kind in kinds.iter().filter(|k| self.available(**k)) {
            let size = self.size(kind);
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
                self.draw(kind, &root).map_err(draw_err(kind))?;
                tri_present(&root).map_err(draw_err(kind))?;
            }
            out.push((format!("{stem}.{}.svg", kind.file()), svg.into_bytes()));
            let mut rgb = vec![0u8; size.0 as usize * size.1 as usize * 3];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, size).into_drawing_area();
                self.draw(kind, &root).map_err(draw_err(kind))?;
                tri_present(&root).map_err(draw_err(kind))?;
            }
            let png = png(&rgb, size).map_err(draw_err(kind))?;
            out.push((format!("{stem}.{}.png", kind.file()), png));
        }
        Ok(out)
    }

    fn draw<DB: DrawingBackend>(&self, kind: Kind, root: &Area<DB>) -> Result<(), String> {
        tri!(root.fill(&WHITE));
        if Self::is_map(kind) {
            self.draw_map(kind, root)
        } else {
            self.draw_series(kind, root)
        }
    }

    fn draw_map<DB: DrawingBackend>(&self, kind: Kind, root: &Area<DB>) -> Result<(), String> {
        let s = &self.scene;
        let ([x0, y0], [x1, y1]) = self.view();
        let title = match kind {
            Kind::Scenario => format!(
                "{}: obstacles and C-obstacles (inflation {} m)",
                s.name, s.inflation
            ),
            Kind::Tree => format!(
                "{}: RRT with motion primitives ({} nodes)",
                s.name,
                self.tree.map_or(0, |t| t.nodes.len())
            ),
            Kind::Path => format!(
                "{}: A* path over the tree ({:.2} m)",
                s.name,
                self.path.map_or(0.0, Path::length)
            ),
            Kind::Comparison => format!("{}: the planners' paths", s.name),
            _ => format!("{}: driven trajectory over the planned path", s.name),
        };
        let mut chart = tri!(
            ChartBuilder::on(root)
                .caption(title, ("sans-serif", 20))
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(50)
                .build_cartesian_2d(x0..x1, y0..y1)
        );
        tri!(
            chart
                .configure_mesh()
                .x_desc("x (m)")
                .y_desc("y (m)")
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
        );
        self.draw_room(&mut chart)?;
        if matches!(kind, Kind::Tree | Kind::Path)
            && let Some(tree) = self.tree
        {
            draw_tree(&mut chart, tree, kind)?;
        }
        if matches!(kind, Kind::Path | Kind::Trajectory)
            && let Some(path) = self.path
        {
            draw_planned(&mut chart, path, kind)?;
        }
        if kind == Kind::Trajectory
            && let Some(nav) = self.navigation
        {
            draw_navigation(&mut chart, nav)?;
        }
        if kind == Kind::Trajectory
            && let Some(loc) = self.localization
        {
            draw_clouds(&mut chart, &loc.clouds, FIGURE_CLOUDS)?;
        }
        if kind == Kind::Trajectory
            && let Some(track) = self.track
        {
            self.draw_driven(&mut chart, track)?;
            draw_estimate(&mut chart, track)?;
        }
        if kind == Kind::Comparison {
            self.draw_comparison(&mut chart)?;
        }
        self.draw_ends(&mut chart)?;
        if matches!(kind, Kind::Path | Kind::Trajectory | Kind::Comparison) {
            draw_legend(&mut chart, SeriesLabelPosition::LowerRight)?;
        }
        Ok(())
    }

    /// The walls, the map, the obstacles and their C-obstacles.
    fn draw_room<DB: DrawingBackend>(&self, chart: &mut Map<'_, DB>) -> Result<(), String> {
        let s = &self.scene;
        let (w, h) = (s.world.width(), s.world.height());
        let [ox, oy] = s.world.origin();
        let (x1, y1) = (ox + w, oy + h);
        // The wall band: the centre must stay `inflation` from every wall.
        let i = s.inflation;
        let band = [(ox, oy), (x1, oy), (x1, y1), (ox, y1)];
        tri!(chart.draw_series(std::iter::once(Polygon::new(
            band.to_vec(),
            C_OBSTACLE.mix(0.6).filled()
        ))));
        tri!(chart.draw_series(std::iter::once(Rectangle::new(
            [(ox + i, oy + i), (x1 - i, y1 - i)],
            WHITE.filled()
        ))));
        if let Some(map) = s.world.map() {
            let runs = crate::background::runs(map, i, 600);
            tri!(chart.draw_series(runs.iter().map(|r| {
                let colour = match r.tone {
                    crate::background::Tone::Occupied => OBSTACLE,
                    crate::background::Tone::Unknown => UNKNOWN,
                    crate::background::Tone::Band | crate::background::Tone::Free => C_OBSTACLE,
                };
                Rectangle::new([(r.x[0], r.y[0]), (r.x[1], r.y[1])], colour.filled())
            })));
        }
        for o in s.world.obstacles() {
            let grown: Vec<(f64, f64)> = o.outline(i, 96).iter().map(|p| (p[0], p[1])).collect();
            tri!(chart.draw_series(std::iter::once(Polygon::new(grown, C_OBSTACLE.filled()))));
        }
        for o in s.world.obstacles() {
            let real: Vec<(f64, f64)> = o.outline(0.0, 96).iter().map(|p| (p[0], p[1])).collect();
            tri!(chart.draw_series(std::iter::once(Polygon::new(real, OBSTACLE.filled()))));
        }
        for o in s.hidden {
            let mut real: Vec<(f64, f64)> =
                o.outline(0.0, 96).iter().map(|p| (p[0], p[1])).collect();
            real.push(real[0]);
            tri!(chart.draw_series(std::iter::once(PathElement::new(
                real,
                HIDDEN.stroke_width(2)
            ))));
        }
        tri!(chart.draw_series(std::iter::once(PathElement::new(
            vec![(ox, oy), (x1, oy), (x1, y1), (ox, y1), (ox, oy)],
            BLACK.stroke_width(2)
        ))));

        Ok(())
    }

    /// The driven trajectory (truth and odometry) and the footprint where clearance was
    /// smallest.
    fn draw_driven<DB: DrawingBackend>(
        &self,
        chart: &mut Map<'_, DB>,
        track: &Track,
    ) -> Result<(), String> {
        let s = &self.scene;
        let truth: Vec<(f64, f64)> = track
            .x
            .iter()
            .copied()
            .zip(track.y.iter().copied())
            .collect();
        tri!(chart.draw_series(std::iter::once(PathElement::new(
            truth,
            TRUTH.stroke_width(2)
        ))))
        .label("driven (ground truth)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], TRUTH.stroke_width(2)));
        if let Some((ox, oy)) = &track.odometry {
            let odom: Vec<(f64, f64)> = ox.iter().copied().zip(oy.iter().copied()).collect();
            tri!(chart.draw_series(std::iter::once(PathElement::new(
                odom,
                ODOM.stroke_width(1)
            ))))
            .label("odometry")
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], ODOM.stroke_width(1)));
        }
        if let Some(k) = min_clearance_row(track) {
            let c = (track.x[k], track.y[k]);
            let ring: Vec<(f64, f64)> = (0..=64)
                .map(|j| {
                    let a = j as f64 / 64.0 * std::f64::consts::TAU;
                    (c.0 + s.footprint * a.cos(), c.1 + s.footprint * a.sin())
                })
                .collect();
            let clearance = track.clearance.as_ref().map_or(f64::NAN, |cs| cs[k]);
            tri!(chart.draw_series(std::iter::once(PathElement::new(
                ring,
                TRUTH.stroke_width(2)
            ))))
            .label(format!(
                "footprint at least clearance ({clearance:.3} m, t = {:.1} s)",
                track.t[k]
            ))
            .legend(|(x, y)| Circle::new((x + 10, y), 5, TRUTH.stroke_width(2)));
        }
        Ok(())
    }

    /// Every planner's path, each in its own colour.
    fn draw_comparison<DB: DrawingBackend>(&self, chart: &mut Map<'_, DB>) -> Result<(), String> {
        const COLOURS: [RGBColor; 6] = [
            PATH,
            TRUTH,
            ODOM,
            RGBColor(150, 60, 180),
            RGBColor(230, 140, 20),
            RGBColor(20, 160, 170),
        ];
        for (k, (name, path)) in self.comparison.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            tri!(chart.draw_series(std::iter::once(PathElement::new(
                path_points(path),
                colour.stroke_width(2)
            ))))
            .label(format!("{name} ({:.2} m)", path.length()))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        }
        Ok(())
    }

    /// Start and goal as arrows along their headings, the goal range as a circle.
    fn draw_ends<DB: DrawingBackend>(&self, chart: &mut Map<'_, DB>) -> Result<(), String> {
        let s = &self.scene;
        let (w, h) = (s.world.width(), s.world.height());
        let arrow = 0.04 * w.max(h);
        for (pose, color) in [(s.start, START), (s.goal, GOAL)] {
            tri!(
                chart.draw_series(
                    arrow_lines(pose, arrow)
                        .into_iter()
                        .map(|l| PathElement::new(l, color.stroke_width(3)))
                )
            );
            tri!(chart.draw_series(std::iter::once(Circle::new(
                (pose.x, pose.y),
                4,
                color.filled()
            ))));
        }
        let range: Vec<(f64, f64)> = (0..=48)
            .map(|j| {
                let a = j as f64 / 48.0 * std::f64::consts::TAU;
                (
                    s.goal.x + s.goal_tolerance * a.cos(),
                    s.goal.y + s.goal_tolerance * a.sin(),
                )
            })
            .collect();
        tri!(chart.draw_series(std::iter::once(PathElement::new(
            range,
            GOAL.stroke_width(1)
        ))));
        Ok(())
    }

    fn draw_series<DB: DrawingBackend>(&self, kind: Kind, root: &Area<DB>) -> Result<(), String> {
        if kind == Kind::Controllers {
            return self.draw_controllers(root);
        }
        let Some(track) = self.track else {
            return Ok(());
        };
        let (values, title, unit, limit) = self.series(kind, track);
        let t_end = track.t.last().copied().unwrap_or(1.0).max(1e-3);
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        let (mut lo, mut hi) = match limit {
            Some(l) => (lo.min(-l), hi.max(l)),
            None => (lo.min(0.0), hi.max(0.0)),
        };
        let pad = 0.08 * (hi - lo).max(1e-6);
        lo -= pad;
        hi += pad;
        let mut chart = tri!(
            ChartBuilder::on(root)
                .caption(title, ("sans-serif", 20))
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..t_end, lo..hi)
        );
        tri!(
            chart
                .configure_mesh()
                .x_desc("t (s)")
                .y_desc(unit)
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
        );
        // Where the posture regulator takes over.
        if let Some(k) = track.posture.iter().position(|&p| p) {
            let tp = track.t[k];
            tri!(chart.draw_series(std::iter::once(PathElement::new(
                vec![(tp, lo), (tp, hi)],
                BLACK.mix(0.4).stroke_width(1)
            ))))
            .label(format!("posture regulation from t = {tp:.1} s"))
            .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.mix(0.4)));
        }
        draw_signal(&mut chart, kind, &track.t, values)?;
        draw_mean_and_limits(&mut chart, kind, values, limit, t_end)?;
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    }

    /// The values a time-series figure draws, its title, axis label and limit.
    fn series<'t>(
        &self,
        kind: Kind,
        track: &'t Track,
    ) -> (&'t [f64], String, &'static str, Option<f64>) {
        let s = &self.scene;
        match kind {
            Kind::PositionError => (
                &track.position_error,
                format!("{}: position error", s.name),
                "position error (m)",
                None,
            ),
            Kind::HeadingError => (
                &track.heading_error,
                format!("{}: heading error", s.name),
                "heading error (rad)",
                None,
            ),
            Kind::DrivingVelocity => (
                &track.v,
                format!("{}: driving velocity v", s.name),
                "v (m/s)",
                Some(self.limits.v_max),
            ),
            _ => (
                &track.omega,
                format!("{}: steering velocity ω", s.name),
                "ω (rad/s)",
                Some(self.limits.omega_max),
            ),
        }
    }
}

impl Figures<'_> {
    /// Position error against time, one line per controller (log scale would hide the
    /// report controller's size; a linear axis up to the largest error shows both).
    fn draw_controllers<DB: DrawingBackend>(&self, root: &Area<DB>) -> Result<(), String> {
        const COLOURS: [RGBColor; 6] = [
            PATH,
            TRUTH,
            ODOM,
            RGBColor(150, 60, 180),
            RGBColor(230, 140, 20),
            RGBColor(20, 160, 170),
        ];
        let t_end = self
            .controllers
            .iter()
            .filter_map(|(_, t)| t.t.last().copied())
            .fold(1e-3, f64::max);
        let hi = self
            .controllers
            .iter()
            .flat_map(|(_, t)| t.position_error.iter().copied())
            .fold(1e-6, f64::max)
            * 1.08;
        let mut chart = tri!(
            ChartBuilder::on(root)
                .caption(
                    format!("{}: position error by controller", self.scene.name),
                    ("sans-serif", 20)
                )
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(60)
                .build_cartesian_2d(0.0..t_end, 0.0..hi)
        );
        tri!(
            chart
                .configure_mesh()
                .x_desc("t (s)")
                .y_desc("position error (m)")
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
        );
        for (k, (name, track)) in self.controllers.iter().enumerate() {
            let colour = COLOURS[k % COLOURS.len()];
            let mean =
                track.position_error.iter().sum::<f64>() / track.position_error.len().max(1) as f64;
            let points: Vec<(f64, f64)> = track
                .t
                .iter()
                .copied()
                .zip(track.position_error.iter().copied())
                .collect();
            tri!(chart.draw_series(std::iter::once(PathElement::new(
                points,
                colour.stroke_width(1)
            ))))
            .label(format!("{name} (mean {mean:.4} m)"))
            .legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
            });
        }
        draw_legend(&mut chart, SeriesLabelPosition::UpperRight)?;
        Ok(())
    }
}

/// A map figure's chart: metres on both axes.
type Map<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;
