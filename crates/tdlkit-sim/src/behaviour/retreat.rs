//! Retreat: the recovery routine after a collision.
//!
//! The paper's Figure 10 ends in a collision with a table because "the Bumper behavior was
//! not invoked, the mobile base completed the task unsuccessfully and did not retry to
//! avoid the obstacle after detecting the collision"; section 3.2 speaks of "particular
//! error recovery routines" invoked on a failure. Retreat is such a routine, for a task
//! that retries after `Bumper`'s `collision`: with the bumper pressed it reports the
//! contact as an obstacle (`obst`: points on the front arc of the footprint, where the
//! switch closed, so GoTo avoids what the detectors missed) and backs off `distance`
//! metres; `retreated` then, or at once when there is no contact. It is not in the prelude:
//! a task file declares its model (`python/tdlkit/data/series/campaigns.tdl`).

use super::{Behaviour, BehaviourError, Cause, Observation, Params, Step, Value};
use crate::geom::Vec2;
use crate::sim::Command;

/// The Retreat behaviour (see the module docs). Named options: `distance` (0.4 m),
/// `speed` (0.1 m/s), `stuck_time` (5 s: no 2 cm of progress backwards → `retreat_failed`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Retreat {
    distance: f64,
    speed: f64,
    stuck_time: f64,
    from: Option<Vec2>,
    best: f64,
    stalled: f64,
    reported: bool,
    running: bool,
}

impl Behaviour for Retreat {
    fn name(&self) -> &'static str {
        "Retreat"
    }
    fn start(&mut self, p: &Params) -> Result<(), BehaviourError> {
        self.distance = p.number("Retreat", "distance", 0.4)?;
        self.speed = p.number("Retreat", "speed", 0.1)?.abs();
        self.stuck_time = p.number("Retreat", "stuck_time", 5.0)?;
        self.from = None;
        self.best = 0.0;
        self.stalled = 0.0;
        self.reported = false;
        self.running = true;
        Ok(())
    }
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step {
        if !self.running {
            return Step::default();
        }
        let pose = obs.odom();
        let from = match self.from {
            Some(p) => p,
            None if !obs.frame.bumper => {
                self.running = false;
                return Step::terminal("retreated")
                    .with_note("no contact")
                    .with_values(vec![Value::Pose(pose)]);
            }
            None => *self.from.insert(pose.position()),
        };
        if !self.reported {
            self.reported = true;
            // The switch closed on the front arc: remember it, a point every 10°.
            let r = obs.platform.drive.radius + 0.05;
            let contact = (-4..=4)
                .map(|k| pose.to_world(Vec2::from_angle(f64::from(k) * 10f64.to_radians()) * r))
                .collect();
            return Step {
                events: vec!["obst"],
                obstacles: contact,
                command: Some(Command::new(-self.speed, 0.0)),
                ..Step::default()
            };
        }
        let gone = pose.position().dist(from);
        if gone >= self.distance {
            self.running = false;
            return Step::terminal("retreated").with_values(vec![Value::Pose(pose)]);
        }
        if gone > self.best + 0.02 {
            self.best = gone;
            self.stalled = 0.0;
        } else {
            self.stalled += dt;
        }
        if self.stalled > self.stuck_time {
            self.running = false;
            return Step::terminal("retreat_failed")
                .with_note("blocked behind")
                .with_cause(Cause::BlockedBehind);
        }
        Step::drive(Command::new(-self.speed, 0.0))
    }
    fn stop(&mut self) {
        self.running = false;
    }
}
