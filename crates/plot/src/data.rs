use model::{Command, Motion, Pose, integrate};

use crate::PlotError;

/// Index of each wanted column in a CSV header, by name.
fn columns<const N: usize>(header: &str, names: [&str; N]) -> Result<[usize; N], PlotError> {
    let fields: Vec<&str> = header.split(',').map(str::trim).collect();
    let mut out = [0; N];
    for (slot, name) in out.iter_mut().zip(names) {
        *slot = fields
            .iter()
            .position(|f| *f == name)
            .ok_or_else(|| PlotError::Csv {
                line: 1,
                problem: format!("no column {name:?} in the header"),
            })?;
    }
    Ok(out)
}

/// Largest magnitude of a value in a tree file or track log.
const MAX_VALUE: f64 = 1e9;

fn number(fields: &[&str], i: usize, line: usize, name: &str) -> Result<f64, PlotError> {
    let raw = fields.get(i).ok_or_else(|| PlotError::Csv {
        line,
        problem: format!("no value for {name:?}"),
    })?;
    let value: f64 = raw.trim().parse().map_err(|_| PlotError::Csv {
        line,
        problem: format!("{name}: {raw:?} is not a number"),
    })?;
    // Infinities and NaN would stretch an axis without end, and magnitudes beyond any
    // room, time or speed overflow the pixel mapping.
    if !value.is_finite() {
        return Err(PlotError::Csv {
            line,
            problem: format!("{name}: {raw:?} is not a finite number"),
        });
    }
    if value.abs() > MAX_VALUE {
        return Err(PlotError::Csv {
            line,
            problem: format!("{name}: {raw:?} is beyond ±{MAX_VALUE:e}, no value a run writes"),
        });
    }
    Ok(value)
}

/// One edge of the RRT: the motion from a parent's pose.
#[derive(Debug, Clone, PartialEq)]
pub struct TreeEdge {
    /// Parent pose.
    pub from: Pose,
    /// Child pose.
    pub to: Pose,
    /// The edge's motions; empty for the straight join to the goal.
    pub motions: Vec<Motion>,
    /// Both ends lie on the extracted path.
    pub on_path: bool,
}

impl TreeEdge {
    /// The edge as drawn: its motions' exact arcs, 2 cm apart (at most 200 pieces a
    /// motion); a straight join when it has none.
    pub fn points(&self) -> Vec<(f64, f64)> {
        if self.motions.is_empty() {
            return vec![(self.from.x, self.from.y), (self.to.x, self.to.y)];
        }
        let mut pose = self.from;
        let mut out = vec![(pose.x, pose.y)];
        for &Motion {
            command: c,
            duration: d,
        } in &self.motions
        {
            let n = ((c.v.abs() * d / 0.02).ceil() as usize).clamp(1, 200);
            for k in 1..=n {
                let p = integrate(pose, c, d * k as f64 / n as f64);
                out.push((p.x, p.y));
            }
            pose = integrate(pose, c, d);
        }
        out
    }
}

/// The RRT as written by `diffbot` (`*.tree.csv`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tree {
    /// Every edge, in growth order.
    pub edges: Vec<TreeEdge>,
    /// Every node's pose.
    pub nodes: Vec<Pose>,
}

impl Tree {
    /// Parses a tree file: columns `index,parent,x,y,theta,edge,v,omega,duration,...,on_path`.
    ///
    /// # Errors
    /// [`PlotError::Csv`] naming the line.
    pub fn from_csv(text: &str) -> Result<Self, PlotError> {
        let mut lines = text.lines();
        let header = lines.next().ok_or(PlotError::Csv {
            line: 1,
            problem: "empty file".into(),
        })?;
        let columns = TreeColumns::of(header)?;
        let rows = lines
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .map(|(k, l)| columns.row(l, k + 2))
            .collect::<Result<Vec<_>, _>>()?;
        let nodes: Vec<Pose> = rows.iter().map(|r| r.pose).collect();
        let edges = link(&nodes, &rows)?;
        Ok(Self { edges, nodes })
    }
}

/// Where a tree file's columns are; `segments` only in files with curved edges.
struct TreeColumns {
    parent: usize,
    pose: [usize; 3],
    edge: usize,
    motion: [usize; 3],
    on_path: usize,
    segments: Option<usize>,
}

/// One line of a tree file, read; the parent is checked once every node is known.
struct TreeRow {
    pose: Pose,
    parent: f64,
    motions: Vec<Motion>,
    on_path: bool,
    line: usize,
}

impl TreeColumns {
    fn of(header: &str) -> Result<Self, PlotError> {
        let segments = columns(header, ["segments"]).ok().map(|[k]| k);
        let [parent, x, y, theta, edge, v, omega, duration, on_path] = columns(
            header,
            [
                "parent", "x", "y", "theta", "edge", "v", "omega", "duration", "on_path",
            ],
        )?;
        Ok(Self {
            parent,
            pose: [x, y, theta],
            edge,
            motion: [v, omega, duration],
            on_path,
            segments,
        })
    }

    /// Line `l`, number `line` in the file.
    fn row(&self, l: &str, line: usize) -> Result<TreeRow, PlotError> {
        let f: Vec<&str> = l.split(',').collect();
        let [ix, iy, it] = self.pose;
        let pose = Pose::new(
            number(&f, ix, line, "x")?,
            number(&f, iy, line, "y")?,
            number(&f, it, line, "theta")?,
        );
        let parent = number(&f, self.parent, line, "parent")?;
        let edge = f.get(self.edge).copied().unwrap_or("").trim();
        let listed = self
            .segments
            .and_then(|k| f.get(k))
            .map(|t| t.trim())
            .filter(|t| !t.is_empty());
        let motions = match (edge, listed) {
            (_, Some(list)) => segments(list, line)?,
            ("motion", None) => {
                let [iv, iw, id] = self.motion;
                vec![Motion::new(
                    Command::new(number(&f, iv, line, "v")?, number(&f, iw, line, "omega")?),
                    number(&f, id, line, "duration")?,
                )]
            }
            _ => Vec::new(),
        };
        let on_path = number(&f, self.on_path, line, "on_path")? != 0.0;
        Ok(TreeRow {
            pose,
            parent,
            motions,
            on_path,
            line,
        })
    }
}

/// A curved edge's motions, `v:omega:duration` separated by `;`.
fn segments(list: &str, line: usize) -> Result<Vec<Motion>, PlotError> {
    list.split(';')
        .map(|piece| {
            let v: Vec<&str> = piece.split(':').collect();
            if v.len() != 3 {
                return Err(PlotError::Csv {
                    line,
                    problem: format!("segment {piece:?} is not v:omega:duration"),
                });
            }
            Ok(Motion::new(
                Command::new(number(&v, 0, line, "v")?, number(&v, 1, line, "omega")?),
                number(&v, 2, line, "duration")?,
            ))
        })
        .collect()
}

/// Every row's edge from its parent (the root has none); an edge is on the path when
/// both its ends are.
fn link(nodes: &[Pose], rows: &[TreeRow]) -> Result<Vec<TreeEdge>, PlotError> {
    let mut edges = Vec::new();
    for (i, row) in rows.iter().enumerate() {
        let parent = row.parent;
        if parent < 0.0 {
            continue;
        }
        let p = parent as usize;
        if p >= nodes.len() || p as f64 != parent {
            return Err(PlotError::Csv {
                line: row.line,
                problem: format!("parent {parent} is not a node"),
            });
        }
        edges.push(TreeEdge {
            from: nodes[p],
            to: nodes[i],
            motions: row.motions.clone(),
            on_path: row.on_path && rows[p].on_path,
        });
    }
    Ok(edges)
}

/// The series of a track log (`*.track.csv`) that the figures use.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Track {
    /// Time (s).
    pub t: Vec<f64>,
    /// True position x (m).
    pub x: Vec<f64>,
    /// True position y (m).
    pub y: Vec<f64>,
    /// True heading (rad).
    pub theta: Vec<f64>,
    /// Applied driving velocity (m/s).
    pub v: Vec<f64>,
    /// Applied steering velocity (rad/s).
    pub omega: Vec<f64>,
    /// Logged position error (m).
    pub position_error: Vec<f64>,
    /// Logged heading error (rad).
    pub heading_error: Vec<f64>,
    /// Row is in the posture phase.
    pub posture: Vec<bool>,
    /// Odometry position, when the log has it.
    pub odometry: Option<(Vec<f64>, Vec<f64>)>,
    /// Footprint clearance, when the log has it.
    pub clearance: Option<Vec<f64>>,
    /// The localizer's estimate of the position, when the robot localized.
    pub estimate: Option<(Vec<f64>, Vec<f64>)>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tree_round_trip_shape() {
        let text = "index,parent,x,y,theta,edge,v,omega,duration,length,on_path\n\
                    0,-1,1,1,0,root,0,0,0,0,1\n\
                    1,0,1.26,1,0,motion,0.26,0,1,0.26,1\n\
                    2,0,1.1,1.05,0.8,motion,0.26,1.82,0.44,0.11,0\n\
                    3,1,1.3,1.0,0,join,0,0,0,0.04,1\n";
        let t = Tree::from_csv(text).unwrap();
        assert_eq!(t.nodes.len(), 4);
        assert_eq!(t.edges.len(), 3);
        assert!(t.edges[0].on_path && !t.edges[1].on_path && t.edges[2].on_path);
        assert!(t.edges[2].motions.is_empty());
        let curve = "index,parent,x,y,theta,edge,v,omega,duration,length,on_path,segments\n\
                     0,-1,1,1,0,root,0,0,0,0,1,\n\
                     1,0,2,1,0,curve,1,2,0.5,1.5,1,1:2:0.5;1:0:1\n";
        let c = Tree::from_csv(curve).unwrap();
        assert_eq!(
            c.edges[0].motions,
            vec![
                Motion::new(Command::new(1.0, 2.0), 0.5),
                Motion::new(Command::new(1.0, 0.0), 1.0)
            ]
        );
        assert!(Tree::from_csv("index,parent\n").is_err());
        let bad = text.replace("1,0,1.26", "1,9,1.26");
        assert!(matches!(
            Tree::from_csv(&bad),
            Err(PlotError::Csv { line: 3, .. })
        ));
    }
}
