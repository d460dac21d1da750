//! GoTo, Explore and Follow: motion by an artificial potential field.
//!
//! The field is a unit attraction towards the goal plus, for every obstacle point within
//! the influence distance `ρ0` of the footprint, a repulsion
//! `η (1/ρ − 1/ρ0) / ρ²` (Khatib), `ρ` the point's distance from the footprint. The
//! obstacle points are the agent's [`crate::ObstacleMemory`] (what Detect reported through
//! `obst`, seen within the last `memory_time` seconds, default 30, so stale sonar ghosts
//! fade), the known map's surfaces (`use_map`, default on) and the `obstacles`
//! parameter. A tangential term of the same size as the repulsion, turned towards the
//! goal's side, slides the robot around an obstacle instead of stopping in front of it
//! (the classic local-minimum fix). The base turns towards the field direction and drives
//! at a speed that falls with the heading error and near the goal.

use super::{point_param, Behaviour, BehaviourError, Cause, Observation, Params, Step, Value};
use crate::geom::{wrap_angle, Vec2};
use crate::sim::Command;

/// Settings shared by the field-following behaviours.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Field {
    pub influence: f64,
    pub eta: f64,
    pub use_map: bool,
    pub speed: Option<f64>,
    pub extra: Vec<(Vec2, f64)>,
    pub memory_time: f64,
    side: f64,
}

impl Default for Field {
    fn default() -> Self {
        Field {
            influence: 0.45,
            eta: 0.02,
            use_map: true,
            speed: None,
            extra: Vec::new(),
            memory_time: 30.0,
            side: 0.0,
        }
    }
}

impl Field {
    pub fn configure(
        &mut self,
        name: &str,
        p: &Params,
        obstacles_pos: Option<usize>,
    ) -> Result<(), BehaviourError> {
        self.influence = p.number(name, "influence", 0.45)?;
        self.eta = p.number(name, "eta", 0.02)?;
        self.memory_time = p.number(name, "memory_time", 30.0)?;
        self.speed = p
            .named("speed")
            .map(|_| p.number(name, "speed", 0.0))
            .transpose()?;
        self.use_map = !matches!(p.named("use_map"), Some(Value::Number(x)) if *x == 0.0);
        self.extra.clear();
        self.side = 0.0;
        if let Some(pos) = obstacles_pos {
            if let Some(v) = p.get("obstacles", pos) {
                self.extra = obstacle_list(name, v)?;
            }
        }
        Ok(())
    }

    /// The repulsive vector at `p` and the smallest clearance seen.
    fn repulsion(&self, obs: &Observation<'_>, p: Vec2, radius: f64) -> (Vec2, f64) {
        let rho0 = self.influence;
        let mut f = Vec2::ZERO;
        let mut strongest = 0.0f64;
        let mut min_rho = f64::INFINITY;
        let mut add = |q: Vec2, r: f64| {
            let away = p - q;
            let d = away.norm();
            let rho = (d - radius - r).max(0.05);
            min_rho = min_rho.min(rho);
            if rho < rho0 && d > 0.0 {
                let mag = self.eta * (1.0 / rho - 1.0 / rho0) / (rho * rho);
                strongest = strongest.max(mag);
                f += away * (mag / d);
            }
        };
        let since = obs.time() - self.memory_time;
        let reach = radius + rho0 + obs.obstacles.cell_size();
        for q in obs.obstacles.near_since(p, reach, since) {
            add(q, 0.0);
        }
        for &(q, r) in &self.extra {
            add(q, r);
        }
        if self.use_map {
            for s in obs.map.segments() {
                let q = s.closest_point(p);
                if q.dist(p) < radius + rho0 {
                    add(q, 0.0);
                }
            }
            for c in obs.map.circles() {
                add(c.c, c.r);
            }
        }
        // The blended direction of all the points, with the strength of the nearest: a wall
        // seen as many cells repels like one obstacle, not like many.
        (f.normalized() * strongest.min(4.0), min_rho)
    }

    /// The command that follows the field towards `goal` (or along `heading` when `goal`
    /// is `None`).
    pub fn command(
        &mut self,
        obs: &Observation<'_>,
        goal: Option<Vec2>,
        heading: Vec2,
        slow_radius: f64,
    ) -> Command {
        let pose = obs.odom();
        let p = pose.position();
        let drive = &obs.platform.drive;
        let (attract, dist) = match goal {
            Some(g) => ((g - p).normalized(), g.dist(p)),
            None => (heading, f64::INFINITY),
        };
        let (rep, min_rho) = self.repulsion(obs, p, drive.radius);
        let rn = rep.norm();
        let mut f = attract + rep;
        if rn > 1e-6 {
            let u = rep * (1.0 / rn);
            let s = u.perp().dot(attract);
            // The side is chosen when an obstacle first repels and kept until the repulsion
            // is gone: flipping sides in front of an obstacle is what traps potential fields.
            if self.side == 0.0 {
                self.side = if s >= 0.0 { 1.0 } else { -1.0 };
            }
            let opposing = (-u.dot(attract)).max(0.0);
            f += u.perp() * (self.side * rn * (0.3 + 0.7 * opposing));
        }
        if rn < 0.02 {
            self.side = 0.0;
        }
        let want = f.angle();
        let err = wrap_angle(want - pose.theta);
        let vmax = self.speed.unwrap_or(drive.max_speed).min(drive.max_speed);
        let near_goal = (dist / slow_radius).min(1.0);
        let near_obst = (min_rho / self.influence).clamp(0.3, 1.0);
        let v = vmax * err.cos().max(0.0).powi(2) * near_goal * near_obst;
        let w = (2.0 * err).clamp(-drive.max_turn_rate, drive.max_turn_rate);
        Command::new(v, w)
    }
}

fn obstacle_list(name: &str, v: &Value) -> Result<Vec<(Vec2, f64)>, BehaviourError> {
    match v {
        Value::None => Ok(Vec::new()),
        Value::Text(t) if t == "none" => Ok(Vec::new()),
        Value::Point(p) => Ok(vec![(*p, 0.0)]),
        Value::Path(ps) => Ok(ps.iter().map(|&p| (p, 0.0)).collect()),
        Value::List(xs) => {
            let mut out = Vec::new();
            for x in xs {
                match x {
                    // (x, y, radius)
                    Value::List(t) if t.len() == 3 => {
                        match (t[0].as_number(), t[1].as_number(), t[2].as_number()) {
                            (Some(a), Some(b), Some(r)) => out.push((Vec2::new(a, b), r)),
                            _ => {
                                return Err(BehaviourError::bad_parameter(
                                    name,
                                    "obstacles",
                                    format!("bad obstacle {x}"),
                                ))
                            }
                        }
                    }
                    _ => out.push((point_param(name, "obstacles", x)?, 0.0)),
                }
            }
            Ok(out)
        }
        _ => Err(BehaviourError::bad_parameter(
            name,
            "obstacles",
            format!("expected a list of points, got {v}"),
        )),
    }
}

/// Progress watchdog: fails after `limit` seconds without improving by 0.1 m.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Progress {
    best: f64,
    since: f64,
}

impl Progress {
    pub fn reset(&mut self) {
        self.best = f64::INFINITY;
        self.since = 0.0;
    }
    /// Feeds the current distance still to go; returns how long there has been no progress.
    pub fn update(&mut self, remaining: f64, dt: f64) -> f64 {
        if remaining < self.best - 0.1 {
            self.best = remaining;
            self.since = 0.0;
        } else {
            self.since += dt;
        }
        self.since
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum GoalSpec {
    Point(Vec2),
    Heading,
}

/// `GoTo(goal, obstacles)`: drives to `goal` (odometry frame) by the potential field.
///
/// * `at_goal` when within `tolerance` (default 0.2 m); returns the odometry pose.
/// * `goal_in_obstacle` when two reported obstacle cells lie within half the footprint
///   radius of the goal, or a known obstacle covers it, or when stuck (no 0.1 m of progress for `stuck_time`, default 30 s; the note
///   says which).
/// * `platform_failure` when the drive reports a fault.
///
/// `goal = "heading"` (the prelude's default) drives along the heading at the start for
/// `distance` metres (default 10), then reports `at_goal`. Named options: `tolerance`,
/// `stuck_time`, `distance`, `speed`, `influence`, `eta`, `memory_time`, `use_map` (0 to
/// ignore the map), `goal_fresh` (seconds; default: every remembered cell).
///
/// `goal_fresh` makes the goal check drift-aware: only cells reported within the last
/// `goal_fresh` seconds can declare the goal occupied. A cell is stored in the odometry
/// frame of its time, so an old one has moved, relative to the truth, by all the drift
/// since; older cells still repel, but they cannot end the task.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct GoTo {
    goal: Option<GoalSpec>,
    target: Option<Vec2>,
    heading: Vec2,
    tolerance: f64,
    stuck_time: f64,
    distance: f64,
    goal_fresh: f64,
    field: Field,
    progress: Progress,
    route: Route,
    done: bool,
}

impl GoTo {
    /// Seconds without progress near the goal before the final approach.
    const CREEP_AFTER: f64 = 3.0;
    /// The repulsion range of the final approach, metres.
    const CREEP_INFLUENCE: f64 = 0.12;
}

impl Behaviour for GoTo {
    fn name(&self) -> &'static str {
        "GoTo"
    }
    fn start(&mut self, p: &Params) -> Result<(), BehaviourError> {
        self.goal = Some(match p.get("goal", 0) {
            None | Some(Value::None) => GoalSpec::Heading,
            Some(Value::Text(t)) if t == "heading" => GoalSpec::Heading,
            Some(v) => GoalSpec::Point(point_param("GoTo", "goal", v)?),
        });
        self.field.configure("GoTo", p, Some(1))?;
        self.tolerance = p.number("GoTo", "tolerance", 0.2)?;
        self.stuck_time = p.number("GoTo", "stuck_time", 30.0)?;
        self.distance = p.number("GoTo", "distance", 10.0)?;
        self.goal_fresh = p.number("GoTo", "goal_fresh", f64::INFINITY)?;
        self.target = None;
        self.progress.reset();
        self.route.reset();
        self.done = false;
        Ok(())
    }
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step {
        if self.done || self.goal.is_none() {
            return Step::default();
        }
        let pose = obs.odom();
        let target = *self.target.get_or_insert_with(|| match self.goal {
            Some(GoalSpec::Point(g)) => g,
            _ => pose.position() + pose.heading() * self.distance,
        });
        if self.heading == Vec2::ZERO || self.progress.best.is_infinite() {
            self.heading = (target - pose.position()).normalized();
        }
        if obs.frame.drive_fault {
            self.done = true;
            return Step::terminal("platform_failure")
                .with_note("drive fault")
                .with_cause(Cause::DriveFault);
        }
        let dist = target.dist(pose.position());
        if dist <= self.tolerance {
            self.done = true;
            return Step::terminal("at_goal").with_values(vec![Value::Pose(pose)]);
        }
        let r = obs.platform.drive.radius;
        // Two cells: one stray cell is noise, not an object on the goal.
        let since = obs.time() - self.goal_fresh;
        if obs.obstacles.near_since(target, 0.5 * r, since).len() >= 2
            || obs.map.occupied(target, 0.5 * r)
        {
            self.done = true;
            return Step::terminal("goal_in_obstacle")
                .with_note("an obstacle covers the goal")
                .with_cause(Cause::GoalInObstacle);
        }
        let (aim, remaining) = match self.route.carrot(obs, target, &self.field, dt) {
            Some((c, rest)) if dist > Route::LOOKAHEAD => (c, rest),
            _ => (target, dist),
        };
        // A longer route (a new obstacle found) is not a lack of progress; progress is
        // measured along the route.
        if remaining > self.progress.best + 0.5 && self.progress.best.is_finite() {
            self.progress.best = remaining;
        }
        let stalled = self.progress.update(remaining, dt);
        if stalled > self.stuck_time {
            self.done = true;
            return Step::terminal("goal_in_obstacle")
                .with_note(format!("stuck: no progress for {:.0} s", self.stuck_time))
                .with_cause(Cause::Stuck);
        }
        let slow = if aim == target { 0.6 } else { 0.01 };
        if aim == target && stalled > Self::CREEP_AFTER {
            // Final approach: within the last stretch the full repulsion range can hold the
            // robot off a goal it fits at (between two desks); a short range lets it creep
            // in. The bumper still stops it on contact.
            let influence = self.field.influence;
            self.field.influence = Self::CREEP_INFLUENCE.min(influence);
            let c = self.field.command(obs, Some(aim), self.heading, slow);
            self.field.influence = influence;
            return Step::drive(c);
        }
        Step::drive(self.field.command(obs, Some(aim), self.heading, slow))
    }
    fn stop(&mut self) {
        self.done = true;
    }
}

/// `Explore`: GoTo without a goal — along the heading it had when started, around
/// obstacles. `area_explored` after `distance` metres (default 15) or when blocked (no
/// progress along the heading for `stuck_time`, default 10 s: the free space that way is
/// explored); `platform_failure` on a drive fault.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Explore {
    origin: Option<(Vec2, Vec2)>,
    distance: f64,
    stuck_time: f64,
    field: Field,
    progress: Progress,
    done: bool,
    started: bool,
}

impl Behaviour for Explore {
    fn name(&self) -> &'static str {
        "Explore"
    }
    fn start(&mut self, p: &Params) -> Result<(), BehaviourError> {
        self.field.configure("Explore", p, None)?;
        self.distance = p.number("Explore", "distance", 15.0)?;
        self.stuck_time = p.number("Explore", "stuck_time", 10.0)?;
        self.origin = None;
        self.progress.reset();
        self.done = false;
        self.started = true;
        Ok(())
    }
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step {
        if self.done || !self.started {
            return Step::default();
        }
        let pose = obs.odom();
        let (o, h) = *self.origin.get_or_insert((pose.position(), pose.heading()));
        if obs.frame.drive_fault {
            self.done = true;
            return Step::terminal("platform_failure")
                .with_note("drive fault")
                .with_cause(Cause::DriveFault);
        }
        let along = (pose.position() - o).dot(h);
        if along >= self.distance {
            self.done = true;
            return Step::terminal("area_explored").with_values(vec![Value::Pose(pose)]);
        }
        if self.progress.update(self.distance - along, dt) > self.stuck_time {
            self.done = true;
            return Step::terminal("area_explored")
                .with_note("blocked ahead")
                .with_values(vec![Value::Pose(pose)]);
        }
        Step::drive(self.field.command(obs, None, h, 1.0))
    }
    fn stop(&mut self) {
        self.done = true;
    }
}

/// `Follow(leader)`: keeps `distance` (default 1.0 m) behind the agent `leader` (`A` or, as
/// the paper writes it, `agent_A`), avoiding
/// obstacles by the same field. `leader_stopped` when the leader has stood still for
/// `stop_time` (default 3 s) and the follower is in place; `leader_lost` when the leader is
/// not reported, or farther than `max_range` (default 10 m), for `lost_time` (default 2 s).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Follow {
    leader: String,
    distance: f64,
    stop_time: f64,
    lost_time: f64,
    max_range: f64,
    still: f64,
    lost: f64,
    field: Field,
    done: bool,
}

impl Behaviour for Follow {
    fn name(&self) -> &'static str {
        "Follow"
    }
    fn start(&mut self, p: &Params) -> Result<(), BehaviourError> {
        self.leader = match p.get("leader", 0) {
            // The paper writes the leader as `agent_A` (`Follow_B(agent_A)`): the agent `A`.
            Some(Value::Text(t)) => t.strip_prefix("agent_").unwrap_or(t).to_owned(),
            other => {
                return Err(BehaviourError::bad_parameter(
                    "Follow",
                    "leader",
                    format!(
                        "expected an agent name, got {}",
                        other.cloned().unwrap_or(Value::None)
                    ),
                ))
            }
        };
        self.field.configure("Follow", p, None)?;
        self.distance = p.number("Follow", "distance", 1.0)?;
        self.stop_time = p.number("Follow", "stop_time", 3.0)?;
        self.lost_time = p.number("Follow", "lost_time", 2.0)?;
        self.max_range = p.number("Follow", "max_range", 10.0)?;
        self.still = 0.0;
        self.lost = 0.0;
        self.done = false;
        Ok(())
    }
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step {
        if self.done || self.leader.is_empty() {
            return Step::default();
        }
        let me = obs.odom();
        let leader = obs.agents.iter().find(|a| a.name == self.leader);
        let Some(l) = leader.filter(|l| l.pose.position().dist(me.position()) <= self.max_range)
        else {
            self.lost += dt;
            if self.lost > self.lost_time {
                self.done = true;
                return Step::terminal("leader_lost")
                    .with_note(format!("no report of `{}`", self.leader))
                    .with_cause(Cause::LeaderLost);
            }
            return Step::drive(Command::STOP);
        };
        self.lost = 0.0;
        let target = l.pose.position() - l.pose.heading() * self.distance;
        let in_place = target.dist(me.position()) < 0.5;
        if l.speed.abs() < 0.01 {
            self.still += dt;
        } else {
            self.still = 0.0;
        }
        if self.still >= self.stop_time && in_place {
            self.done = true;
            return Step::terminal("leader_stopped").with_values(vec![Value::Pose(me)]);
        }
        if in_place {
            let err = wrap_angle(l.pose.theta - me.theta);
            return Step::drive(Command::new(l.speed.max(0.0), 1.5 * err));
        }
        let goal_dir = (target - me.position()).normalized();
        Step::drive(self.field.command(obs, Some(target), goal_dir, 1.0))
    }
    fn stop(&mut self) {
        self.done = true;
    }
}

/// The known map's clearance on a grid, computed once per map (it does not change).
#[derive(Clone, Debug, PartialEq)]
struct ClearanceGrid {
    origin: Vec2,
    res: f64,
    nx: usize,
    ny: usize,
    clear: Vec<f32>,
}

impl ClearanceGrid {
    fn build(obs: &Observation<'_>, res: f64) -> ClearanceGrid {
        let b = obs.map.bounds();
        let nx = ((b.max.x - b.min.x) / res).ceil().max(1.0) as usize;
        let ny = ((b.max.y - b.min.y) / res).ceil().max(1.0) as usize;
        let mut g = ClearanceGrid {
            origin: b.min,
            res,
            nx,
            ny,
            clear: vec![0.0; nx * ny],
        };
        for j in 0..ny {
            for i in 0..nx {
                let c = g.centre(i, j);
                g.clear[j * nx + i] = obs.map.clearance(c) as f32;
            }
        }
        g
    }
    fn centre(&self, i: usize, j: usize) -> Vec2 {
        self.origin + Vec2::new((i as f64 + 0.5) * self.res, (j as f64 + 0.5) * self.res)
    }
    fn cell(&self, p: Vec2) -> Option<usize> {
        let i = ((p.x - self.origin.x) / self.res).floor();
        let j = ((p.y - self.origin.y) / self.res).floor();
        if i < 0.0 || j < 0.0 || i >= self.nx as f64 || j >= self.ny as f64 {
            None
        } else {
            Some(j as usize * self.nx + i as usize)
        }
    }
}

/// GoTo's escape from the field's local minima: a route through free space, replanned
/// every `replan` seconds by A* on a 0.1 m grid over the known map (hard: cells closer to
/// a known surface than the footprint radius are blocked; a margin costs more) and the
/// obstacle memory (soft: cells within the radius of a remembered obstacle cost 40 times
/// as much, so a sonar ghost in a doorway slows the route but cannot close it). The
/// field then follows a carrot `lookahead` metres along the route instead of pulling
/// straight at the goal; the repulsion still keeps the robot off what it sees.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Route {
    grid: Option<ClearanceGrid>,
    path: Vec<Vec2>,
    goal: Option<Vec2>,
    age: f64,
    /// The footprint radius `base` was computed for, and the static cost of entering each
    /// cell (×10) for it: it depends on the map and the radius only, so it is computed once.
    base_radius: f64,
    base: Vec<u32>,
    scratch: Scratch,
}

/// Buffers of the search, kept between plans (a plan a second would otherwise allocate and
/// fault in three grid-sized arrays). They carry no state from one plan to the next, so
/// they take no part in comparisons.
#[derive(Clone, Debug, Default)]
struct Scratch {
    cost: Vec<u32>,
    dist: Vec<u32>,
    prev: Vec<u32>,
    heap: std::collections::BinaryHeap<std::cmp::Reverse<(u32, u32, u32)>>,
}

impl PartialEq for Scratch {
    fn eq(&self, _: &Scratch) -> bool {
        true
    }
}

impl Route {
    const REPLAN: f64 = 1.0;
    const LOOKAHEAD: f64 = 0.8;

    pub fn reset(&mut self) {
        self.path.clear();
        self.goal = None;
        self.age = f64::INFINITY;
    }

    /// The point to steer at and the length of the route still to go (`None`: go straight).
    pub fn carrot(
        &mut self,
        obs: &Observation<'_>,
        goal: Vec2,
        field: &Field,
        dt: f64,
    ) -> Option<(Vec2, f64)> {
        let p = obs.odom().position();
        self.age += dt;
        if self.goal != Some(goal) || self.age >= Self::REPLAN || self.path.is_empty() {
            self.goal = Some(goal);
            self.age = 0.0;
            self.path = self.plan(obs, p, goal, field).unwrap_or_default();
        }
        if self.path.len() < 2 {
            return None;
        }
        // The nearest route point, then `LOOKAHEAD` metres on.
        let (k0, _) = self
            .path
            .iter()
            .enumerate()
            .map(|(k, q)| (k, q.dist(p)))
            .fold((0, f64::INFINITY), |b, x| if x.1 < b.1 { x } else { b });
        let mut k = k0;
        let mut run = 0.0;
        while k + 1 < self.path.len() && run < Self::LOOKAHEAD {
            run += self.path[k].dist(self.path[k + 1]);
            k += 1;
        }
        let mut rest = self.path[k0].dist(p);
        for w in self.path[k0..].windows(2) {
            rest += w[0].dist(w[1]);
        }
        Some((self.path[k], rest))
    }

    fn plan(
        &mut self,
        obs: &Observation<'_>,
        start: Vec2,
        goal: Vec2,
        field: &Field,
    ) -> Option<Vec<Vec2>> {
        if self
            .grid
            .as_ref()
            .is_none_or(|g| g.origin != obs.map.bounds().min)
        {
            self.grid = Some(ClearanceGrid::build(obs, 0.1));
            self.base.clear();
        }
        let g = self.grid.as_ref().expect("built above");
        let r = obs.platform.drive.radius;
        let n = g.nx * g.ny;
        let (s, t) = (g.cell(start)?, g.cell(goal)?);
        if (g.clear[t] as f64) < r {
            return None; // the goal is in a known obstacle: the field and the test decide
        }
        if self.base.len() != n || self.base_radius != r {
            self.base_radius = r;
            self.base = g
                .clear
                .iter()
                .map(|&c| {
                    let c = c as f64;
                    if c < r + 0.02 {
                        u32::MAX
                    } else if c < r + 0.35 {
                        10 + (60.0 * (r + 0.35 - c)) as u32
                    } else {
                        10
                    }
                })
                .collect();
        }
        // Cost of entering each cell, ×10.
        let Scratch {
            cost,
            dist,
            prev,
            heap,
        } = &mut self.scratch;
        cost.clear();
        cost.extend_from_slice(&self.base);
        let since = obs.time() - field.memory_time;
        let reach = r + 0.1;
        let k = (reach / g.res).ceil() as i64;
        for q in obs.obstacles.points_since(since) {
            let Some(c) = g.cell(q) else { continue };
            let (ci, cj) = ((c % g.nx) as i64, (c / g.nx) as i64);
            for dj in -k..=k {
                for di in -k..=k {
                    let (i, j) = (ci + di, cj + dj);
                    if i < 0 || j < 0 || i >= g.nx as i64 || j >= g.ny as i64 {
                        continue;
                    }
                    let v = j as usize * g.nx + i as usize;
                    // Cells already at the memory's cost (points cluster) skip the distance.
                    if cost[v] < 400 && g.centre(i as usize, j as usize).dist(q) <= reach {
                        cost[v] = 400;
                    }
                }
            }
        }
        cost[s] = cost[s].min(10);
        if cost[t] == u32::MAX {
            cost[t] = 10;
        }
        let (ti, tj) = ((t % g.nx) as i64, (t / g.nx) as i64);
        let h = |v: usize| {
            let dx = ((v % g.nx) as i64 - ti).unsigned_abs();
            let dy = ((v / g.nx) as i64 - tj).unsigned_abs();
            (10 * dx.max(dy) + 4 * dx.min(dy)) as u32
        };
        dist.clear();
        dist.resize(n, u32::MAX);
        prev.clear();
        prev.resize(n, u32::MAX);
        heap.clear();
        dist[s] = 0;
        heap.push(std::cmp::Reverse((h(s), 0u32, s as u32)));
        let mut found = false;
        while let Some(std::cmp::Reverse((_, d, u))) = heap.pop() {
            let u = u as usize;
            if d > dist[u] {
                continue;
            }
            if u == t {
                found = true;
                break;
            }
            let (ui, uj) = ((u % g.nx) as i64, (u / g.nx) as i64);
            for (di, dj, diag) in [
                (1, 0, false),
                (-1, 0, false),
                (0, 1, false),
                (0, -1, false),
                (1, 1, true),
                (1, -1, true),
                (-1, 1, true),
                (-1, -1, true),
            ] {
                let (vi, vj) = (ui + di, uj + dj);
                if vi < 0 || vj < 0 || vi >= g.nx as i64 || vj >= g.ny as i64 {
                    continue;
                }
                let v = vj as usize * g.nx + vi as usize;
                let c = cost[v];
                if c == u32::MAX {
                    continue;
                }
                let step = if diag { c + c * 2 / 5 } else { c };
                let nd = d.saturating_add(step);
                if nd < dist[v] {
                    dist[v] = nd;
                    prev[v] = u as u32;
                    heap.push(std::cmp::Reverse((nd.saturating_add(h(v)), nd, v as u32)));
                }
            }
        }
        if !found {
            return None;
        }
        let mut cells = vec![t];
        let mut u = t;
        while prev[u] != u32::MAX {
            u = prev[u] as usize;
            cells.push(u);
        }
        cells.reverse();
        let mut path: Vec<Vec2> = cells
            .iter()
            .map(|&c| g.centre(c % g.nx, c / g.nx))
            .collect();
        path[0] = start;
        *path.last_mut().expect("non-empty") = goal;
        Some(path)
    }
}
