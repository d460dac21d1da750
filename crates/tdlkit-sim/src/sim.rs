//! The simulation: a world, its movable obstacles and any number of robots, advanced by
//! [`Sim::step`] and sensed by [`Sim::sense`].
//!
//! Time is simulated seconds. Motion is integrated in substeps no longer than
//! [`SimConfig::max_substep`] metres (and 0.1 rad), each checked against every surface, so a
//! robot cannot tunnel through a wall thinner than its footprint; on contact the robot is
//! placed at the contact point (bisection) and its velocity drops to zero.
//!
//! Every robot carries its true pose and, apart from it, its odometry pose, integrated
//! from wheel increments corrupted by the platform's systematic scale and wheel-base
//! errors and by random slip.
//!
//! # Complexity
//!
//! A step is `O(r · m · (s + c))` for `r` robots, `m` substeps each and `s` segments plus
//! `c` circles in the scene.

use crate::geom::{wrap_angle, Circle, Pose, Vec2};
use crate::platform::Platform;
use crate::rng::{stream, Pcg32};
use crate::sensors::{
    self, DoorSighting, GroundCell, LandmarkSighting, PendingFrame, Scene, SonarReading,
    StereoWorkstation,
};
use crate::world::{GCircle, Geometry, Owner, World};

/// A robot's index in its [`Sim`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct RobotId(pub u32);

impl RobotId {
    /// Largest number of robots in one simulation.
    pub const LIMIT: u32 = 1 << 16;
}

/// A velocity command for a differential-drive base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Command {
    /// Forward speed, m/s.
    pub v: f64,
    /// Turn rate, rad/s (counter-clockwise).
    pub w: f64,
    /// Who wins when several active behaviours command the base.
    pub priority: Priority,
}

impl Command {
    /// Standing still, at normal priority.
    pub const STOP: Command = Command {
        v: 0.0,
        w: 0.0,
        priority: Priority::Normal,
    };

    /// A command at normal priority.
    pub fn new(v: f64, w: f64) -> Command {
        Command {
            v,
            w,
            priority: Priority::Normal,
        }
    }
}

/// Arbitration level of a [`Command`]: the highest wins (see [`arbitrate`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Priority {
    /// Motion behaviours (GoTo, Servo, Explore, Follow, Track, LookFor).
    Normal,
    /// Reflexes (Bumper's stop).
    Reflex,
}

/// Merges the commands of the active behaviours of one robot: the highest priority wins,
/// the first of equal priority wins (pass them in a fixed order, e.g. instance order);
/// none at all means stop.
pub fn arbitrate(cmds: impl IntoIterator<Item = Command>) -> Command {
    let mut best: Option<Command> = None;
    for c in cmds {
        if best.is_none_or(|b| c.priority > b.priority) {
            best = Some(c);
        }
    }
    best.unwrap_or(Command::STOP)
}

/// A fault the simulation can inject (for tests of the failure paths).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Faults {
    /// The drive is dead: commands are ignored; GoTo and Explore report
    /// `platform_failure`, Init `robot_failure`.
    pub drive: bool,
    /// The obstacle sensors are dead: Detect reports `sensor_failure`.
    pub sensors: bool,
}

/// A robot: platform, true state, odometry and counters.
#[derive(Clone, Debug)]
pub struct Robot {
    name: String,
    platform: Platform,
    pose: Pose,
    odom: Pose,
    v: f64,
    w: f64,
    command: Command,
    contact: bool,
    collisions: u32,
    path_length: f64,
    faults: Faults,
    rng_odom: Pcg32,
    rng_sonar: Pcg32,
    rng_stereo: Pcg32,
    rng_door: Pcg32,
    rng_landmark: Pcg32,
    /// `(sin, cos)` of each transducer's angle on the robot.
    sonar_trig: Vec<(f64, f64)>,
    /// The ring as last read, one reading per transducer (with a firing schedule).
    sonar_last: Vec<SonarReading>,
    /// Time the next group fires, and which group it is.
    sonar_next: f64,
    sonar_group: usize,
    /// The range scale of the temperature error this robot drew.
    sonar_scale: f64,
    /// The stereo's frame schedule and the frames not yet delivered.
    stereo: StereoWorkstation,
}

impl Robot {
    /// Its name (the TDL agent name).
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Its platform.
    pub fn platform(&self) -> &Platform {
        &self.platform
    }
    /// True pose (ground truth; behaviours must not read it).
    pub fn true_pose(&self) -> Pose {
        self.pose
    }
    /// Odometry pose (what the robot believes).
    pub fn odometry(&self) -> Pose {
        self.odom
    }
    /// Distance between the true and the odometry position, metres.
    pub fn odometry_error(&self) -> f64 {
        self.pose.position().dist(self.odom.position())
    }
    /// Actual forward speed, m/s.
    pub fn speed(&self) -> f64 {
        self.v
    }
    /// Actual turn rate, rad/s.
    pub fn turn_rate(&self) -> f64 {
        self.w
    }
    /// The last command given.
    pub fn command(&self) -> Command {
        self.command
    }
    /// Whether the footprint touches a surface.
    pub fn in_contact(&self) -> bool {
        self.contact
    }
    /// Number of times the robot came into contact.
    pub fn collisions(&self) -> u32 {
        self.collisions
    }
    /// True distance travelled, metres.
    pub fn path_length(&self) -> f64 {
        self.path_length
    }
    /// Injected faults.
    pub fn faults(&self) -> Faults {
        self.faults
    }
}

/// What a robot's sensors give in one tick, in the robot frame, plus its odometry. This
/// is the only view of the world a behaviour gets.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SensorFrame {
    /// Simulated time, seconds.
    pub time: f64,
    /// Odometry pose.
    pub odom: Pose,
    /// Measured forward speed, m/s.
    pub speed: f64,
    /// Measured turn rate, rad/s.
    pub turn_rate: f64,
    /// One reading per transducer (empty without sonar).
    pub sonar: Vec<SonarReading>,
    /// Stereo obstacle cells of the frame that arrived now (empty without stereo, and
    /// between frames).
    pub stereo: Vec<GroundCell>,
    /// Whether a stereo frame arrived now (`stereo` is its cells, possibly none); false
    /// between frames of a detector with a `period`, and without stereo.
    pub stereo_fresh: bool,
    /// The bumper switch.
    pub bumper: bool,
    /// Door detector sightings (empty without a door detector).
    pub doors: Vec<DoorSighting>,
    /// Landmark sightings (empty without a camera).
    pub landmarks: Vec<LandmarkSighting>,
    /// The drive reports a fault.
    pub drive_fault: bool,
    /// The obstacle sensors report a fault.
    pub sensor_fault: bool,
}

/// Another robot's state as communicated to this one (for Follow).
#[derive(Clone, Debug, PartialEq)]
pub struct AgentState {
    /// Agent name.
    pub name: String,
    /// Its odometry pose as it reports it.
    pub pose: Pose,
    /// Its forward speed, m/s.
    pub speed: f64,
}

/// Settings of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct SimConfig {
    /// Seed of every random stream.
    pub seed: u64,
    /// Longest motion substep, metres.
    pub max_substep: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            seed: 0,
            max_substep: 0.05,
        }
    }
}

#[derive(Clone, Debug)]
struct Mover {
    index: usize,
    pose: Pose,
    leg: usize,
}

/// A running simulation.
#[derive(Clone, Debug)]
pub struct Sim {
    world: World,
    config: SimConfig,
    time: f64,
    robots: Vec<Robot>,
    movers: Vec<Mover>,
    /// Movable obstacles at their current poses, then the robots' footprints.
    dynamic: Geometry,
}

impl Sim {
    /// A simulation of `world` with every random stream derived from `seed`.
    pub fn new(world: World, seed: u64) -> Sim {
        Sim::with_config(
            world,
            SimConfig {
                seed,
                ..SimConfig::default()
            },
        )
    }

    /// A simulation with explicit settings.
    pub fn with_config(world: World, config: SimConfig) -> Sim {
        let movers = world
            .obstacles()
            .iter()
            .enumerate()
            .filter(|(_, o)| o.movable)
            .map(|(index, o)| Mover {
                index,
                pose: o.pose,
                leg: 0,
            })
            .collect();
        let mut s = Sim {
            world,
            config,
            time: 0.0,
            robots: Vec::new(),
            movers,
            dynamic: Geometry::default(),
        };
        s.rebuild_dynamic();
        s
    }

    /// Adds a robot called `name` (its agent name) at `start`; its odometry starts there
    /// too.
    ///
    /// # Panics
    ///
    /// When [`RobotId::LIMIT`] robots already exist.
    pub fn add_robot(&mut self, name: &str, platform: Platform, start: Pose) -> RobotId {
        let i = self.robots.len() as u64;
        assert!(i < u64::from(RobotId::LIMIT), "too many robots");
        let seed = self.config.seed;
        let r = |base: u64| Pcg32::new(seed, base + stream::ROBOT_STRIDE * i);
        let trig = platform.sonar.as_ref().map_or(Vec::new(), |s| {
            s.transducers
                .iter()
                .map(|t| t.pose.theta.sin_cos())
                .collect()
        });
        // The speed of sound, c = 331.3 + 0.606·T m/s: a conversion that assumes 20 °C
        // when the air is 20 + ΔT °C scales every range by c(20 + ΔT) / c(20). Drawn from
        // a stream of its own, so a profile without it leaves every other number alone.
        let sonar_scale = platform.sonar.as_ref().map_or(1.0, |s| {
            if s.temperature_error > 0.0 {
                let dt = (r(stream::SONAR_SCALE).uniform() * 2.0 - 1.0) * s.temperature_error;
                1.0 + 0.606 * dt / (331.3 + 0.606 * 20.0)
            } else {
                1.0
            }
        });
        self.robots.push(Robot {
            name: name.to_string(),
            platform,
            pose: start,
            odom: start,
            v: 0.0,
            w: 0.0,
            command: Command::STOP,
            contact: false,
            collisions: 0,
            path_length: 0.0,
            faults: Faults::default(),
            rng_odom: r(stream::ODOMETRY),
            rng_sonar: r(stream::SONAR),
            rng_stereo: r(stream::STEREO),
            rng_door: r(stream::DOOR),
            rng_landmark: r(stream::LANDMARK),
            sonar_trig: trig,
            sonar_last: Vec::new(),
            sonar_next: f64::NEG_INFINITY,
            sonar_group: 0,
            sonar_scale,
            stereo: StereoWorkstation::new(),
        });
        self.rebuild_dynamic();
        let id = RobotId(i as u32);
        self.update_contact(id);
        id
    }

    /// The world.
    pub fn world(&self) -> &World {
        &self.world
    }
    /// Simulated time, seconds.
    pub fn time(&self) -> f64 {
        self.time
    }
    /// The robot `id`.
    ///
    /// # Panics
    ///
    /// When `id` is not a robot of this simulation.
    pub fn robot(&self, id: RobotId) -> &Robot {
        &self.robots[id.0 as usize]
    }
    /// All robots, by id.
    pub fn robots(&self) -> &[Robot] {
        &self.robots
    }
    /// The robot called `name`.
    pub fn robot_id(&self, name: &str) -> Option<RobotId> {
        self.robots
            .iter()
            .position(|r| r.name == name)
            .map(|i| RobotId(i as u32))
    }

    /// Current poses of the movable obstacles: (index in `World::obstacles`, pose).
    pub fn movable_obstacles(&self) -> Vec<(usize, Pose)> {
        self.movers.iter().map(|m| (m.index, m.pose)).collect()
    }

    /// Sets the velocity command of robot `id` (held until the next call).
    pub fn set_command(&mut self, id: RobotId, cmd: Command) {
        self.robots[id.0 as usize].command = cmd;
    }

    /// Resets the odometry of `id` to `pose` (what Localize's success does).
    pub fn reset_odometry(&mut self, id: RobotId, pose: Pose) {
        self.robots[id.0 as usize].odom = pose;
    }

    /// Injects (or clears) faults on robot `id`.
    pub fn set_faults(&mut self, id: RobotId, faults: Faults) {
        self.robots[id.0 as usize].faults = faults;
    }

    /// Moves the movable obstacle `index` (in `World::obstacles`) to `pose`.
    ///
    /// # Errors
    ///
    /// A message when `index` is not a movable obstacle.
    pub fn set_obstacle_pose(&mut self, index: usize, pose: Pose) -> Result<(), String> {
        let m = self
            .movers
            .iter_mut()
            .find(|m| m.index == index)
            .ok_or_else(|| format!("obstacle {index} is not movable"))?;
        m.pose = pose;
        self.rebuild_dynamic();
        Ok(())
    }

    /// What each robot tells the others (name, odometry pose, speed), for Follow.
    pub fn agents(&self) -> Vec<AgentState> {
        self.robots
            .iter()
            .map(|r| AgentState {
                name: r.name.clone(),
                pose: r.odom,
                speed: r.v,
            })
            .collect()
    }

    fn rebuild_dynamic(&mut self) {
        self.dynamic.segs.clear();
        self.dynamic.circles.clear();
        self.dynamic.polys.clear();
        self.dynamic.legs.clear();
        self.dynamic.tables.clear();
        for m in &self.movers {
            let mut o = self.world.obstacles()[m.index].clone();
            o.pose = m.pose;
            self.dynamic.push_obstacle(m.index, &o);
        }
        for (i, r) in self.robots.iter().enumerate() {
            // Robots are seen by the others' sensors; their owner tag is outside the world's
            // obstacle indices.
            let owner = robot_owner(i);
            self.dynamic.circles.push(GCircle {
                c: Circle {
                    c: r.pose.position(),
                    r: r.platform.drive.radius,
                },
                owner,
            });
        }
    }

    /// Scene as seen by robot `skip` (its own footprint excluded).
    fn clearance_for(&self, i: usize, p: Vec2) -> f64 {
        let own = robot_owner(i);
        let mut best = self.world.fixed.clearance(p);
        for s in &self.dynamic.segs {
            best = best.min(s.distance(p));
        }
        for c in &self.dynamic.circles {
            if c.owner != own {
                best = best.min(c.c.c.dist(p) - c.c.r);
            }
        }
        best
    }

    fn update_contact(&mut self, id: RobotId) {
        let i = id.0 as usize;
        let r = self.robots[i].platform.drive.radius;
        let c = self.clearance_for(i, self.robots[i].pose.position());
        self.robots[i].contact = c <= r + CONTACT_EPS;
    }

    /// Advances the simulation by `dt` seconds: movable obstacles follow their paths, each
    /// robot tracks its command within its acceleration limits, stopping on contact.
    pub fn step(&mut self, dt: f64) {
        if dt.is_nan() || dt <= 0.0 {
            return;
        }
        self.time += dt;
        if !self.movers.is_empty() {
            self.move_obstacles(dt);
        }
        for i in 0..self.robots.len() {
            self.step_robot(i, dt);
        }
        self.rebuild_dynamic();
    }

    fn move_obstacles(&mut self, dt: f64) {
        for m in &mut self.movers {
            let o = &self.world.obstacles()[m.index];
            if o.path.is_empty() {
                continue;
            }
            let mut left = o.speed * dt;
            let mut guard = 0;
            while left > 1e-12 && guard < 64 {
                guard += 1;
                let target = o.path[m.leg % o.path.len()];
                let to = target - m.pose.position();
                let d = to.norm();
                if d <= left {
                    m.pose.x = target.x;
                    m.pose.y = target.y;
                    left -= d;
                    m.leg = (m.leg + 1) % o.path.len();
                } else {
                    let p = m.pose.position() + to * (left / d);
                    m.pose.x = p.x;
                    m.pose.y = p.y;
                    left = 0.0;
                }
            }
        }
    }

    fn step_robot(&mut self, i: usize, dt: f64) {
        let (drive, cmd, faults) = {
            let r = &self.robots[i];
            (r.platform.drive.clone(), r.command, r.faults)
        };
        let (tv, tw) = if faults.drive {
            (0.0, 0.0)
        } else {
            (
                cmd.v.clamp(-drive.max_speed / 2.0, drive.max_speed),
                cmd.w.clamp(-drive.max_turn_rate, drive.max_turn_rate),
            )
        };
        {
            let r = &mut self.robots[i];
            r.v += (tv - r.v).clamp(-drive.max_accel * dt, drive.max_accel * dt);
            r.w += (tw - r.w).clamp(-drive.max_turn_accel * dt, drive.max_turn_accel * dt);
        }
        let (v, w) = (self.robots[i].v, self.robots[i].w);
        if v == 0.0 && w == 0.0 {
            self.update_contact(RobotId(i as u32));
            return;
        }
        let n = ((v.abs() * dt / self.config.max_substep)
            .max(w.abs() * dt / 0.1)
            .ceil() as usize)
            .clamp(1, 10_000);
        let h = dt / n as f64;
        let radius = drive.radius;
        let mut was_contact = self.robots[i].contact;
        // Clearance at the current pose, carried from one substep to the next.
        let mut c0 = self.clearance_for(i, self.robots[i].pose.position());
        let mut blocked_any = false;
        for _ in 0..n {
            let start = self.robots[i].pose;
            let full = integrate(&start, v, w, h);
            let c1 = self.clearance_for(i, full.position());
            let mut frac = 1.0;
            let mut blocked = false;
            if c1 < radius && c1 < c0 {
                blocked = true;
                // Largest fraction of the substep that keeps the footprint clear.
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..12 {
                    let mid = 0.5 * (lo + hi);
                    let p = integrate(&start, v, w, h * mid);
                    if self.clearance_for(i, p.position()) >= radius {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                frac = lo;
            }
            let end = if blocked {
                integrate(&start, v, w, h * frac)
            } else {
                full
            };
            let r = &mut self.robots[i];
            r.path_length += end.position().dist(start.position());
            // Wheel increments of the true motion, then the odometry's reading of them.
            let ds = v * h * frac;
            let dth = w * h * frac;
            let b = drive.wheel_base;
            let sr = ds + dth * b / 2.0;
            let sl = ds - dth * b / 2.0;
            let od = &r.platform.odometry;
            let mr =
                sr * (1.0 + od.right_scale_error) + r.rng_odom.gauss(od.slip * sr.abs().sqrt());
            let ml = sl * (1.0 + od.left_scale_error) + r.rng_odom.gauss(od.slip * sl.abs().sqrt());
            let b_est = b * (1.0 + od.wheel_base_error);
            let ods = (mr + ml) / 2.0;
            let odth = (mr - ml) / b_est;
            let mid = r.odom.theta + odth / 2.0;
            r.odom.x += ods * mid.cos();
            r.odom.y += ods * mid.sin();
            r.odom.theta = wrap_angle(r.odom.theta + odth);
            r.pose = end;
            c0 = c1;
            if blocked {
                blocked_any = true;
                r.v = 0.0;
                r.w = 0.0;
                r.contact = true;
                if !was_contact {
                    r.collisions += 1;
                }
                was_contact = true;
                break;
            }
        }
        if !blocked_any {
            let c = c0;
            let r = &mut self.robots[i];
            let touching = c <= radius + CONTACT_EPS;
            if touching && !was_contact {
                r.collisions += 1;
            }
            r.contact = touching;
        }
    }

    /// The scene as robot `i` senses it: everything but its own footprint.
    fn scene_for(&self, i: usize) -> Scene<'_> {
        Scene {
            layers: [&self.world.fixed, &self.dynamic],
            skip: Some(robot_owner(i)),
        }
    }

    /// Fills `out` with robot `id`'s sonar readings (empty without sonar): the whole ring
    /// afresh for an idealised ring, or, with a firing schedule, every group whose slot
    /// has come since the last call fired and the rest as last read (`fresh = false`).
    /// Allocation-free once `out` has grown; this is what the sonar benchmark measures.
    pub fn sonar_into(&mut self, id: RobotId, out: &mut Vec<SonarReading>) {
        self.read_sonar(id, out, true);
    }

    /// The sonar as a recorder sees it, without disturbing what the robot will read: the
    /// last ring of a fired schedule, or an idealised ring read with a copy of the sonar's
    /// random stream (its draws are thrown away).
    pub fn sonar_view(&mut self, id: RobotId, out: &mut Vec<SonarReading>) {
        self.read_sonar(id, out, false);
    }

    fn read_sonar(&mut self, id: RobotId, out: &mut Vec<SonarReading>, fire: bool) {
        let i = id.0 as usize;
        let time = self.time;
        let mut rng = self.robots[i].rng_sonar.clone();
        let mut last = std::mem::take(&mut self.robots[i].sonar_last);
        let (mut next, mut group) = (self.robots[i].sonar_next, self.robots[i].sonar_group);
        let r = &self.robots[i];
        match &r.platform.sonar {
            Some(cfg) => match &cfg.firing {
                None => sensors::sonar_scan(
                    &self.scene_for(i),
                    &r.pose,
                    cfg,
                    &r.sonar_trig,
                    &mut rng,
                    time,
                    out,
                ),
                Some(firing) if fire => {
                    let scan = sensors::RingScan {
                        scene: &self.scene_for(i),
                        pose: &r.pose,
                        cfg,
                        firing,
                        trig: &r.sonar_trig,
                        scale: r.sonar_scale,
                    };
                    (next, group) = scan.fire_due(&mut last, next, group, time, &mut rng);
                    out.clear();
                    out.extend_from_slice(&last);
                }
                Some(_) => {
                    out.clear();
                    out.extend_from_slice(&last);
                    for s in out.iter_mut() {
                        s.fresh = false;
                    }
                }
            },
            None => out.clear(),
        }
        if r.faults.sensors {
            for s in out.iter_mut() {
                s.echo = false;
            }
        }
        let r = &mut self.robots[i];
        r.sonar_last = last;
        (r.sonar_next, r.sonar_group) = (next, group);
        if fire {
            r.rng_sonar = rng;
        }
    }

    /// What robot `id` knows without its exteroceptive sensors: time, odometry, measured
    /// speed and turn rate, faults; no sonar, stereo, bumper, doors or landmarks. Draws no
    /// noise (the sensor random streams are untouched).
    pub fn proprioception(&self, id: RobotId) -> SensorFrame {
        let r = &self.robots[id.0 as usize];
        SensorFrame {
            time: self.time,
            odom: r.odom,
            speed: r.v,
            turn_rate: r.w,
            sonar: Vec::new(),
            stereo: Vec::new(),
            stereo_fresh: false,
            bumper: false,
            doors: Vec::new(),
            landmarks: Vec::new(),
            drive_fault: r.faults.drive,
            sensor_fault: r.faults.sensors,
        }
    }

    /// Everything robot `id` senses now (sonar, stereo, bumper, doors, landmarks) and its
    /// odometry.
    pub fn sense(&mut self, id: RobotId) -> SensorFrame {
        let i = id.0 as usize;
        let mut sonar = Vec::new();
        self.sonar_into(id, &mut sonar);
        let (mut rs, mut rd, mut rl) = (
            self.robots[i].rng_stereo.clone(),
            self.robots[i].rng_door.clone(),
            self.robots[i].rng_landmark.clone(),
        );
        let r = &self.robots[i];
        let pose = r.pose;
        let scene = self.scene_for(i);
        let faulty = r.faults.sensors;
        // A frame when the workstation is ready for one (always without a period).
        let grabbed = match &r.platform.stereo {
            Some(cfg) if !faulty => r.stereo.due(self.time, cfg).map(|next| {
                let frame = PendingFrame {
                    due: self.time + cfg.latency,
                    odom: r.odom,
                    cells: sensors::stereo_frame(&scene, &pose, cfg, &mut rs),
                };
                (next, frame)
            }),
            _ => None,
        };
        let doors = match &r.platform.door_detector {
            Some(cfg) => sensors::door_frame(&scene, &self.world, &pose, cfg, &mut rd),
            None => Vec::new(),
        };
        let landmarks = match &r.platform.camera {
            Some(cfg) => sensors::landmark_frame(&scene, &self.world, &pose, cfg, &mut rl),
            None => Vec::new(),
        };
        let time = self.time;
        let r = &mut self.robots[i];
        r.rng_stereo = rs;
        r.rng_door = rd;
        r.rng_landmark = rl;
        if let Some((next, frame)) = grabbed {
            r.stereo.grab(next, frame);
        }
        let stereo = if faulty {
            // A failed sensor's frames in the workstation are lost with it.
            r.stereo.clear();
            None
        } else {
            let compensate = r.platform.stereo.as_ref().is_some_and(|s| s.compensate);
            r.stereo.deliver(time, compensate.then_some(&r.odom))
        };
        let stereo_fresh = stereo.is_some();
        let stereo = stereo.unwrap_or_default();
        SensorFrame {
            time,
            odom: r.odom,
            speed: r.v,
            turn_rate: r.w,
            sonar,
            stereo,
            stereo_fresh,
            bumper: r.platform.bumper && r.contact,
            doors,
            landmarks,
            drive_fault: r.faults.drive,
            sensor_fault: faulty,
        }
    }

    /// Whether a disc of `radius` at `p` would be clear of every surface (for placing
    /// robots and goals).
    pub fn is_free(&self, p: Vec2, radius: f64) -> bool {
        Scene {
            layers: [&self.world.fixed, &self.dynamic],
            skip: None,
        }
        .clearance(p)
            >= radius
    }
}

const CONTACT_EPS: f64 = 0.005;

/// Exact unicycle integration over `h` seconds.
fn integrate(p: &Pose, v: f64, w: f64, h: f64) -> Pose {
    let th = p.theta;
    if w.abs() < 1e-9 {
        Pose::new(p.x + v * h * th.cos(), p.y + v * h * th.sin(), th)
    } else {
        let th2 = th + w * h;
        Pose::new(
            p.x + v / w * (th2.sin() - th.sin()),
            p.y - v / w * (th2.cos() - th.cos()),
            wrap_angle(th2),
        )
    }
}

/// The owner tag of robot `i`'s footprint in the dynamic layer (outside the world's
/// obstacle indices).
fn robot_owner(i: usize) -> Owner {
    Owner::Obstacle(u32::MAX - i as u32)
}
