//! Plan(goal…): path planning over the a-priori map, handing out legs.
//!
//! The first step after the first start plans from the odometry pose to the goal (through
//! each goal in turn when several are given) with [`crate::plan_path`], then reports
//! `path_available` returning the first leg: `[goal_1, door_1, path]` — the point where the
//! leg's motion ends (in front of the door), the [`Value::Door`] to pass (or
//! [`Value::None`]), and the whole path. `not_accessible` when there is no path.
//!
//! # Legs and `::`
//!
//! In `Plan<goal_i, door_i> :: S(goal_i, door_i)` every success of Plan spawns a copy of `S`
//! and restarts Plan at once. Restarted with the same goal, Plan keeps its path and:
//!
//! * while legs remain, *waits* until the previous leg is done (odometry within
//!   `leg_tolerance`, default 0.6 m, of the leg's end; or, for a leg through a door,
//!   odometry more than 0.3 m behind the door plane and within a metre of its posts —
//!   Servo passes a door by sight, so the odometry may drift off the leg's end), then reports
//!   `path_available` with the next leg — so copies of `S` run one after another, not all
//!   at once (which would blow the copy bound and drive to every goal together);
//! * when every leg has been handed out it fails at once with `not_accessible` (note
//!   "no more legs"). That failure ends the recursion; `::` then terminates when the last
//!   copy of `S` does, with that copy's status, as SPEC §2 says.
//!
//! Waiting longer than `leg_timeout` (default 300 s) fails with `not_accessible`. A start
//! with a different goal plans afresh. Named options: `clearance` (platform radius + 0.07 m),
//! `approach` (3 m), `exit` (0.9 m), `resolution` (0.1 m), `leg_tolerance`,
//! `leg_timeout`.

use super::{point_param, Behaviour, BehaviourError, Cause, Observation, Params, Step, Value};
use crate::geom::Vec2;
use crate::plan::{plan_path, Leg, PlanConfig};

/// A planned path and its legs.
type Planned = (Vec<Vec2>, Vec<Leg>);

/// The Plan behaviour (see the module docs).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Plan {
    goals: Vec<Vec2>,
    clearance: Option<f64>,
    approach: f64,
    exit: f64,
    resolution: f64,
    leg_tolerance: f64,
    leg_timeout: f64,
    legs: Option<Result<Planned, String>>,
    next: usize,
    waited: f64,
    running: bool,
}

impl Plan {
    fn leg_values(&self, path: &[Vec2], leg: &Leg) -> Vec<Value> {
        vec![
            Value::Point(leg.goal),
            leg.door
                .as_ref()
                .map_or(Value::None, |d| Value::Door(d.door.clone())),
            Value::Path(path.to_vec()),
        ]
    }
}

impl Behaviour for Plan {
    fn name(&self) -> &'static str {
        "Plan"
    }
    fn start(&mut self, p: &Params) -> Result<(), BehaviourError> {
        let mut goals = Vec::new();
        match p.named("goal") {
            Some(Value::List(xs)) if xs.iter().all(|x| !matches!(x, Value::Number(_))) => {
                for x in xs {
                    goals.push(point_param("Plan", "goal", x)?);
                }
            }
            Some(v) => goals.push(point_param("Plan", "goal", v)?),
            None => {
                for (n, v) in p.entries() {
                    if n.is_none() {
                        goals.push(point_param("Plan", "goal", v)?);
                    }
                }
            }
        }
        if goals.is_empty() {
            return Err(BehaviourError::bad_parameter(
                "Plan",
                "goal",
                "Plan needs a goal",
            ));
        }
        self.clearance = p
            .named("clearance")
            .map(|_| p.number("Plan", "clearance", 0.45))
            .transpose()?;
        self.approach = p.number("Plan", "approach", 3.0)?;
        self.exit = p.number("Plan", "exit", 0.9)?;
        self.resolution = p.number("Plan", "resolution", 0.1)?;
        self.leg_tolerance = p.number("Plan", "leg_tolerance", 0.6)?;
        self.leg_timeout = p.number("Plan", "leg_timeout", 300.0)?;
        if goals != self.goals {
            self.goals = goals;
            self.legs = None;
            self.next = 0;
        }
        self.waited = 0.0;
        self.running = true;
        Ok(())
    }
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step {
        if !self.running {
            return Step::default();
        }
        if self.legs.is_none() {
            let cfg = PlanConfig {
                resolution: self.resolution,
                clearance: self.clearance.unwrap_or(obs.platform.drive.radius + 0.07),
                approach: self.approach,
                exit: self.exit,
                ..PlanConfig::default()
            };
            let mut from = obs.odom().position();
            let mut path: Vec<Vec2> = Vec::new();
            let mut legs = Vec::new();
            let mut result = Ok(());
            for &g in &self.goals {
                match plan_path(obs.map, from, g, &cfg) {
                    Ok((p, l)) => {
                        if !path.is_empty() {
                            path.pop();
                        }
                        path.extend(p);
                        legs.extend(l);
                        from = g;
                    }
                    Err(e) => {
                        result = Err(format!("({:.2}, {:.2}): {e}", g.x, g.y));
                        break;
                    }
                }
            }
            self.legs = Some(result.map(|()| (path, legs)));
            self.next = 0;
        }
        let (path, legs) = match self.legs.as_ref().expect("planned above") {
            Err(e) => {
                self.running = false;
                return Step::terminal("not_accessible")
                    .with_note(e.clone())
                    .with_cause(Cause::GoalUnreachable);
            }
            Ok(x) => x,
        };
        if self.next >= legs.len() {
            self.running = false;
            return Step {
                events: vec!["not_accessible"],
                note: Some("no more legs".into()),
                cause: Some(Cause::NoMoreLegs),
                ..Step::default()
            };
        }
        if self.next > 0 {
            let prev = &legs[self.next - 1];
            let here = obs.odom().position();
            // Behind the door: Servo passes a door by sight, so the odometry may be off
            // its end by more than the tolerance while the robot is through.
            let through = prev.door.as_ref().is_some_and(|d| {
                let n = (prev.end - d.door.centre()).normalized();
                let rel = here - d.door.centre();
                rel.dot(n) > 0.3 && rel.dot(n.perp()).abs() < 0.5 * d.door.width() + 1.0
            });
            if prev.end.dist(here) > self.leg_tolerance && !through {
                self.waited += dt;
                if self.waited > self.leg_timeout {
                    self.running = false;
                    return Step {
                        events: vec!["not_accessible"],
                        note: Some(format!("leg {} not done in time", self.next)),
                        cause: Some(Cause::LegTimeout),
                        ..Step::default()
                    };
                }
                return Step::default();
            }
        }
        let values = self.leg_values(path, &legs[self.next]);
        self.next += 1;
        self.running = false;
        Step {
            events: vec!["path_available"],
            values,
            note: Some(format!("leg {} of {}", self.next, legs.len())),
            ..Step::default()
        }
    }
    fn stop(&mut self) {
        self.running = false;
    }
}
