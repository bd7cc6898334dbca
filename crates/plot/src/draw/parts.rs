//! The drawing steps the figures share: legends, the tree, the planned path, a signal
//! against time with its mean and limits, the navigator's replans and what it saw; and
//! the files they go to.

use super::*;

/// The legend box, where it hides least.
pub(super) fn draw_legend<'a, DB: DrawingBackend + 'a>(
    chart: &mut Map<'a, DB>,
    position: SeriesLabelPosition,
) -> Result<(), String> {
    tri!(
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(position)
            .draw()
    );
    Ok(())
}

/// The tree's edges (and, on figure 2, its nodes).
pub(super) fn draw_tree<DB: DrawingBackend>(
    chart: &mut Map<'_, DB>,
    tree: &Tree,
    kind: Kind,
) -> Result<(), String> {
    let style = if kind == Kind::Tree {
        TREE.stroke_width(1)
    } else {
        TREE.mix(0.5).stroke_width(1)
    };
    tri!(
        chart.draw_series(
            tree.edges
                .iter()
                .map(|e| PathElement::new(e.points(), style))
        )
    );
    if kind == Kind::Tree {
        tri!(
            chart.draw_series(
                tree.nodes
                    .iter()
                    .map(|p| Circle::new((p.x, p.y), 1, TREE.filled()))
            )
        );
    }
    Ok(())
}

/// The planned path, bold on figure 3 and beneath the trajectory on figure 4.
pub(super) fn draw_planned<DB: DrawingBackend>(
    chart: &mut Map<'_, DB>,
    path: &Path,
    kind: Kind,
) -> Result<(), String> {
    let style = if kind == Kind::Path {
        PATH.stroke_width(3)
    } else {
        PATH.mix(0.8).stroke_width(2)
    };
    tri!(chart.draw_series(std::iter::once(PathElement::new(path_points(path), style))))
        .label("planned path")
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH.stroke_width(3)));
    Ok(())
}

/// The signal against time; a wrapped angle is broken where it jumps by 2π.
pub(super) fn draw_signal<DB: DrawingBackend>(
    chart: &mut Map<'_, DB>,
    kind: Kind,
    t: &[f64],
    values: &[f64],
) -> Result<(), String> {
    // A wrapped angle jumps by 2π when it crosses ±π: break the line there rather
    // than draw the jump. Thin lines, because plotters' thick polylines grow mitre
    // spikes at the sharp reversals of a chattering signal.
    let mut pieces: Vec<Vec<(f64, f64)>> = vec![Vec::new()];
    for (i, (&t, &v)) in t.iter().zip(values).enumerate() {
        if kind == Kind::HeadingError && i > 0 && (v - values[i - 1]).abs() > std::f64::consts::PI {
            pieces.push(Vec::new());
        }
        pieces.last_mut().expect("never empty").push((t, v));
    }
    let label = match kind {
        Kind::PositionError => "|(x, y) − (x_ref, y_ref)|",
        Kind::HeadingError => "wrap(θ_ref − θ)",
        Kind::DrivingVelocity => "v",
        _ => "ω",
    };
    tri!(
        chart.draw_series(
            pieces
                .into_iter()
                .map(|p| PathElement::new(p, TRUTH.stroke_width(1)))
        )
    )
    .label(label)
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], TRUTH.stroke_width(2)));
    Ok(())
}

/// The mean of the position error, or the ± limits of a velocity.
pub(super) fn draw_mean_and_limits<DB: DrawingBackend>(
    chart: &mut Map<'_, DB>,
    kind: Kind,
    values: &[f64],
    limit: Option<f64>,
    t_end: f64,
) -> Result<(), String> {
    if kind == Kind::PositionError {
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        tri!(chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, mean), (t_end, mean)],
            PATH.stroke_width(2)
        ))))
        .label(format!("mean {mean:.3} m"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH.stroke_width(2)));
    }
    if let Some(l) = limit {
        for bound in [l, -l] {
            tri!(chart.draw_series(std::iter::once(PathElement::new(
                vec![(0.0, bound), (t_end, bound)],
                PATH.stroke_width(1)
            ))));
        }
        tri!(chart.draw_series(std::iter::once(PathElement::new(
            vec![(0.0, l), (0.0, l)],
            PATH.stroke_width(1)
        ))))
        .label(format!("limits ±{l}"))
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], PATH.stroke_width(1)));
    }
    Ok(())
}

pub(super) fn tri_present<DB: DrawingBackend>(root: &Area<DB>) -> Result<(), String> {
    root.present().map_err(|e| format!("{e:?}"))
}

pub(super) fn write(dest: &FsPath, bytes: &[u8]) -> Result<(), PlotError> {
    atomic_write::write_atomic(dest, bytes).map_err(|e| PlotError::Io {
        path: dest.display().to_string(),
        cause: e.cause,
    })
}

/// An RGB buffer as PNG, encoded as plotters' own bitmap backend saves it.
pub(super) fn png(rgb: &[u8], (w, h): (u32, u32)) -> Result<Vec<u8>, String> {
    use image::ImageEncoder as _;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out)
        .write_image(rgb, w, h, image::ColorType::Rgb8)
        .map_err(|e| e.to_string())?;
    Ok(out)
}

/// The planned path as drawn: every segment's exact arc, 2 cm apart.
pub(super) fn path_points(path: &Path) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    for w in path.samples().windows(2) {
        let (a, b) = (w[0], w[1]);
        let dt = b.t - a.t;
        let n = ((a.command.v.abs() * dt / 0.02).ceil() as usize).clamp(1, 200);
        for k in 0..n {
            let p = integrate(a.pose, a.command, dt * k as f64 / n as f64);
            out.push((p.x, p.y));
        }
    }
    let end = path.end();
    out.push((end.x, end.y));
    out
}

/// A shaft along the heading and two barbs.
pub(super) fn arrow_lines(p: Pose, length: f64) -> Vec<Vec<(f64, f64)>> {
    let tip = (p.x + length * p.theta.cos(), p.y + length * p.theta.sin());
    let barb = |a: f64| {
        (
            tip.0 + 0.35 * length * (p.theta + a).cos(),
            tip.1 + 0.35 * length * (p.theta + a).sin(),
        )
    };
    vec![
        vec![(p.x, p.y), tip],
        vec![tip, barb(2.6)],
        vec![tip, barb(-2.6)],
    ]
}

pub(super) fn min_clearance_row(track: &Track) -> Option<usize> {
    let cs = track.clearance.as_ref()?;
    (0..cs.len()).min_by(|&a, &b| cs[a].total_cmp(&cs[b]))
}

/// Replanned paths (thin), the cells where something the map lacks was seen, and the scan
/// at the closest approach.
pub(super) fn draw_navigation<DB: DrawingBackend>(
    chart: &mut Map<'_, DB>,
    nav: &Navigation,
) -> Result<(), String> {
    for (k, path) in nav.replans.iter().enumerate() {
        let points: Vec<(f64, f64)> = path
            .samples()
            .iter()
            .map(|s| (s.pose.x, s.pose.y))
            .collect();
        let series = tri!(chart.draw_series(std::iter::once(PathElement::new(
            points,
            REPLAN.mix(0.7).stroke_width(1)
        ))));
        if k == 0 {
            series
                .label(format!("replanned paths ({})", nav.replans.len()))
                .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], REPLAN));
        }
    }
    if !nav.discovered.is_empty() {
        tri!(
            chart.draw_series(nav.discovered.iter().map(|p| Rectangle::new(
                [(p[0] - 0.025, p[1] - 0.025), (p[0] + 0.025, p[1] + 0.025)],
                HIDDEN.filled()
            )))
        )
        .label("seen, not on the map")
        .legend(|(x, y)| Rectangle::new([(x, y - 3), (x + 6, y + 3)], HIDDEN.filled()));
    }
    if !nav.scan.is_empty() {
        tri!(
            chart.draw_series(
                nav.scan
                    .iter()
                    .map(|p| Circle::new((p[0], p[1]), 1, SCAN.filled()))
            )
        )
        .label("scan at the closest approach")
        .legend(|(x, y)| Circle::new((x + 10, y), 2, SCAN.filled()));
    }
    Ok(())
}

/// `count` of the particle clouds, evenly spread from the first to the last, each paler
/// than the next: the cloud closing in as the robot drives.
pub(super) fn draw_clouds<DB: DrawingBackend>(
    chart: &mut Map<'_, DB>,
    clouds: &[(f64, Vec<[f64; 2]>)],
    count: usize,
) -> Result<(), String> {
    let n = clouds.len();
    if n == 0 || count == 0 {
        return Ok(());
    }
    let picks: Vec<usize> = if n <= count {
        (0..n).collect()
    } else {
        (0..count)
            .map(|k| k * (n - 1) / (count - 1).max(1))
            .collect()
    };
    for (j, &k) in picks.iter().enumerate() {
        let alpha = 0.25 + 0.75 * (j + 1) as f64 / picks.len() as f64;
        let series = tri!(chart.draw_series(clouds[k].1.iter().map(|p| Circle::new(
            (p[0], p[1]),
            1,
            CLOUD.mix(alpha).filled()
        ))));
        if j + 1 == picks.len() {
            series
                .label("particles (after a few of the localizer's updates)")
                .legend(|(x, y)| Circle::new((x + 10, y), 2, CLOUD.filled()));
        }
    }
    Ok(())
}

/// The localizer's estimate of the position, when the robot localized.
pub(super) fn draw_estimate<DB: DrawingBackend>(
    chart: &mut Map<'_, DB>,
    track: &Track,
) -> Result<(), String> {
    let Some((ex, ey)) = &track.estimate else {
        return Ok(());
    };
    let points: Vec<(f64, f64)> = ex.iter().copied().zip(ey.iter().copied()).collect();
    tri!(chart.draw_series(std::iter::once(PathElement::new(
        points,
        ESTIMATE.stroke_width(1)
    ))))
    .label("localizer's estimate")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], ESTIMATE.stroke_width(1)));
    Ok(())
}
