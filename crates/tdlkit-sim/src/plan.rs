//! Path planning over the a-priori map: grid A* through open doorways, then the path cut
//! into legs, each ending either in front of a door (to be passed by Servo) or at a
//! waypoint or the goal.
//!
//! The grid has cells of [`PlanConfig::resolution`] metres over the world's bounds; a cell
//! is free when the known map's clearance at its centre is at least
//! [`PlanConfig::clearance`] (robot radius plus a margin). The cell path is shortened by
//! line-of-sight pulling on the same grid.
//!
//! # Complexity
//!
//! Building the grid is `O(g · (s + c))` for `g` cells and `s + c` known shapes; A* is
//! `O(g log g)`. A 12 m × 14 m room at 0.1 m is 17k cells: a few milliseconds.

use crate::geom::{Segment, Vec2};
use crate::world::{KnownDoor, KnownMap};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::fmt;

/// Settings of the planner.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanConfig {
    /// Grid cell side, metres.
    pub resolution: f64,
    /// Smallest distance from the path to a known surface, metres.
    pub clearance: f64,
    /// Distance in front of a door where the leg before it ends, metres.
    pub approach: f64,
    /// Distance behind a door where Servo ends its pass, metres.
    pub exit: f64,
    /// Largest grid (cells) the planner builds.
    pub max_cells: usize,
}

impl Default for PlanConfig {
    fn default() -> Self {
        PlanConfig {
            resolution: 0.1,
            clearance: 0.45,
            approach: 3.0,
            exit: 0.9,
            max_cells: 4_000_000,
        }
    }
}

/// One leg of a plan: go to `goal`, then pass `door` if there is one.
#[derive(Clone, Debug, PartialEq)]
pub struct Leg {
    /// Where the leg's motion ends (in front of the door, or a waypoint, or the goal).
    pub goal: Vec2,
    /// The door to pass at the end of the leg.
    pub door: Option<KnownDoor>,
    /// Where the robot is once the leg is done: behind the door, or `goal`.
    pub end: Vec2,
}

/// Why there is no path.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum PlanError {
    /// The goal is outside the map's bounds.
    GoalOutside,
    /// The goal is inside (or too close to) a known obstacle or wall.
    GoalBlocked,
    /// The start has no free cell within 1 m.
    StartBlocked,
    /// Start and goal are in different free regions (every door between them is closed).
    NoPath,
    /// The grid would exceed [`PlanConfig::max_cells`].
    TooLarge,
}

impl fmt::Display for PlanError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PlanError::GoalOutside => "the goal is outside the map",
            PlanError::GoalBlocked => "the goal lies in a known obstacle",
            PlanError::StartBlocked => "the start is not in free space",
            PlanError::NoPath => "no path to the goal",
            PlanError::TooLarge => "the planning grid would be too large",
        })
    }
}

impl std::error::Error for PlanError {}

struct Grid {
    origin: Vec2,
    res: f64,
    nx: usize,
    ny: usize,
    free: Vec<bool>,
}

impl Grid {
    fn build(map: &KnownMap, cfg: &PlanConfig) -> Result<Grid, PlanError> {
        let b = map.bounds();
        let nx = ((b.max.x - b.min.x) / cfg.resolution).ceil().max(1.0) as usize;
        let ny = ((b.max.y - b.min.y) / cfg.resolution).ceil().max(1.0) as usize;
        if nx.saturating_mul(ny) > cfg.max_cells {
            return Err(PlanError::TooLarge);
        }
        let mut g = Grid {
            origin: b.min,
            res: cfg.resolution,
            nx,
            ny,
            free: vec![false; nx * ny],
        };
        for j in 0..ny {
            for i in 0..nx {
                let c = g.centre(i, j);
                g.free[j * nx + i] = map.clearance(c) >= cfg.clearance;
            }
        }
        Ok(g)
    }

    fn centre(&self, i: usize, j: usize) -> Vec2 {
        self.origin + Vec2::new((i as f64 + 0.5) * self.res, (j as f64 + 0.5) * self.res)
    }

    fn cell(&self, p: Vec2) -> Option<(usize, usize)> {
        let i = ((p.x - self.origin.x) / self.res).floor();
        let j = ((p.y - self.origin.y) / self.res).floor();
        if i < 0.0 || j < 0.0 || i >= self.nx as f64 || j >= self.ny as f64 {
            None
        } else {
            Some((i as usize, j as usize))
        }
    }

    fn is_free(&self, i: usize, j: usize) -> bool {
        self.free[j * self.nx + i]
    }

    /// The free cell nearest to `p` within `r` metres.
    fn nearest_free(&self, p: Vec2, r: f64) -> Option<(usize, usize)> {
        let (ci, cj) = self.cell(p)?;
        if self.is_free(ci, cj) {
            return Some((ci, cj));
        }
        let k = (r / self.res).ceil() as i64;
        let mut best: Option<((usize, usize), f64)> = None;
        for dj in -k..=k {
            for di in -k..=k {
                let (i, j) = (ci as i64 + di, cj as i64 + dj);
                if i < 0 || j < 0 || i >= self.nx as i64 || j >= self.ny as i64 {
                    continue;
                }
                let (i, j) = (i as usize, j as usize);
                let d = self.centre(i, j).dist(p);
                if self.is_free(i, j) && d <= r && best.is_none_or(|(_, bd)| d < bd) {
                    best = Some(((i, j), d));
                }
            }
        }
        best.map(|b| b.0)
    }

    /// Whether the straight line between two points stays on free cells.
    fn line_free(&self, a: Vec2, b: Vec2) -> bool {
        let n = ((a.dist(b) / (self.res * 0.5)).ceil() as usize).max(1);
        (0..=n).all(|k| {
            let p = a + (b - a) * (k as f64 / n as f64);
            self.cell(p).is_some_and(|(i, j)| self.is_free(i, j))
        })
    }

    fn astar(&self, s: (usize, usize), g: (usize, usize)) -> Option<Vec<(usize, usize)>> {
        let idx = |c: (usize, usize)| c.1 * self.nx + c.0;
        let h = |c: (usize, usize)| {
            let dx = c.0.abs_diff(g.0) as u64;
            let dy = c.1.abs_diff(g.1) as u64;
            1000 * dx.max(dy) + 414 * dx.min(dy)
        };
        let n = self.nx * self.ny;
        let mut dist = vec![u64::MAX; n];
        let mut prev = vec![u32::MAX; n];
        let mut heap = BinaryHeap::new();
        dist[idx(s)] = 0;
        heap.push(Reverse((h(s), 0u64, idx(s) as u32)));
        while let Some(Reverse((_, d, u))) = heap.pop() {
            let u = u as usize;
            if d > dist[u] {
                continue;
            }
            if u == idx(g) {
                let mut path = vec![g];
                let mut k = u;
                while prev[k] != u32::MAX {
                    k = prev[k] as usize;
                    path.push((k % self.nx, k / self.nx));
                }
                path.reverse();
                return Some(path);
            }
            let (ui, uj) = ((u % self.nx) as i64, (u / self.nx) as i64);
            for (di, dj, c) in [
                (1, 0, 1000),
                (-1, 0, 1000),
                (0, 1, 1000),
                (0, -1, 1000),
                (1, 1, 1414),
                (1, -1, 1414),
                (-1, 1, 1414),
                (-1, -1, 1414),
            ] {
                let (vi, vj) = (ui + di, uj + dj);
                if vi < 0 || vj < 0 || vi >= self.nx as i64 || vj >= self.ny as i64 {
                    continue;
                }
                let (vi, vj) = (vi as usize, vj as usize);
                if !self.is_free(vi, vj) {
                    continue;
                }
                // No corner cutting.
                if di != 0
                    && dj != 0
                    && (!self.is_free(ui as usize, vj) || !self.is_free(vi, uj as usize))
                {
                    continue;
                }
                let v = vj * self.nx + vi;
                let nd = d + c;
                if nd < dist[v] {
                    dist[v] = nd;
                    prev[v] = u as u32;
                    heap.push(Reverse((nd + h((vi, vj)), nd, v as u32)));
                }
            }
        }
        None
    }
}

/// Plans from `start` to `goal` on `map`: the simplified path (start first, goal last) and
/// its legs.
///
/// # Errors
///
/// A [`PlanError`] saying why no path exists.
pub fn plan_path(
    map: &KnownMap,
    start: Vec2,
    goal: Vec2,
    cfg: &PlanConfig,
) -> Result<(Vec<Vec2>, Vec<Leg>), PlanError> {
    if !map.bounds().contains(goal) {
        return Err(PlanError::GoalOutside);
    }
    let grid = Grid::build(map, cfg)?;
    let gc = grid.cell(goal).ok_or(PlanError::GoalOutside)?;
    if !grid.is_free(gc.0, gc.1) {
        return Err(PlanError::GoalBlocked);
    }
    let sc = grid
        .nearest_free(start, 1.0)
        .ok_or(PlanError::StartBlocked)?;
    let cells = grid.astar(sc, gc).ok_or(PlanError::NoPath)?;
    let mut raw: Vec<Vec2> = cells.iter().map(|&(i, j)| grid.centre(i, j)).collect();
    raw[0] = start;
    *raw.last_mut().unwrap() = goal;
    // Line-of-sight pulling.
    let mut path = vec![raw[0]];
    let mut k = 0;
    while k + 1 < raw.len() {
        let mut far = k + 1;
        for m in (k + 1..raw.len()).rev() {
            if grid.line_free(raw[k], raw[m]) || m == k + 1 {
                far = m;
                break;
            }
        }
        path.push(raw[far]);
        k = far;
    }
    // Legs: cut at every doorway the path crosses.
    let mut legs = Vec::new();
    for w in path.windows(2) {
        let seg = Segment::new(w[0], w[1]);
        let mut crossings: Vec<(f64, &KnownDoor)> = map
            .doors()
            .iter()
            .filter(|d| d.door.passable() && seg.intersects(&d.door.gap()))
            .map(|d| (seg.closest_t(d.door.centre()), d))
            .collect();
        crossings.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, d) in crossings {
            let mut n = d.door.normal();
            if n.dot(w[1] - w[0]) < 0.0 {
                n = -n;
            }
            let c = d.door.centre();
            let mut approach = cfg.approach;
            while approach > 0.3
                && !grid
                    .cell(c - n * approach)
                    .is_some_and(|(i, j)| grid.is_free(i, j))
            {
                approach -= 0.1;
            }
            legs.push(Leg {
                goal: c - n * approach,
                door: Some(d.clone()),
                end: c + n * cfg.exit,
            });
        }
        // A waypoint within a metre of where the previous leg ends (just behind a door,
        // say) is no leg of its own: it would be "done" before it starts.
        if w[1] != goal && legs.last().is_none_or(|l: &Leg| l.end.dist(w[1]) > 1.0) {
            legs.push(Leg {
                goal: w[1],
                door: None,
                end: w[1],
            });
        }
    }
    // A waypoint just before a door is covered by the door's approach point.
    let mut k = 0;
    while k + 1 < legs.len() {
        let next_door = legs[k + 1].door.as_ref().map(|d| d.door.centre());
        if legs[k].door.is_none()
            && next_door.is_some_and(|c| c.dist(legs[k].goal) < cfg.approach + 1.0)
        {
            legs.remove(k);
        } else {
            k += 1;
        }
    }
    let last_end = legs.last().map(|l: &Leg| l.end);
    if last_end.is_none_or(|e| e.dist(goal) > 0.3) {
        legs.push(Leg {
            goal,
            door: None,
            end: goal,
        });
    }
    Ok((path, legs))
}
