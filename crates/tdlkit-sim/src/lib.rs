//! # tdlkit-sim: simulated worlds, robots, sensors and the paper's behaviours
//!
//! The lowest stage a TDL task reaches: `source → AST → automaton → executor → world`. This
//! crate is the world. It knows nothing of the language or the automata; an executor drives
//! the [`Behaviour`] trait with [`Observation`]s taken from a [`Sim`] and applies the
//! [`Step`]s it gets back.
//!
//! * [`World`]: walls, rooms, doors and door-like look-alikes, obstacles, landmarks, start
//!   poses and goals; loaded from TOML ([`World::load`]) with errors that name the file,
//!   line and field.
//! * [`Sim`]: differential-drive robots with acceleration limits, contact that stops
//!   motion, odometry drifting apart from the true pose; [`Sim::sense`] gives a
//!   [`SensorFrame`] (sonar, stereo cells, bumper, doors, landmarks).
//! * [`platform`]: the TRC Labmate and the RoboSoft Robuter 20 of the paper, with their
//!   [`Capability`] sets; [`behaviour_requirements`] says what each behaviour needs.
//! * [`behaviour`]: Init, Bumper, GoTo, Detect, Servo, Plan, Localize, LookFor, Locate,
//!   Track, Explore, Follow, Wait and Timeout, made by [`builtin`].
//!
//! Units are metres, radians and seconds; frames follow REP-103 (`x` forward, `y` left,
//! angles counter-clockwise). Everything random comes from one seed: the same seed and the
//! same calls give the same numbers, bit for bit.
#![deny(missing_docs)]

pub mod behaviour;
mod geom;
mod memory;
mod plan;
mod platform;
mod profile;
mod rng;
mod sensors;
mod sim;
mod world;

pub use behaviour::{
    builtin, Behaviour, BehaviourError, FreeCone, Observation, Params, Step, Value,
};
pub use geom::{
    point_in_polygon, ray_circle, ray_segment, wrap_angle, Aabb, Circle, Pose, Segment, Vec2,
};
pub use memory::ObstacleMemory;
pub use plan::{plan_path, Leg, PlanConfig, PlanError};
pub use platform::{
    behaviour_requirements, platform, sonar_ring, CameraConfig, Capability, DoorDetectorConfig,
    DriveConfig, OdometryConfig, Platform, SonarConfig, SonarFiring, StereoConfig, Transducer,
    UnknownPlatform, PLATFORM_NAMES,
};
pub use profile::{Profile, ProfileError};
pub use rng::Pcg32;
pub use sensors::{DoorSighting, GroundCell, LandmarkSighting, SonarReading};
pub use sim::{
    arbitrate, AgentState, Command, Faults, Priority, Robot, RobotId, SensorFrame, Sim, SimConfig,
};
/// Failure-cause codes: the vocabulary's (`tdlkit_ir::vocabulary`).
pub use tdlkit_ir::vocabulary::Cause;
pub use world::{
    Door, DoorKind, KnownDoor, KnownMap, Landmark, NamedPoint, NamedPose, Obstacle, Owner, Room,
    Shape, Wall, World, WorldBuilder, WorldError, TABLE_LEG_RADIUS,
};
