//! Servo(door): visual servoing through a doorway on the door detector.
//!
//! As in the paper's section 3.1: the robot first positions itself centred on and
//! perpendicular to the doorway, then drives straight at it. Phases:
//!
//! 1. *Acquire*: turn towards where the door should be (the map's door, via odometry) until
//!    the detector reports a door. With `map_check = 1` (default) a sighting counts only
//!    within `gate` metres of the map's door (a map-checked door hypothesis); with
//!    `map_check = 0` Servo does what the paper's detector allows: it takes the
//!    best-looking candidate (highest `appearance`) within `bearing_gate` of the bearing
//!    the odometry expects, whatever the map says is there (any door when none is
//!    expected).
//! 2. *Centre*: drive to the point `align_distance` in front of the door on its axis.
//! 3. *Align*: turn in place to face through the door.
//! 4. *Pass*: drive along the axis, steering by a PID on the heading error plus the
//!    lateral offset, until `exit` metres behind the door plane: `door_completed`,
//!    returning the pose.
//!
//! The door estimate (centre, direction through) is filtered from every sighting within
//! the gate; below the detector's minimum range the last estimate is kept. It fails with
//! `landmark_lost` when no door is seen for `lost_time` before the pass, or when the door
//! turns out not to be passable: the bumper fires, or the front sonar sees a surface at the
//! door plane (a closed door, or a look-alike taken for a doorway).

use super::{Behaviour, BehaviourError, Cause, Observation, Params, Step, Value};
use crate::geom::{wrap_angle, Vec2};
use crate::sim::Command;

#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
enum Phase {
    #[default]
    Acquire,
    Centre,
    Align,
    Pass,
    Done,
}

/// The Servo behaviour (see the module docs). Named options: `gate` (1.0 m), `map_check`
/// (1), `bearing_gate` (degrees; default the detector's half field of view: Servo "turns
/// to face the door", so whatever the image shows is a candidate), `align_distance`
/// (1.2 m), `exit` (0.9 m),
/// `lost_time` (4 s), `speed` (0.25 m/s).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Servo {
    expected: Option<(Vec2, Vec2)>,
    any_door: bool,
    no_door: bool,
    pending_name: Option<String>,
    gate: f64,
    map_check: bool,
    bearing_gate: Option<f64>,
    align_distance: f64,
    exit: f64,
    lost_time: f64,
    speed: f64,
    phase: Phase,
    estimate: Option<(Vec2, f64)>,
    unseen: f64,
    integral: f64,
    last_err: f64,
}

impl Servo {
    fn update_estimate(&mut self, obs: &Observation<'_>) -> bool {
        let pose = obs.odom();
        let mut best: Option<(f64, Vec2, f64)> = None;
        let bearing_gate = self.bearing_gate.unwrap_or_else(|| {
            obs.platform
                .door_detector
                .as_ref()
                .map_or(0.52, |d| d.half_fov)
        });
        for s in &obs.frame.doors {
            let c = pose.to_world(s.centre());
            let through = wrap_angle(pose.theta + s.through);
            if let (false, None, Some((e, _))) = (self.map_check, self.estimate, self.expected) {
                // No map check: the best-looking candidate near the expected bearing.
                let l = pose.to_local(e);
                if wrap_angle(s.bearing - l.y.atan2(l.x)).abs() > bearing_gate {
                    continue;
                }
                let score = -s.appearance;
                if best.is_none_or(|b| score < b.0) {
                    best = Some((score, c, through));
                }
                continue;
            }
            let reference = match (self.estimate, self.expected) {
                (Some((e, _)), _) => Some((e, self.gate * 0.5)),
                (None, Some((e, _))) => Some((e, self.gate)),
                (None, None) => None,
            };
            let score = match reference {
                Some((e, g)) => {
                    let d = c.dist(e);
                    if d > g {
                        continue;
                    }
                    d
                }
                None => s.bearing.abs(),
            };
            if best.is_none_or(|b| score < b.0) {
                best = Some((score, c, through));
            }
        }
        let Some((_, c, through)) = best else {
            return false;
        };
        self.estimate = Some(match self.estimate {
            None => (c, through),
            Some((e, t)) => (
                e + (c - e) * 0.3,
                wrap_angle(t + 0.3 * wrap_angle(through - t)),
            ),
        });
        true
    }

    fn front_blocked(&self, obs: &Observation<'_>, to_plane: f64) -> bool {
        let Some(cfg) = &obs.platform.sonar else {
            return false;
        };
        obs.frame.sonar.iter().zip(&cfg.transducers).any(|(r, t)| {
            t.pose.theta.abs() < 10f64.to_radians()
                && r.echo
                && r.range + t.pose.x < to_plane + 0.35
        })
    }
}

impl Behaviour for Servo {
    fn name(&self) -> &'static str {
        "Servo"
    }
    fn start(&mut self, p: &Params) -> Result<(), BehaviourError> {
        self.expected = None;
        self.any_door = false;
        self.no_door = false;
        self.pending_name = None;
        match p.get("landmark", 0) {
            None => self.any_door = true,
            Some(Value::None) => self.no_door = true,
            Some(Value::Text(t)) if t == "door" || t == "any" => self.any_door = true,
            Some(Value::Text(t)) if t == "none" => self.no_door = true,
            Some(Value::Text(t)) => self.pending_name = Some(t.clone()),
            Some(Value::Door(d)) => self.expected = Some((d.centre(), d.normal())),
            Some(v) => {
                return Err(BehaviourError::bad_parameter(
                    "Servo",
                    "landmark",
                    format!("expected a door, a door's name or \"door\", got {v}"),
                ))
            }
        }
        self.gate = p.number("Servo", "gate", 1.0)?;
        self.map_check = p.number("Servo", "map_check", 1.0)? != 0.0;
        self.bearing_gate = match p.named("bearing_gate") {
            None => None,
            Some(_) => Some(p.number("Servo", "bearing_gate", 0.0)?.to_radians()),
        };
        self.align_distance = p.number("Servo", "align_distance", 1.2)?;
        self.exit = p.number("Servo", "exit", 0.9)?;
        self.lost_time = p.number("Servo", "lost_time", 4.0)?;
        self.speed = p.number("Servo", "speed", 0.25)?;
        self.phase = Phase::Acquire;
        self.estimate = None;
        self.unseen = 0.0;
        self.integral = 0.0;
        self.last_err = 0.0;
        Ok(())
    }
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step {
        if self.phase == Phase::Done {
            return Step::default();
        }
        let pose = obs.odom();
        if self.no_door {
            self.phase = Phase::Done;
            return Step::terminal("door_completed")
                .with_note("no door on this leg")
                .with_values(vec![Value::Pose(pose)]);
        }
        if let Some(name) = self.pending_name.take() {
            match obs.map.door(&name) {
                Some(d) => self.expected = Some((d.door.centre(), d.door.normal())),
                None => {
                    self.phase = Phase::Done;
                    return Step::terminal("landmark_lost")
                        .with_note(format!("the map has no door `{name}`"))
                        .with_cause(Cause::UnknownDoor);
                }
            }
        }
        if obs.frame.bumper {
            self.phase = Phase::Done;
            return Step::terminal("landmark_lost")
                .with_note("not passable: contact at the door")
                .with_cause(Cause::MistakenDoorway);
        }
        let seen = self.update_estimate(obs);
        let in_view = |c: Vec2| {
            let l = pose.to_local(c);
            obs.platform.door_detector.as_ref().is_some_and(|d| {
                let r = l.norm();
                r > d.min_range && r < d.max_range && l.y.atan2(l.x).abs() < d.half_fov * 0.8
            })
        };
        let should_see = match (self.estimate, self.expected) {
            (Some((c, _)), _) | (None, Some((c, _))) => in_view(c),
            (None, None) => true,
        };
        if seen {
            self.unseen = 0.0;
        } else if should_see {
            self.unseen += dt;
        }
        let drive = &obs.platform.drive;
        let Some((c, through)) = self.estimate else {
            if self.unseen > self.lost_time {
                self.phase = Phase::Done;
                return Step::terminal("landmark_lost")
                    .with_note("no door in sight")
                    .with_cause(Cause::DoorNotSeen);
            }
            // Acquire: face where the door should be, or scan.
            let w = match self.expected {
                Some((e, _)) => 1.5 * wrap_angle((e - pose.position()).angle() - pose.theta),
                None => 0.4,
            };
            return Step::drive(Command::new(
                0.0,
                w.clamp(-drive.max_turn_rate, drive.max_turn_rate),
            ));
        };
        if self.phase == Phase::Acquire {
            self.phase = Phase::Centre;
        }
        if self.phase != Phase::Pass && self.unseen > self.lost_time {
            self.phase = Phase::Done;
            return Step::terminal("landmark_lost")
                .with_note("the door went out of sight")
                .with_cause(Cause::DoorLost);
        }
        let n = Vec2::from_angle(through);
        let rel = pose.position() - c;
        let along = rel.dot(n);
        let lateral = rel.dot(n.perp());
        let heading_err = wrap_angle(through - pose.theta);
        match self.phase {
            Phase::Centre => {
                let a = c - n * self.align_distance;
                let to = a - pose.position();
                if to.norm() < 0.12 || along > -0.5 {
                    self.phase = Phase::Align;
                } else {
                    let err = wrap_angle(to.angle() - pose.theta);
                    let v = self.speed * err.cos().max(0.0).powi(2) * (to.norm() / 0.5).min(1.0);
                    return Step::drive(Command::new(
                        v,
                        (2.0 * err).clamp(-drive.max_turn_rate, drive.max_turn_rate),
                    ));
                }
                Step::drive(Command::STOP)
            }
            Phase::Align => {
                if heading_err.abs() < 0.05 {
                    self.phase = Phase::Pass;
                    self.integral = 0.0;
                    self.last_err = 0.0;
                }
                Step::drive(Command::new(
                    0.0,
                    (1.5 * heading_err).clamp(-drive.max_turn_rate, drive.max_turn_rate),
                ))
            }
            Phase::Pass => {
                if along >= self.exit {
                    self.phase = Phase::Done;
                    return Step::terminal("door_completed").with_values(vec![Value::Pose(pose)]);
                }
                if along < 0.0 && along > -1.2 && self.front_blocked(obs, -along) {
                    self.phase = Phase::Done;
                    return Step::terminal("landmark_lost")
                        .with_note("not passable: a surface at the door plane")
                        .with_cause(Cause::MistakenDoorway);
                }
                // PID on the heading error towards the axis.
                let err = wrap_angle(heading_err - (1.5 * lateral).atan());
                self.integral = (self.integral + err * dt).clamp(-0.5, 0.5);
                let deriv = if dt > 0.0 {
                    (err - self.last_err) / dt
                } else {
                    0.0
                };
                self.last_err = err;
                let w = 2.0 * err + 0.2 * self.integral + 0.1 * deriv;
                let v = self.speed * err.cos().max(0.0);
                Step::drive(Command::new(
                    v,
                    w.clamp(-drive.max_turn_rate, drive.max_turn_rate),
                ))
            }
            Phase::Acquire | Phase::Done => Step::default(),
        }
    }
    fn stop(&mut self) {
        self.phase = Phase::Done;
    }
}
