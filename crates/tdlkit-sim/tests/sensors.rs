//! Sensors, odometry and motion: determinism, geometry, drift, contact.

mod common;

use common::world;
use std::f64::consts::FRAC_PI_2;
use tdlkit_sim::{platform, Command, Pose, Sim, WorldBuilder};

fn run_frames(seed: u64) -> String {
    let w = common::paper_world("grasp-lab");
    let mut sim = Sim::new(w, seed);
    let a = sim.add_robot(
        "A",
        platform("labmate").unwrap(),
        Pose::new(0.0, -5.5, FRAC_PI_2),
    );
    let b = sim.add_robot(
        "B",
        platform("robuter").unwrap(),
        Pose::new(-2.0, -5.0, FRAC_PI_2),
    );
    let mut out = String::new();
    for k in 0..60 {
        sim.set_command(a, Command::new(0.4, 0.1 * (k as f64 * 0.3).sin()));
        sim.set_command(b, Command::new(0.3, -0.05));
        sim.step(0.1);
        out.push_str(&format!(
            "{:?}\n{:?}\n{:?}\n",
            sim.sense(a),
            sim.sense(b),
            sim.robot(a).true_pose()
        ));
    }
    out
}

#[test]
fn same_seed_gives_the_same_readings_bit_for_bit() {
    let x = run_frames(42);
    assert_eq!(x, run_frames(42));
    assert_ne!(x, run_frames(43));
}

#[test]
fn front_sonar_reads_the_distance_to_a_wall() {
    let w = WorldBuilder::new("wall")
        .wall_points("w", &[(3.0, -5.0), (3.0, 5.0)])
        .build()
        .unwrap();
    let mut sim = Sim::new(w, 1);
    let id = sim.add_robot("A", platform("robuter").unwrap(), Pose::new(0.0, 0.0, 0.0));
    let f = sim.sense(id);
    // Transducer 0 faces forward at 0.36 m from the centre.
    assert!(f.sonar[0].echo);
    assert!(
        (f.sonar[0].range - (3.0 - 0.36)).abs() < 0.1,
        "{:?}",
        f.sonar[0]
    );
    // The one facing backwards sees nothing.
    assert!(!f.sonar[12].echo);
}

#[test]
fn a_steep_wall_reflects_the_sonar_away() {
    // A wall at 60° to the beam: the cone's nearest point is still 47.5° off normal.
    let w = WorldBuilder::new("steep")
        .wall_points("w", &[(1.0 - 3.464, -2.0), (1.0 + 3.464, 2.0)])
        .build()
        .unwrap();
    let mut misses = 0;
    for seed in 0..20 {
        let mut sim = Sim::new(w.clone(), seed);
        let mut p = platform("robuter").unwrap();
        p.sonar.as_mut().unwrap().dropout = 0.0;
        let id = sim.add_robot("A", p, Pose::new(0.0, 0.0, 0.0));
        let f = sim.sense(id);
        if !f.sonar[0].echo {
            misses += 1;
        }
    }
    assert!(misses >= 14, "{misses} of 20");
}

#[test]
fn stereo_sees_only_a_narrow_cone_ahead() {
    let mut sim = Sim::new(world("box_ahead"), 5);
    let id = sim.add_robot(
        "A",
        platform("labmate").unwrap(),
        Pose::new(0.0, -3.0, FRAC_PI_2),
    );
    let f = sim.sense(id);
    assert!(!f.stereo.is_empty());
    assert!(f
        .stereo
        .iter()
        .all(|c| c.local.y.atan2(c.local.x).abs() <= 15f64.to_radians() + 1e-9));
    let mut sim = Sim::new(world("box_ahead"), 5);
    let id = sim.add_robot("A", platform("labmate").unwrap(), Pose::new(0.0, -3.0, 0.0));
    assert!(
        sim.sense(id).stereo.len() <= 1,
        "facing open floor, at most floor texture"
    );
}

#[test]
fn odometry_drift_grows_with_distance() {
    let w = WorldBuilder::new("open")
        .wall_points("far", &[(-60.0, -60.0), (60.0, -60.0)])
        .build()
        .unwrap();
    let mut errs = Vec::new();
    for metres in [2.0, 8.0, 24.0] {
        let mut total = 0.0;
        for seed in 0..5 {
            let mut sim = Sim::new(w.clone(), seed);
            let id = sim.add_robot("A", platform("labmate").unwrap(), Pose::new(0.0, 0.0, 0.0));
            sim.set_command(id, Command::new(0.5, 0.05));
            while sim.robot(id).path_length() < metres {
                sim.step(0.1);
            }
            total += sim.robot(id).odometry_error();
        }
        errs.push(total / 5.0);
    }
    assert!(errs[0] < errs[1] && errs[1] < errs[2], "{errs:?}");
    assert!(errs[0] > 0.0);
}

#[test]
fn contact_stops_motion_without_tunnelling() {
    let w = WorldBuilder::new("thin")
        .wall_points("w", &[(1.0, -5.0), (1.0, 5.0)])
        .build()
        .unwrap();
    let mut sim = Sim::new(w, 1);
    let id = sim.add_robot("A", platform("labmate").unwrap(), Pose::new(0.0, 0.0, 0.0));
    sim.set_command(id, Command::new(10.0, 0.0));
    for _ in 0..10 {
        sim.step(2.0); // huge ticks
    }
    let r = sim.robot(id);
    assert!(
        r.true_pose().x <= 1.0 - 0.4 + 1e-9 && r.true_pose().x > 0.55,
        "{:?}",
        r.true_pose()
    );
    assert!(r.in_contact());
    assert_eq!(r.collisions(), 1);
    // It may back off the wall.
    sim.set_command(id, Command::new(-0.2, 0.0));
    sim.step(1.0);
    assert!(!sim.robot(id).in_contact());
}

#[test]
fn acceleration_and_speed_are_limited() {
    let w = WorldBuilder::new("open")
        .wall_points("far", &[(-60.0, -60.0), (60.0, -60.0)])
        .build()
        .unwrap();
    let mut sim = Sim::new(w, 1);
    let id = sim.add_robot("A", platform("labmate").unwrap(), Pose::new(0.0, 0.0, 0.0));
    sim.set_command(id, Command::new(5.0, 0.0));
    sim.step(0.1);
    assert!(
        (sim.robot(id).speed() - 0.05).abs() < 1e-12,
        "0.5 m/s² for 0.1 s"
    );
    for _ in 0..50 {
        sim.step(0.1);
    }
    assert_eq!(sim.robot(id).speed(), 0.5);
}

#[test]
fn door_detector_mistakes_a_look_alike_for_a_door_sometimes() {
    let mut sim = Sim::new(world("lookalike"), 9);
    let id = sim.add_robot(
        "A",
        platform("robuter").unwrap(),
        Pose::new(0.0, -2.5, FRAC_PI_2),
    );
    let n = (0..400).filter(|_| !sim.sense(id).doors.is_empty()).count();
    // False-positive rate 0.15 per frame on a look-alike of resemblance 1.
    assert!((30..=95).contains(&n), "{n} of 400");
    let mut sim = Sim::new(world("offset_door"), 9);
    let id = sim.add_robot(
        "A",
        platform("robuter").unwrap(),
        Pose::new(0.8, -2.5, FRAC_PI_2),
    );
    let n = (0..100).filter(|_| !sim.sense(id).doors.is_empty()).count();
    assert!(n >= 80, "{n} of 100");
    // The Labmate has no door detector at all.
    let mut sim = Sim::new(world("offset_door"), 9);
    let id = sim.add_robot(
        "A",
        platform("labmate").unwrap(),
        Pose::new(0.8, -2.5, FRAC_PI_2),
    );
    assert!(sim.sense(id).doors.is_empty());
}

#[test]
fn movable_obstacles_follow_their_paths() {
    let src = r#"
[world]
name = "moving"
[[obstacle]]
name = "person"
circle = 0.25
at = [0.0, 0.0]
movable = true
path = [[2.0, 0.0], [0.0, 0.0]]
speed = 0.5
"#;
    let w = tdlkit_sim::World::from_toml_str(src, "moving.toml").unwrap();
    let mut sim = Sim::new(w, 0);
    for _ in 0..20 {
        sim.step(0.1);
    }
    let (_, p) = sim.movable_obstacles()[0];
    assert!((p.x - 1.0).abs() < 1e-9, "{p:?}");
    sim.set_obstacle_pose(0, Pose::new(-1.0, 0.0, 0.0)).unwrap();
    assert!(!sim.is_free(tdlkit_sim::Vec2::new(-1.0, 0.0), 0.1));
}
