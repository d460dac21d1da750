//! A minimal stand-in for the executor: steps behaviours against a `Sim`, applies their
//! commands, obstacle cells and odometry resets, and records their events.
#![allow(dead_code)] // each test file uses a different part

use tdlkit_sim::{
    arbitrate, builtin, platform, Behaviour, KnownMap, Observation, ObstacleMemory, Params, Pose,
    RobotId, Sim, Step, World,
};

pub fn world(name: &str) -> World {
    let path = format!("{}/tests/worlds/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    World::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

pub fn paper_world(name: &str) -> World {
    let path = format!(
        "{}/../../python/tdlkit/data/worlds/{name}.toml",
        env!("CARGO_MANIFEST_DIR")
    );
    World::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

pub struct Rig {
    pub sim: Sim,
    pub id: RobotId,
    pub map: KnownMap,
    pub memory: ObstacleMemory,
    pub events: Vec<(f64, &'static str, &'static str)>,
    pub last: Vec<Step>,
}

impl Rig {
    pub fn new(world: World, platform_name: &str, seed: u64) -> Rig {
        let start = world.default_start();
        Rig::at(world, platform_name, seed, start)
    }

    pub fn at(world: World, platform_name: &str, seed: u64, start: Pose) -> Rig {
        let map = world.known_map();
        let mut sim = Sim::new(world, seed);
        let id = sim.add_robot("A", platform(platform_name).unwrap(), start);
        Rig {
            sim,
            id,
            map,
            memory: ObstacleMemory::new(0.2),
            events: Vec::new(),
            last: Vec::new(),
        }
    }

    /// One tick of `dt`: sense, step every behaviour, apply, advance.
    pub fn tick(&mut self, bs: &mut [Box<dyn Behaviour>], dt: f64) -> Vec<Step> {
        let frame = self.sim.sense(self.id);
        let agents = self.sim.agents();
        let platform = self.sim.robot(self.id).platform().clone();
        let mut steps = Vec::new();
        {
            let obs = Observation {
                frame: &frame,
                platform: &platform,
                map: &self.map,
                obstacles: &self.memory,
                agents: &agents,
            };
            for b in bs.iter_mut() {
                steps.push(b.step(&obs, dt));
            }
        }
        for (b, s) in bs.iter().zip(&steps) {
            for e in &s.events {
                self.events.push((frame.time, b.name(), e));
            }
            if s.events.contains(&"obst") {
                self.memory.insert(&s.obstacles, frame.time);
            }
            if let Some(p) = s.odometry_reset {
                self.sim.reset_odometry(self.id, p);
            }
        }
        let cmd = arbitrate(steps.iter().filter_map(|s| s.command));
        self.sim.set_command(self.id, cmd);
        self.sim.step(dt);
        steps
    }

    /// Runs until the first behaviour reports an event other than `obst`, or `max_time`.
    /// Returns that step.
    pub fn run_until_terminal(
        &mut self,
        bs: &mut [Box<dyn Behaviour>],
        max_time: f64,
    ) -> Option<(usize, Step)> {
        let dt = 0.1;
        let end = self.sim.time() + max_time;
        while self.sim.time() < end {
            let steps = self.tick(bs, dt);
            for (i, s) in steps.into_iter().enumerate() {
                if s.events.iter().any(|e| *e != "obst") {
                    return Some((i, s));
                }
            }
        }
        None
    }
}

pub fn started(name: &str, params: Params) -> Box<dyn Behaviour> {
    let mut b = builtin(name).unwrap();
    b.start(&params).unwrap();
    b
}
