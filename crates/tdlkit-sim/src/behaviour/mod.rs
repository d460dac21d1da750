//! The paper's macro behaviours (section 3.1) as closed-loop controllers, and the
//! [`Behaviour`] trait an executor drives.
//!
//! # Lifecycle
//!
//! The verbs are fixed: [`Behaviour::start`] (with parameters), then [`Behaviour::step`]
//! once per tick with the robot's [`Observation`] and the tick length, until the executor
//! calls [`Behaviour::stop`] (because the supervisor left the behaviour's running states:
//! it reported a terminal event, or `#` interrupted it). `step` is non-blocking and
//! cheap (microseconds; Plan's first step plans, a few milliseconds). An instance may be
//! started again after it stopped: `::` restarts its left operand, and Plan relies on being
//! the same object to hand out its legs one by one (see [`builtin`]).
//!
//! # What a step returns
//!
//! A [`Step`]: event labels (the prelude's names: `obst`, `at_goal`, `collision`, …), an
//! optional actuator [`Command`], the values returned on success (bound by `R<v>`), the
//! obstacle cells carried by `obst`, and an optional odometry reset (Localize).
//!
//! # Shared state
//!
//! Behaviours of one agent share exactly two things, both owned by the executor and passed
//! read-only in the [`Observation`]: the [`ObstacleMemory`] (written by the executor from
//! `obst` events) and the odometry (reset by the executor from
//! [`Step::odometry_reset`]).

use crate::geom::{Pose, Vec2};
use crate::memory::ObstacleMemory;
use crate::platform::{behaviour_requirements, Capability, Platform};
use crate::sim::{AgentState, Command, SensorFrame};
use crate::world::{Door, KnownMap};
use std::fmt;
use tdlkit_ir::vocabulary::Cause;

mod motion;
mod plan;
mod retreat;
mod servo;
mod simple;
mod vision;

pub use motion::{Explore, Follow, GoTo};
pub use plan::Plan;
pub use retreat::Retreat;
pub use servo::Servo;
pub use simple::{Bumper, Detect, Init, Timeout, Wait};
pub use vision::{Localize, LookFor, Track};

/// What a behaviour sees in one tick. Nothing here is ground truth: poses are odometry,
/// obstacles are what Detect reported, the map is the a-priori one.
#[derive(Clone, Copy, Debug)]
pub struct Observation<'a> {
    /// The robot's sensors and odometry now.
    pub frame: &'a SensorFrame,
    /// The platform (for limits and sensor geometry).
    pub platform: &'a Platform,
    /// The a-priori map.
    pub map: &'a KnownMap,
    /// Obstacles reported so far (odometry frame).
    pub obstacles: &'a ObstacleMemory,
    /// The other agents' communicated states.
    pub agents: &'a [AgentState],
}

impl Observation<'_> {
    /// Simulated time, seconds.
    pub fn time(&self) -> f64 {
        self.frame.time
    }
    /// Odometry pose.
    pub fn odom(&self) -> Pose {
        self.frame.odom
    }
}

/// A parameter or a returned value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// Nothing (a leg without a door; a parameter left at its default).
    None,
    /// A number.
    Number(f64),
    /// A string: a name (`"door-105"`, an agent) or a keyword (`"heading"`, `"any"`).
    Text(String),
    /// A point, metres.
    Point(Vec2),
    /// A pose.
    Pose(Pose),
    /// A doorway of the a-priori map (what Plan returns for Servo).
    Door(Door),
    /// A polyline, metres.
    Path(Vec<Vec2>),
    /// Several values.
    List(Vec<Value>),
}

impl Value {
    /// The point this value denotes (a point, a pose's position, a door's centre).
    pub fn as_point(&self) -> Option<Vec2> {
        match self {
            Value::Point(p) => Some(*p),
            Value::Pose(p) => Some(p.position()),
            Value::Door(d) => Some(d.centre()),
            _ => None,
        }
    }
    /// The number, if it is one.
    pub fn as_number(&self) -> Option<f64> {
        match self {
            Value::Number(x) => Some(*x),
            _ => None,
        }
    }
    /// The text, if it is text.
    pub fn as_text(&self) -> Option<&str> {
        match self {
            Value::Text(s) => Some(s),
            _ => None,
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::None => f.write_str("none"),
            Value::Number(x) => write!(f, "{x}"),
            Value::Text(s) => write!(f, "{s:?}"),
            Value::Point(p) => write!(f, "({}, {})", p.x, p.y),
            Value::Pose(p) => write!(f, "({}, {}, {})", p.x, p.y, p.theta),
            Value::Door(d) => write!(f, "door {}", d.name),
            Value::Path(p) => write!(f, "path of {} points", p.len()),
            Value::List(v) => {
                f.write_str("[")?;
                for (i, x) in v.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{x}")?;
                }
                f.write_str("]")
            }
        }
    }
}

/// The parameters of one start: positional (as written in the task, `GoTo(goal)`) and/or
/// named (`tolerance = 0.3`). A behaviour looks a parameter up by name first, then by its
/// position among the unnamed ones.
///
/// It remembers which names were looked up, so the executor can tell a behaviour option the
/// behaviour never reads (`--param GoTo.stuk_time=60`, a typo) from one it uses.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Params {
    entries: Vec<(Option<String>, Value)>,
    asked: std::cell::RefCell<Vec<String>>,
}

impl Params {
    /// No parameters.
    pub fn new() -> Params {
        Params::default()
    }
    /// Positional parameters, in order.
    pub fn positional(values: impl IntoIterator<Item = Value>) -> Params {
        Params {
            entries: values.into_iter().map(|v| (None, v)).collect(),
            asked: Default::default(),
        }
    }
    /// Adds a named parameter.
    pub fn with(mut self, name: &str, value: Value) -> Params {
        self.entries.push((Some(name.to_string()), value));
        self
    }
    /// Adds a positional (`name = None`) or named parameter.
    pub fn push(&mut self, name: Option<&str>, value: Value) {
        self.entries.push((name.map(str::to_string), value));
    }
    fn ask(&self, name: &str) {
        let mut asked = self.asked.borrow_mut();
        if !asked.iter().any(|a| a == name) {
            asked.push(name.to_owned());
        }
    }
    /// Marks every named parameter as read (a behaviour that receives them all, such as a
    /// Python one).
    pub fn ask_all(&self) {
        for (n, _) in &self.entries {
            if let Some(n) = n {
                self.ask(n);
            }
        }
    }
    /// The named parameters no lookup asked for, in order.
    pub fn unasked(&self) -> Vec<&str> {
        let asked = self.asked.borrow();
        self.entries
            .iter()
            .filter_map(|(n, _)| n.as_deref())
            .filter(|n| !asked.iter().any(|a| a == n))
            .collect()
    }
    /// The names looked up so far, in order.
    pub fn asked(&self) -> Vec<String> {
        self.asked.borrow().clone()
    }
    /// The parameter called `name`, else the `position`-th unnamed one.
    pub fn get(&self, name: &str, position: usize) -> Option<&Value> {
        self.ask(name);
        self.entries
            .iter()
            .find(|(n, _)| n.as_deref() == Some(name))
            .map(|(_, v)| v)
            .or_else(|| {
                self.entries
                    .iter()
                    .filter(|(n, _)| n.is_none())
                    .nth(position)
                    .map(|(_, v)| v)
            })
    }
    /// The named parameter `name`.
    pub fn named(&self, name: &str) -> Option<&Value> {
        self.ask(name);
        self.entries
            .iter()
            .find(|(n, _)| n.as_deref() == Some(name))
            .map(|(_, v)| v)
    }
    /// The named number `name`, or `default`.
    ///
    /// # Errors
    ///
    /// When the parameter is there but is not a finite number.
    pub fn number(&self, behaviour: &str, name: &str, default: f64) -> Result<f64, BehaviourError> {
        match self.named(name) {
            None => Ok(default),
            Some(Value::Number(x)) if x.is_finite() => Ok(*x),
            Some(v) => Err(BehaviourError::bad_parameter(
                behaviour,
                name,
                format!("expected a number, got {v}"),
            )),
        }
    }
    /// The entries, in order.
    pub fn entries(&self) -> &[(Option<String>, Value)] {
        &self.entries
    }
}

/// What one step of a behaviour gives back.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Step {
    /// Events reported this tick, in order (prelude labels: `obst`, `at_goal`, …).
    pub events: Vec<&'static str>,
    /// The command for the base, if this behaviour drives.
    pub command: Option<Command>,
    /// Values returned with a successful terminal event (bound by `R<v>` in order).
    pub values: Vec<Value>,
    /// Obstacle points (odometry frame) carried by an `obst` event.
    pub obstacles: Vec<Vec2>,
    /// A new odometry pose (Localize's success): the executor resets the odometry to it.
    pub odometry_reset: Option<Pose>,
    /// Space seen to be free (odometry frame): the executor forgets the remembered obstacle
    /// cells inside these cones before it stores this step's `obstacles`.
    pub free: Vec<FreeCone>,
    /// Why a terminal event happened, for the trace (`"stuck for 20 s"`).
    pub note: Option<String>,
    /// Why a failure event happened, as a stable code (the vocabulary's failure causes of
    /// this behaviour, `tdlkit_ir::vocabulary`); tools classify by it, never by `note`.
    pub cause: Option<Cause>,
}

/// A cone of space a sensor saw through: apex, axis heading, half-angle, length (metres,
/// radians; odometry frame).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FreeCone {
    /// Where the cone starts (the transducer).
    pub apex: Vec2,
    /// Direction of its axis.
    pub heading: f64,
    /// Half of its opening angle.
    pub half_width: f64,
    /// How far it is free.
    pub range: f64,
}

impl Step {
    /// A step that only drives.
    pub fn drive(cmd: Command) -> Step {
        Step {
            command: Some(cmd),
            ..Step::default()
        }
    }
    /// A step reporting `event` and stopping the base.
    pub fn terminal(event: &'static str) -> Step {
        Step {
            events: vec![event],
            command: Some(Command::STOP),
            ..Step::default()
        }
    }
    /// Adds a note.
    pub fn with_note(mut self, note: impl Into<String>) -> Step {
        self.note = Some(note.into());
        self
    }
    /// Adds the failure cause (and the note beside it, when there is one).
    pub fn with_cause(mut self, cause: Cause) -> Step {
        self.cause = Some(cause);
        self
    }
    /// Sets the returned values.
    pub fn with_values(mut self, values: Vec<Value>) -> Step {
        self.values = values;
        self
    }
}

/// A behaviour: a closed-loop strategy that reports events.
///
/// Implementations must be deterministic functions of their parameters and observations
/// (no clocks, no unseeded randomness, no hash-order iteration), so the same seed gives the
/// same run.
pub trait Behaviour: Send + fmt::Debug {
    /// The process name it implements (`GoTo`).
    fn name(&self) -> &'static str;

    /// The capabilities it needs (default: [`behaviour_requirements`] of its name).
    fn requirements(&self) -> &'static [Capability] {
        behaviour_requirements(self.name())
    }

    /// Starts (or restarts) the behaviour. May be called more than once in the object's
    /// life; it does not see the world yet, the first [`Behaviour::step`] does.
    ///
    /// # Errors
    ///
    /// A [`BehaviourError`] for a missing or ill-typed parameter.
    fn start(&mut self, params: &Params) -> Result<(), BehaviourError>;

    /// One tick of `dt` seconds. Non-blocking. After a terminal event the behaviour stays
    /// terminated (further steps report nothing) until it is started again.
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step;

    /// Stops the behaviour (terminated or interrupted). Idempotent.
    fn stop(&mut self);

    /// Why the behaviour cannot go on, asked after each `start` and `step`: a user's
    /// behaviour that raised or overran its step-time budget says so here, and the
    /// executor ends its instance with failure. Built-ins never fault.
    fn fault(&mut self) -> Option<String> {
        None
    }

    /// Whether it reads the exteroceptive sensors (sonar, stereo, bumper, doors,
    /// landmarks). Default `true`. When every running behaviour of a robot says `false`,
    /// the executor skips the robot's sensing for the tick ([`crate::Sim::proprioception`]:
    /// time, odometry, speed and faults only, no sensor noise drawn).
    fn senses(&self) -> bool {
        true
    }
}

/// The error of making or starting a behaviour.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BehaviourError {
    kind: BehaviourErrorKind,
}

#[derive(Clone, Debug, PartialEq, Eq)]
enum BehaviourErrorKind {
    Unknown(String),
    BadParameter {
        behaviour: String,
        parameter: String,
        message: String,
    },
}

impl BehaviourError {
    pub(crate) fn bad_parameter(
        behaviour: &str,
        parameter: &str,
        message: impl Into<String>,
    ) -> BehaviourError {
        BehaviourError {
            kind: BehaviourErrorKind::BadParameter {
                behaviour: behaviour.into(),
                parameter: parameter.into(),
                message: message.into(),
            },
        }
    }
    /// The parameter at fault, if any.
    pub fn parameter(&self) -> Option<&str> {
        match &self.kind {
            BehaviourErrorKind::BadParameter { parameter, .. } => Some(parameter),
            BehaviourErrorKind::Unknown(_) => None,
        }
    }
    /// Whether no built-in behaviour has the name asked for.
    pub fn is_unknown(&self) -> bool {
        matches!(self.kind, BehaviourErrorKind::Unknown(_))
    }
}

impl fmt::Display for BehaviourError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.kind {
            BehaviourErrorKind::Unknown(n) => {
                write!(
                    f,
                    "no built-in behaviour `{n}` (built in: {})",
                    tdlkit_ir::vocabulary::names()
                        .collect::<Vec<_>>()
                        .join(", ")
                )
            }
            BehaviourErrorKind::BadParameter {
                behaviour,
                parameter,
                message,
            } => {
                write!(f, "{behaviour}: parameter `{parameter}`: {message}")
            }
        }
    }
}

impl std::error::Error for BehaviourError {}

/// A fresh built-in behaviour for the process `name`: one of the behaviour vocabulary's
/// (`tdlkit_ir::vocabulary::BEHAVIOURS`; a test checks that this constructs each of them).
///
/// Keep one object per task instance (parse-tree leaf, plus the copy slot for `::` copies)
/// and restart it with `start` when the supervisor restarts the instance: Plan hands out
/// its legs across restarts (each restart with the same goal returns the next leg once the
/// previous one is done, then fails with `not_accessible`, which ends `Plan :: S`).
///
/// # Errors
///
/// A [`BehaviourError`] (`is_unknown()`) for a name that is not built in.
pub fn builtin(name: &str) -> Result<Box<dyn Behaviour>, BehaviourError> {
    let unknown = || BehaviourError {
        kind: BehaviourErrorKind::Unknown(name.to_string()),
    };
    // Only the vocabulary's names: a constructor below that the vocabulary lacks is dead.
    if tdlkit_ir::vocabulary::behaviour(name).is_none() {
        return Err(unknown());
    }
    Ok(match name {
        "Init" => Box::new(Init::default()),
        "Bumper" => Box::new(Bumper::default()),
        "GoTo" => Box::new(GoTo::default()),
        "Detect" => Box::new(Detect::default()),
        "Servo" => Box::new(Servo::default()),
        "Plan" => Box::new(Plan::default()),
        "Localize" => Box::new(Localize::default()),
        "LookFor" => Box::new(LookFor::new()),
        "Locate" => Box::new(LookFor::locate()),
        "Track" => Box::new(Track::default()),
        "Explore" => Box::new(Explore::default()),
        "Follow" => Box::new(Follow::default()),
        "Wait" => Box::new(Wait::default()),
        "Retreat" => Box::new(Retreat::default()),
        "Timeout" => Box::new(Timeout::default()),
        _ => return Err(unknown()),
    })
}

/// Reads a point parameter (a point, a pose, or `[x, y]` as a list of two numbers).
pub(crate) fn point_param(behaviour: &str, name: &str, v: &Value) -> Result<Vec2, BehaviourError> {
    match v {
        Value::List(xs) if xs.len() == 2 => match (xs[0].as_number(), xs[1].as_number()) {
            (Some(x), Some(y)) => Ok(Vec2::new(x, y)),
            _ => Err(BehaviourError::bad_parameter(
                behaviour,
                name,
                format!("expected a point, got {v}"),
            )),
        },
        _ => v.as_point().ok_or_else(|| {
            BehaviourError::bad_parameter(behaviour, name, format!("expected a point, got {v}"))
        }),
    }
}
