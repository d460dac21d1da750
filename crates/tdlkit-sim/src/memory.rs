//! The detected-obstacle memory shared by the behaviours of one agent.
//!
//! This is how the paper's `obst` event "updates the *obstacles* parameters of the GoTo
//! behaviour": Detect returns the cells it sees with its `obst` event (in [`crate::Step`]'s
//! `obstacles`), the executor inserts them here when the supervisor accepts `obst`, and
//! GoTo, Explore and Follow read this memory (through [`crate::Observation::obstacles`])
//! every step. Cells are in the odometry frame (where the robot believes they are), so
//! they drift with the odometry exactly as in the paper's Figure 9.
//!
//! Storage is a `BTreeMap` keyed by integer cell coordinates: iteration order is fixed,
//! so runs are reproducible.
//!
//! # Complexity
//!
//! `insert` is `O(log n)` per cell; `near(p, r)` is `O(w · log n + k)` for `w` cell columns
//! spanned by `2r` and `k` cells returned.

use crate::geom::Vec2;
use std::collections::BTreeMap;

/// Obstacle cells believed occupied, with the time each was last seen.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleMemory {
    cell: f64,
    cells: BTreeMap<(i32, i32), f64>,
    max_age: Option<f64>,
}

impl Default for ObstacleMemory {
    fn default() -> Self {
        ObstacleMemory::new(0.2)
    }
}

impl ObstacleMemory {
    /// An empty memory with cells of side `cell` metres that never forgets.
    pub fn new(cell: f64) -> ObstacleMemory {
        ObstacleMemory {
            cell,
            cells: BTreeMap::new(),
            max_age: None,
        }
    }

    /// Forget cells not seen for `seconds` (see [`ObstacleMemory::forget_before`]).
    pub fn with_max_age(mut self, seconds: f64) -> ObstacleMemory {
        self.max_age = Some(seconds);
        self
    }

    /// Side of a cell, metres.
    pub fn cell_size(&self) -> f64 {
        self.cell
    }

    fn key(&self, p: Vec2) -> (i32, i32) {
        (
            (p.x / self.cell).floor() as i32,
            (p.y / self.cell).floor() as i32,
        )
    }

    fn centre(&self, k: (i32, i32)) -> Vec2 {
        Vec2::new(
            (k.0 as f64 + 0.5) * self.cell,
            (k.1 as f64 + 0.5) * self.cell,
        )
    }

    /// Marks the cells containing `points` as seen at `time`; returns how many were new.
    pub fn insert(&mut self, points: &[Vec2], time: f64) -> usize {
        let mut new = 0;
        for &p in points {
            if !(p.x.is_finite() && p.y.is_finite()) {
                continue;
            }
            let k = self.key(p);
            if self.cells.insert(k, time).is_none() {
                new += 1;
            }
        }
        if let Some(age) = self.max_age {
            self.forget_before(time - age);
        }
        new
    }

    /// Drops cells last seen before `time`.
    pub fn forget_before(&mut self, time: f64) {
        self.cells.retain(|_, t| *t >= time);
    }

    /// Moves every cell by `f` (a change of frame: the odometry was reset, and the cells,
    /// kept in the odometry frame, must follow it). Cells that land in one cell keep the
    /// latest time.
    pub fn transform(&mut self, f: impl Fn(Vec2) -> Vec2) {
        let old = std::mem::take(&mut self.cells);
        for (k, t) in old {
            let q = f(self.centre(k));
            if !(q.x.is_finite() && q.y.is_finite()) {
                continue;
            }
            let e = self.cells.entry(self.key(q)).or_insert(t);
            *e = e.max(t);
        }
    }

    /// Forgets everything.
    pub fn clear(&mut self) {
        self.cells.clear();
    }

    /// Number of occupied cells.
    pub fn len(&self) -> usize {
        self.cells.len()
    }

    /// Whether no cell is occupied.
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }

    /// Centres of all occupied cells, in a fixed order.
    pub fn points(&self) -> impl Iterator<Item = Vec2> + '_ {
        self.cells.keys().map(|&k| self.centre(k))
    }

    /// Centres of the cells last seen at or after `since`, in a fixed order.
    pub fn points_since(&self, since: f64) -> impl Iterator<Item = Vec2> + '_ {
        self.cells
            .iter()
            .filter(move |(_, &t)| t >= since)
            .map(|(&k, _)| self.centre(k))
    }

    /// Centres of the occupied cells within `r` of `p`, in a fixed order.
    pub fn near(&self, p: Vec2, r: f64) -> Vec<Vec2> {
        self.near_since(p, r, f64::NEG_INFINITY)
    }

    /// Centres of the cells within `r` of `p` last seen at or after `since`.
    pub fn near_since(&self, p: Vec2, r: f64, since: f64) -> Vec<Vec2> {
        let lo = self.key(p - Vec2::new(r, r));
        let hi = self.key(p + Vec2::new(r, r));
        let mut out = Vec::new();
        for ix in lo.0..=hi.0 {
            for (&k, &t) in self.cells.range((ix, lo.1)..=(ix, hi.1)) {
                let c = self.centre(k);
                if t >= since && c.dist(p) <= r {
                    out.push(c);
                }
            }
        }
        out
    }

    /// Forgets the cells inside a free cone: apex `apex`, axis `heading`, half-angle `half`,
    /// up to `range` — space a sonar has just seen through to a farther echo (the clearing
    /// half of an occupancy-grid update, after Moravec and Elfes). Returns how many went.
    pub fn clear_cone(&mut self, apex: Vec2, heading: f64, half: f64, range: f64) -> usize {
        if range <= 0.0 || half <= 0.0 {
            return 0;
        }
        // The cone's bounding box (not the range's square: a sonar cone is narrow, and
        // this runs for every echo of every tick): the apex, the two edge ends and, when
        // the arc crosses an axis direction, that extreme of the arc.
        let mut min = apex;
        let mut max = apex;
        let mut grow = |p: Vec2| {
            min = Vec2::new(min.x.min(p.x), min.y.min(p.y));
            max = Vec2::new(max.x.max(p.x), max.y.max(p.y));
        };
        for a in [heading - half, heading + half] {
            grow(apex + Vec2::new(a.cos(), a.sin()) * range);
        }
        for k in 0..4 {
            let axis = k as f64 * std::f64::consts::FRAC_PI_2;
            if crate::geom::wrap_angle(axis - heading).abs() <= half {
                grow(apex + Vec2::new(axis.cos(), axis.sin()) * range);
            }
        }
        let lo = self.key(min);
        let hi = self.key(max);
        let (s, c) = heading.sin_cos();
        let cos_half = half.cos();
        let mut gone = Vec::new();
        for ix in lo.0..=hi.0 {
            for (&k, _) in self.cells.range((ix, lo.1)..=(ix, hi.1)) {
                let v = self.centre(k) - apex;
                let d = v.norm();
                if d < range && d > 1e-9 && (v.x * c + v.y * s) / d >= cos_half {
                    gone.push(k);
                }
            }
        }
        for k in &gone {
            self.cells.remove(k);
        }
        gone.len()
    }

    /// Whether a cell within `r` of `p` is occupied.
    pub fn any_within(&self, p: Vec2, r: f64) -> bool {
        !self.near(p, r).is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clear_cone_forgets_only_the_cells_inside_the_cone() {
        let mut m = ObstacleMemory::new(0.2);
        // On the axis at 1 m, off the axis at 1 m (30° out), on the axis beyond the range.
        let (on, off, far) = (
            Vec2::new(1.05, 0.05),
            Vec2::new(0.95, 0.55),
            Vec2::new(2.05, 0.05),
        );
        m.insert(&[on, off, far], 1.0);
        assert_eq!(m.clear_cone(Vec2::ZERO, 0.0, 10f64.to_radians(), 1.5), 1);
        assert!(m.near(on, 0.15).is_empty());
        assert_eq!(m.near(off, 0.15).len(), 1, "outside the half-angle");
        assert_eq!(m.near(far, 0.15).len(), 1, "beyond the range");
        assert_eq!(
            m.clear_cone(Vec2::ZERO, std::f64::consts::PI, 0.5, 5.0),
            0,
            "behind"
        );
    }

    #[test]
    fn transform_moves_every_cell_with_the_frame() {
        let mut m = ObstacleMemory::new(0.2);
        m.insert(&[Vec2::new(1.05, 0.05), Vec2::new(2.05, 0.05)], 1.0);
        m.insert(&[Vec2::new(2.05, 0.05)], 3.0);
        // A reset that says the robot is 1 m further along x and turned by 90°.
        let (old, new) = (
            crate::geom::Pose::new(0.0, 0.0, 0.0),
            crate::geom::Pose::new(1.0, 0.0, std::f64::consts::FRAC_PI_2),
        );
        m.transform(|c| new.to_world(old.to_local(c)));
        assert_eq!(m.len(), 2);
        assert_eq!(m.near(Vec2::new(0.9, 1.1), 0.15).len(), 1);
        assert_eq!(m.near(Vec2::new(0.9, 2.1), 0.15).len(), 1);
        assert_eq!(
            m.near_since(Vec2::new(0.9, 2.1), 0.15, 2.0).len(),
            1,
            "time kept"
        );
        assert!(
            m.near(Vec2::new(1.1, 0.1), 0.3).is_empty(),
            "nothing left behind"
        );
    }

    #[test]
    fn near_returns_cells_within_radius_in_order() {
        let mut m = ObstacleMemory::new(0.2);
        assert_eq!(
            m.insert(
                &[
                    Vec2::new(1.05, 0.05),
                    Vec2::new(1.1, 0.1),
                    Vec2::new(3.0, 0.0)
                ],
                0.0
            ),
            2
        );
        let near = m.near(Vec2::new(1.0, 0.0), 0.5);
        assert_eq!(near.len(), 1);
        assert!(near[0].dist(Vec2::new(1.1, 0.1)) < 1e-9);
        assert!(!m.any_within(Vec2::new(-3.0, 0.0), 1.0));
    }

    #[test]
    fn max_age_forgets_old_cells() {
        let mut m = ObstacleMemory::new(0.2).with_max_age(5.0);
        m.insert(&[Vec2::new(0.0, 0.0)], 0.0);
        m.insert(&[Vec2::new(2.0, 0.0)], 10.0);
        assert_eq!(m.len(), 1);
    }
}
