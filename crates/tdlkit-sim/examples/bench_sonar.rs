//! Simulator steps per second with a 24-sonar cone ring (the Robuter's array).
//!
//! One step = advance the world by 0.1 s (motion with substeps and contact checks) and
//! read the sonar: all 24 cones of the idealised ring, or, with a hardware profile whose
//! ring is fired one transducer per 29 ms (`hw1996`), the three or four whose slot came.
//! Run with `cargo run --release -p tdlkit-sim --example bench_sonar [-- STEPS [PROFILE]]`.

use std::time::Instant;
use tdlkit_sim::{platform, Command, Pose, Profile, Sim, World};

fn main() {
    let steps: usize = std::env::args()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000);
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../python/tdlkit/data/worlds/aalborg-d1.toml"
    );
    let world = World::load(path).unwrap_or_else(|e| panic!("{e}"));
    let segments = world.segments().len();
    let mut sim = Sim::new(world, 1);
    let mut p = platform("robuter").expect("built in");
    let profile = std::env::args().nth(2);
    if let Some(path) = &profile {
        p = Profile::load(path)
            .unwrap_or_else(|e| panic!("{e}"))
            .apply(p);
    }
    let n_sonar = p.sonar.as_ref().map_or(0, |s| s.transducers.len());
    let id = sim.add_robot("A", p, Pose::new(1.0, 1.0, 0.7));
    let mut readings = Vec::with_capacity(n_sonar);
    let mut checksum = 0.0;
    let t0 = Instant::now();
    for k in 0..steps {
        // Wander in circles inside D1-105, turning away from whatever is close.
        let near = readings
            .first()
            .map_or(5.0, |r: &tdlkit_sim::SonarReading| r.range);
        let w = if near < 1.0 {
            0.8
        } else {
            0.2 * ((k as f64) * 1e-3).sin()
        };
        sim.set_command(id, Command::new(0.3, w));
        sim.step(0.1);
        sim.sonar_into(id, &mut readings);
        checksum += readings[k % n_sonar].range;
    }
    let dt = t0.elapsed().as_secs_f64();
    let name = profile.as_deref().map_or("none".into(), |p| {
        std::path::Path::new(p)
            .file_stem()
            .map_or(p.to_string(), |s| s.to_string_lossy().into_owned())
    });
    println!(
        "{steps} steps, {n_sonar} sonar cones, {segments} segments, profile {name}: {:.0} steps/s ({:.2} µs/step), {:.1} sonar readings/µs, checksum {checksum:.3}",
        steps as f64 / dt,
        dt / steps as f64 * 1e6,
        (steps * n_sonar) as f64 / dt / 1e6
    );
}
