//! Grid distances through C_free: the lattice's heuristic and, on maps, a lower bound on
//! the length of any path.

use geometry::{ClearanceCost, World};

/// The 16 moves of the grid heuristic: king's and knight's moves. Their directions are at
/// most atan(1/2) = 26.57° apart, so a grid path overstates a curve by at most
/// 1 / cos(13.28°) = 1.0275.
pub const MOVES: [(i32, i32); 16] = [
    (1, 0),
    (-1, 0),
    (0, 1),
    (0, -1),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
    (2, 1),
    (2, -1),
    (-2, 1),
    (-2, -1),
    (1, 2),
    (1, -2),
    (-1, 2),
    (-1, -2),
];
/// The most a 16-connected grid path overstates the length of a curve it follows.
pub const GRID_STRETCH: f64 = 1.0275;

/// Where a search from the goal may stop early: once the grid point nearest `point` is
/// settled and the search has gone `margin` times as far again.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StopAt {
    /// The point whose distance is wanted (m).
    pub point: [f64; 2],
    /// How far beyond it, as a multiple of its distance, the search goes on.
    pub margin: f64,
    /// Whether the search heads for `point` (A* with the straight-line distance to it as
    /// its heuristic): it then settles an ellipse round the goal and the point, not a disk
    /// round the goal, and gives a point it did not settle the last key less its
    /// straight-line distance to `point` (what A* knows of it). For a heuristic, not for
    /// bounds: the floors of the integer counts may leave a point settled a unit high.
    pub directed: bool,
}

/// Grid distances to a goal, from a Dijkstra search that may have stopped early.
#[derive(Debug, Clone)]
pub struct GridDistances {
    origin: [f64; 2],
    cell: f64,
    nx: i32,
    ny: i32,
    /// Per point, its distance in [`UNIT`]s of a cell, or `u32::MAX` when not settled.
    dist: Vec<u32>,
    /// What a point not settled is given (m): the search's last key when it stopped early
    /// (every such point is at least that far), 0 when it ran out of points.
    beyond: f64,
    /// The point a directed search headed for: a point not settled gets `beyond` less
    /// its distance to it.
    toward: Option<[f64; 2]>,
}

/// Distances are counted in 1/64 of a cell, each move's length rounded down: a grid path
/// is never longer than counted here says, so bounds built on it stay bounds.
const UNIT: f64 = 64.0;

impl GridDistances {
    /// The distance (m) from the point nearest (x, y) to the goal: a lower bound on its
    /// 16-connected grid distance.
    pub fn at(&self, x: f64, y: f64) -> f64 {
        // Rounding by adding a half and truncating: `round` is a libm call without SSE4.1,
        // and this runs once per successor the lattice proposes.
        let u = (x - self.origin[0]) / self.cell + 0.5;
        let v = (y - self.origin[1]) / self.cell + 0.5;
        if !(u >= 0.0 && v >= 0.0) {
            return 0.0;
        }
        let (i, j) = (u as i32, v as i32);
        if i >= self.nx || j >= self.ny {
            return 0.0;
        }
        match (self.dist[(j * self.nx + i) as usize], self.toward) {
            (u32::MAX, None) => self.beyond,
            (u32::MAX, Some([tx, ty])) => {
                let (px, py) = (
                    self.origin[0] + f64::from(i) * self.cell,
                    self.origin[1] + f64::from(j) * self.cell,
                );
                (self.beyond - (px - tx).hypot(py - ty)).max(0.0)
            }
            (d, _) => f64::from(d) * self.cell / UNIT,
        }
    }

    /// Dijkstra from `goal` over the 16-connected points `origin + (i, j)·cell` covering
    /// `world`, each standing for the square of side `cell` around it; a square is
    /// blocked only when even its farthest corner is inside a C-obstacle of `radius`, so
    /// every free point's square is open. It stops early where `stop_at` says (`None`:
    /// it searches every point it reaches).
    /// `None` once `keep_going` says stop (asked first and every 65 536 pops).
    pub fn from_goal(
        world: &World,
        radius: f64,
        cell: f64,
        goal: [f64; 2],
        stop_at: Option<StopAt>,
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Option<Self> {
        Self::priced(
            world,
            radius,
            cell,
            goal,
            stop_at,
            ClearanceCost::OFF,
            keep_going,
        )
    }

    /// [`GridDistances::from_goal`] with every move priced by `cost` as well as its
    /// length: a move between two points costs its length times the mean of the rates
    /// ([`ClearanceCost::rate`]) at its ends, the trapezoid rule's price of driving it.
    /// That estimates, and does not bound, the priced cost of a path near the grid's
    /// (a curve between the points may keep farther off); it is what a heuristic wants,
    /// not a lower bound. `ClearanceCost::OFF` gives the plain distances.
    pub fn priced(
        world: &World,
        radius: f64,
        cell: f64,
        goal: [f64; 2],
        stop_at: Option<StopAt>,
        cost: ClearanceCost,
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Option<Self> {
        let nx = (world.width() / cell).floor() as i32 + 1;
        let ny = (world.height() / cell).floor() as i32 + 1;
        if !keep_going() {
            return None;
        }
        let open = OpenPoints::new(world, radius, cell, nx, ny, cost.is_off());
        let mut search = Dijkstra::new(open, nx, ny, cost);
        let origin = world.origin();
        let index = |p: [f64; 2]| {
            let i = (((p[0] - origin[0]) / cell).round() as i32).clamp(0, nx - 1);
            let j = (((p[1] - origin[1]) / cell).round() as i32).clamp(0, ny - 1);
            (j * nx + i) as usize
        };
        let toward = stop_at.filter(|s| s.directed).map(|s| s.point);
        search.toward = toward.map(|[x, y]| [(x - origin[0]) / cell, (y - origin[1]) / cell]);
        let stop = stop_at.map(|s| (index(s.point), s.margin));
        let beyond = search.run(index(goal), stop, keep_going)? * cell / UNIT;
        Some(Self {
            origin,
            cell,
            nx,
            ny,
            dist: search.dist,
            beyond,
            toward,
        })
    }

    /// How many points have a distance (the rest get a bound).
    pub fn settled(&self) -> usize {
        self.dist.iter().filter(|&&d| d != u32::MAX).count()
    }
}

/// The state of [`GridDistances::from_goal`]'s search: the points' distances so far (in
/// [`UNIT`]s) and the queue of those still to settle.
struct Dijkstra<'w> {
    open: OpenPoints<'w>,
    nx: i32,
    ny: i32,
    dist: Vec<u32>,
    queue: Buckets,
    /// Each move's length in [`UNIT`]s, rounded down, in the order of [`MOVES`].
    weights: [u32; 16],
    /// Each move's length in cells, in the order of [`MOVES`].
    lengths: [f64; 16],
    /// What clearance costs (off: moves cost their length).
    cost: ClearanceCost,
    /// A directed search's target, in cells from the origin.
    toward: Option<[f64; 2]>,
    /// Per point, its heuristic plus one once asked (0 before); empty until then.
    heuristic: Vec<u32>,
}

/// The most a move's rate may multiply its length, so the bucket ring stays small; the
/// scenario's clearance weight (at most 50) stays below it.
const MAX_RATE: f64 = 64.0;

impl<'w> Dijkstra<'w> {
    fn new(open: OpenPoints<'w>, nx: i32, ny: i32, cost: ClearanceCost) -> Self {
        let lengths = MOVES.map(|(di, dj)| f64::from(di * di + dj * dj).sqrt());
        let weights = lengths.map(|l| (UNIT * l).floor() as u32);
        let longest = weights.iter().max().copied().unwrap_or(0);
        // A directed search's keys also gain at most a move's length of heuristic.
        let span = if cost.is_off() {
            longest
        } else {
            (f64::from(longest) * cost.rate(0.0).min(MAX_RATE)).ceil() as u32
        } + longest
            + 1;
        Self {
            open,
            nx,
            ny,
            dist: vec![u32::MAX; (nx * ny) as usize],
            queue: Buckets::spanning(span),
            weights,
            lengths,
            cost,
            toward: None,
            heuristic: Vec::new(),
        }
    }

    /// Settles points from `goal` until `stop` (its point and margin) says, or the queue
    /// runs out. The last key (in [`UNIT`]s) when it stopped early, every point not
    /// settled being at least that far (less its heuristic), 0 when it ran out; `None`
    /// once `keep_going` says stop.
    fn run(
        &mut self,
        goal: usize,
        stop: Option<(usize, f64)>,
        keep_going: &mut dyn FnMut() -> bool,
    ) -> Option<f64> {
        self.dist[goal] = 0;
        let key = self.h(goal);
        self.queue.push(key, goal);
        let directed = self.toward.is_some();
        let mut settled = vec![false; if directed { self.dist.len() } else { 0 }];
        let (mut limit, mut popped, mut beyond) = (u32::MAX, 0usize, 0.0);
        while let Some((d, k)) = self.queue.pop() {
            popped += 1;
            if popped.is_multiple_of(1 << 16) && !keep_going() {
                return None;
            }
            if directed {
                // Keys are distances plus the heuristic: a point is done once popped.
                if std::mem::replace(&mut settled[k], true) {
                    continue;
                }
            } else if d > self.dist[k] {
                continue;
            }
            if d > limit {
                beyond = f64::from(d);
                break;
            }
            if let Some((s, margin)) = stop
                && k == s
            {
                limit = (f64::from(d) * margin + 8.0 * UNIT).min(f64::from(u32::MAX / 2)) as u32;
            }
            self.relax(k, self.dist[k]);
        }
        if directed {
            // A point still queued holds a tentative distance, which may overstate its
            // own: it gets the bound instead, as one never reached does.
            for (d, _) in self.dist.iter_mut().zip(&settled).filter(|(_, s)| !**s) {
                *d = u32::MAX;
            }
        }
        Some(beyond)
    }

    /// The heuristic of point `k`: its straight-line distance to the target in
    /// [`UNIT`]s, rounded down; 0 for a search from the goal alone.
    /// Kept once found: a point is offered a way many times before it settles.
    fn h(&mut self, k: usize) -> u32 {
        let Some([tx, ty]) = self.toward else {
            return 0;
        };
        if self.heuristic.is_empty() {
            // Zeroed memory comes untouched from the system: only the pages of points the
            // search reaches are ever written.
            self.heuristic = vec![0; self.dist.len()];
        }
        if self.heuristic[k] == 0 {
            let (i, j) = (k as i32 % self.nx, k as i32 / self.nx);
            // hypot's care with overflow is not needed on a grid, and is a libm call.
            let (dx, dy) = (f64::from(i) - tx, f64::from(j) - ty);
            let h = (UNIT * (dx * dx + dy * dy).sqrt()) as u32;
            self.heuristic[k] = h.saturating_add(1);
        }
        self.heuristic[k] - 1
    }

    /// Move weight `w` between points `k` and `m`, priced by the clearance cost.
    fn priced(&self, w: u32, k: usize, m: usize) -> u32 {
        if self.cost.is_off() {
            return w;
        }
        let (a, b) = (self.open.clearance(k), self.open.clearance(m));
        let rate = 0.5 * (self.cost.rate(a) + self.cost.rate(b));
        (f64::from(w) * rate.min(MAX_RATE)).floor() as u32
    }

    /// Offers every open neighbour of point `k`, settled at distance `d`, the way through it.
    fn relax(&mut self, k: usize, d: u32) {
        let nx = self.nx;
        let (i, j) = (k as i32 % nx, k as i32 / nx);
        let cell = self.open.cell;
        for (n, &(di, dj)) in MOVES.iter().enumerate() {
            let w = self.weights[n];
            let (a, b) = (i + di, j + dj);
            if a < 0 || b < 0 || a >= nx || b >= self.ny {
                continue;
            }
            let m = (b * nx + a) as usize;
            // Unpriced, a move that cannot shorten m's way is done with before asking
            // whether it is open (most moves reach a point already reached).
            if self.cost.is_off() && d.saturating_add(w) >= self.dist[m] {
                continue;
            }
            if !self.open.open_from(m, k, self.lengths[n] * cell) {
                continue;
            }
            // A knight's move crosses two cells between its ends; both must be open. They
            // lie one cell and one diagonal from k.
            if di.abs() + dj.abs() == 3 {
                let c1 = ((j + dj / 2) * nx + i + di / 2) as usize;
                let c2 = ((j + dj - dj / 2) * nx + i + di - di / 2) as usize;
                if !self.open.open_from(c1, k, std::f64::consts::SQRT_2 * cell)
                    || !self.open.open_from(c2, k, std::f64::consts::SQRT_2 * cell)
                {
                    continue;
                }
            }
            let w = self.priced(w, k, m);
            let through = d.saturating_add(w);
            if through < self.dist[m] {
                self.dist[m] = through;
                let key = through.saturating_add(self.h(m));
                self.queue.push(key, m);
            }
        }
    }
}

/// Which grid points' squares may hold a free disk centre, each found when the search
/// first asks: a search that stops early (a local goal on a large map) looks at the few
/// points it reaches, not at every point of the map.
struct OpenPoints<'w> {
    world: &'w World,
    radius: f64,
    /// Half a square's diagonal, plus the map's distance slack.
    reach: f64,
    cell: f64,
    nx: i32,
    /// Per point: 0 not yet asked, 1 open, 2 blocked.
    state: Vec<u8>,
    /// Per open point: its disk's clearance, rounded down, or (where
    /// [`OpenPoints::lipschitz`]) a lower bound on it.
    clear: Vec<f32>,
    /// Whether a neighbour's clearance may stand in for a point's own: only where the
    /// clearance is an exact distance (no map, whose is a bound), so 1-Lipschitz, and
    /// only its openness is asked, not its value (no clearance cost).
    lipschitz: bool,
    /// The points within [`SHARED`] cells of a point, nearest first: (di, dj, metres).
    near: Vec<(i32, i32, f64)>,
}

/// Whether the search should ask the world at every point: only a test's oracle does.
fn asking_every_point() -> bool {
    #[cfg(test)]
    return tests::asking_every_point();
    #[cfg(not(test))]
    false
}

/// How far (in cells) one query's clearance opens the points round it.
const SHARED: i32 = 8;

/// The offsets within [`SHARED`] cells, nearest first, with their lengths (m).
fn near(cell: f64) -> Vec<(i32, i32, f64)> {
    let mut near: Vec<(i32, i32, f64)> = (-SHARED..=SHARED)
        .flat_map(|dj| (-SHARED..=SHARED).map(move |di| (di, dj)))
        .filter(|&(di, dj)| (di, dj) != (0, 0) && di * di + dj * dj <= SHARED * SHARED)
        .map(|(di, dj)| (di, dj, cell * f64::from(di * di + dj * dj).sqrt()))
        .collect();
    near.sort_by(|a, b| a.2.total_cmp(&b.2));
    near
}

impl<'w> OpenPoints<'w> {
    fn new(world: &'w World, radius: f64, cell: f64, nx: i32, ny: i32, only_open: bool) -> Self {
        let lipschitz = only_open && world.map().is_none() && !asking_every_point();
        Self {
            world,
            radius,
            // On a map the distance is a lower bound up to `distance_slack` below the
            // truth; a square with a free point must never be called blocked.
            reach: cell * std::f64::consts::SQRT_2 / 2.0 + world.distance_slack(),
            cell,
            nx,
            state: vec![0; (nx * ny) as usize],
            clear: vec![0.0; (nx * ny) as usize],
            lipschitz,
            near: if lipschitz { near(cell) } else { Vec::new() },
        }
    }

    /// [`OpenPoints::open`] for point `m`, `length` metres from the open point `k`. Where
    /// the clearance is 1-Lipschitz, `m`'s is at least `k`'s less `length`: when that
    /// alone keeps it open, the world need not be asked. In the 40 m room of 60 shapes
    /// that spares about half the queries, each a search of the shapes' index; the
    /// answer is the one the query would give (bar a micrometre's margin for rounding).
    #[inline]
    fn open_from(&mut self, m: usize, k: usize, length: f64) -> bool {
        // k's clearance is known only once k was asked (the goal's point never is).
        if self.state[m] == 0
            && self.lipschitz
            && self.state[k] == 1
            && let Some(bound) = opened_by(f64::from(self.clear[k]), length, self.reach)
        {
            (self.state[m], self.clear[m]) = (1, bound);
            return true;
        }
        self.open(m)
    }

    fn open(&mut self, k: usize) -> bool {
        match self.state[k] {
            1 => true,
            2 => false,
            _ => {
                let [ox, oy] = self.world.origin();
                let (i, j) = (k as i32 % self.nx, k as i32 / self.nx);
                let (x, y) = (ox + f64::from(i) * self.cell, oy + f64::from(j) * self.cell);
                let c = self.world.clearance(x, y, self.radius);
                let open = c > -self.reach;
                self.state[k] = if open { 1 } else { 2 };
                self.clear[k] = round_down(c);
                if open && self.lipschitz {
                    self.share(i, j, c);
                }
                open
            }
        }
    }

    /// Opens every point near (i, j), whose clearance `c` was just measured, that `c`
    /// alone keeps open, with its lower bound: one query answers for a disk of points.
    fn share(&mut self, i: i32, j: i32, c: f64) {
        let ny = (self.state.len() / self.nx as usize) as i32;
        for &(di, dj, length) in &self.near {
            // Nearest first: once one is too far, so are the rest.
            let Some(bound) = opened_by(c, length, self.reach) else {
                break;
            };
            let (a, b) = (i + di, j + dj);
            if a < 0 || b < 0 || a >= self.nx || b >= ny {
                continue;
            }
            let m = (b * self.nx + a) as usize;
            match self.state[m] {
                0 => (self.state[m], self.clear[m]) = (1, bound),
                1 => self.clear[m] = self.clear[m].max(bound),
                _ => {}
            }
        }
    }

    /// The clearance of a point [`OpenPoints::open`] has asked about.
    fn clearance(&self, k: usize) -> f64 {
        f64::from(self.clear[k])
    }
}

/// How much lower than a neighbour's clearance less the way between them a point's is
/// taken to be (m): far more than the distance queries' rounding.
const LIPSCHITZ_MARGIN: f64 = 1e-6;

/// The clearance bound of a point `length` metres from one whose clearance is at least
/// `c`, rounded down, when that bound alone keeps the point open (above `-reach`).
fn opened_by(c: f64, length: f64, reach: f64) -> Option<f32> {
    let bound = c - length - LIPSCHITZ_MARGIN;
    (bound > -reach).then(|| round_down(bound))
}

/// `c` rounded down to f32: a clearance kept is never above the truth.
fn round_down(c: f64) -> f32 {
    let down = c as f32;
    if f64::from(down) > c {
        down.next_down()
    } else {
        down
    }
}

/// Dial's bucket queue: integer keys, and no edge longer than the ring, so a ring of
/// buckets holds every key still to come; push and pop take constant time.
#[derive(Debug)]
struct Buckets {
    ring: Vec<Vec<u32>>,
    size: u32,
    current: u32,
    len: usize,
}

impl Buckets {
    /// A queue for moves of at most `span` units: a ring of more buckets than that (a
    /// knight's move is √5 · 64 = 143 units unpriced).
    fn spanning(span: u32) -> Self {
        Self {
            ring: Vec::new(),
            size: (span + 1).next_power_of_two(),
            current: 0,
            len: 0,
        }
    }

    fn push(&mut self, key: u32, item: usize) {
        if self.ring.is_empty() {
            self.ring = vec![Vec::new(); self.size as usize];
            self.current = key;
        }
        // A key below the one being popped (a directed search's heuristic is rounded
        // down, so keys may fall a little) is popped now rather than a whole ring later.
        let key = key.max(self.current);
        self.ring[(key & (self.size - 1)) as usize].push(item as u32);
        self.len += 1;
    }

    fn pop(&mut self) -> Option<(u32, usize)> {
        if self.len == 0 {
            return None;
        }
        loop {
            // The ring's size is a power of two: the mask is the remainder, without a division.
            if let Some(item) = self.ring[(self.current & (self.size - 1)) as usize].pop() {
                self.len -= 1;
                return Some((self.current, item as usize));
            }
            self.current += 1;
        }
    }
}

/// Points of the grid [`grid_lower_bound`] searches, at most: a 100 m map gets 10 cm
/// cells, a 20 m one half its map's cells.
const BOUND_POINTS: f64 = 1_000_000.0;

/// A lower bound (m) on the length of any path of a disk of `radius` from `start` to
/// `goal`: the 16-connected grid distance through the squares that may hold a free point,
/// shrunk by [`GRID_STRETCH`] (the most a grid path of king's and knight's moves overstates
/// a curve it follows) and by a square diagonal (each end is within half of one of its grid
/// point), and never below the straight line.
///
/// It is a bound wherever such a grid path can follow the true one through open squares;
/// a corridor one square wide at exactly atan(1/2) whose centre line runs through square
/// corners would defeat the knight's moves (their two middle squares must be open) and so
/// the bound. `tests/maps.rs` checks it against every planner's paths on random maps.
/// `None` when the grid finds no way at all.
pub fn grid_lower_bound(
    world: &World,
    radius: f64,
    start: [f64; 2],
    goal: [f64; 2],
) -> Option<f64> {
    let area = world.width() * world.height();
    // Finer than the map's cells where there is room: the ends' offsets shrink with them.
    let fine = world.map().map_or(0.05, |m| m.grid().resolution() / 2.0);
    let cell = fine.max((area / BOUND_POINTS).sqrt());
    let stop = StopAt {
        point: start,
        margin: 1.0,
        directed: false,
    };
    let grid = GridDistances::from_goal(world, radius, cell, goal, Some(stop), &mut || true)?;
    let straight = (goal[0] - start[0]).hypot(goal[1] - start[1]);
    let d = grid.at(start[0], start[1]);
    if d == 0.0 && straight > 2.0 * std::f64::consts::SQRT_2 * cell {
        // The goal's point was never reached from here: no grid way, so no path.
        return None;
    }
    // Start and goal are each within half a diagonal of their grid points.
    Some((d / GRID_STRETCH - std::f64::consts::SQRT_2 * cell).max(straight))
}

#[cfg(test)]
#[path = "grid_tests.rs"]
mod tests;
