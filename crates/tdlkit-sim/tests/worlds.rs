//! World files: the paper's two worlds, the scripted ones, and the loader's errors.

mod common;

use common::{paper_world, started, world, Rig};
use tdlkit_sim::{plan_path, platform, Params, PlanConfig, Value, Vec2, World};

#[test]
fn every_world_file_loads() {
    for dir in [
        concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../python/tdlkit/data/worlds"
        ),
        concat!(env!("CARGO_MANIFEST_DIR"), "/tests/worlds"),
    ] {
        let mut n = 0;
        let mut entries: Vec<_> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .collect();
        entries.sort();
        for p in entries {
            if p.extension().is_some_and(|e| e == "toml") {
                let w = World::load(&p).unwrap_or_else(|e| panic!("{e}"));
                let r = platform("labmate").unwrap().drive.radius;
                let s = w.default_start();
                assert!(
                    w.clearance(s.position()) > r,
                    "{}: the start is not free",
                    p.display()
                );
                n += 1;
            }
        }
        assert!(n >= 2, "{dir}");
    }
}

#[test]
fn grasp_lab_matches_figure_9() {
    let w = paper_world("grasp-lab");
    let s = w.default_start();
    assert_eq!((s.x, s.y), (0.0, -5.5));
    assert!((s.theta - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
    let g = w.default_goal().unwrap();
    assert_eq!(g, Vec2::new(0.0, 4.0));
    assert!(
        w.clearance(g) > 0.5,
        "the goal is between the desks, not in them"
    );
    // Nothing but the walls is known a priori.
    let map = w.known_map();
    assert!(!map.occupied(Vec2::new(0.25, -1.2), 0.0));
    assert!(
        w.obstacles()
            .iter()
            .filter(|o| o.name.starts_with("parked-robot"))
            .count()
            >= 2
    );
}

#[test]
fn aalborg_plan_goes_through_the_door() {
    let w = paper_world("aalborg-d1");
    assert!(w
        .doors()
        .iter()
        .any(|d| d.kind == tdlkit_sim::DoorKind::LookAlike));
    let map = w.known_map();
    let start = w.default_start().position();
    let goal = w.default_goal().unwrap();
    let (path, legs) = plan_path(&map, start, goal, &PlanConfig::default()).unwrap();
    assert!(path.len() >= 2);
    let door = legs
        .iter()
        .find_map(|l| l.door.as_ref())
        .expect("a leg through a door");
    assert_eq!(door.door.name, "d1-105-door");
    assert_eq!(w.room_at(start).unwrap().name, "D1-105");
    assert_eq!(w.room_at(goal).unwrap().name, "hallway");
}

#[test]
fn labmate_reaches_the_grasp_goal_with_goto_and_detect() {
    let w = paper_world("grasp-lab");
    let goal = w.default_goal().unwrap();
    let mut reached = 0;
    for seed in 0..4 {
        let mut rig = Rig::new(paper_world("grasp-lab"), "labmate", seed);
        let mut bs = vec![
            started("GoTo", Params::positional([Value::Point(goal)])),
            started("Detect", Params::new()),
        ];
        if let Some((0, s)) = rig.run_until_terminal(&mut bs, 200.0) {
            if s.events == ["at_goal"] && rig.sim.robot(rig.id).collisions() == 0 {
                reached += 1;
            }
        }
    }
    assert!(reached >= 3, "reached {reached} of 4");
}

#[test]
fn robuter_goes_from_d1_105_to_the_hallway() {
    // Plan<goal_i, door_i> :: ((GoTo(goal_i) ; Servo(door_i)) # Detect), legs in turn.
    let w = paper_world("aalborg-d1");
    let goal = w.default_goal().unwrap();
    let mut rig = Rig::new(w, "robuter", 3);
    let mut plan = started("Plan", Params::positional([Value::Point(goal)]));
    let mut legs = 0;
    loop {
        let (_, s) = rig
            .run_until_terminal(std::slice::from_mut(&mut plan), 5.0)
            .expect("Plan answers");
        if s.events == ["not_accessible"] {
            assert_eq!(s.note.as_deref(), Some("no more legs"));
            break;
        }
        legs += 1;
        let (g, door) = (s.values[0].clone(), s.values[1].clone());
        let mut bs = vec![
            started("GoTo", Params::positional([g])),
            started("Detect", Params::new()),
        ];
        let (i, e) = rig.run_until_terminal(&mut bs, 300.0).unwrap();
        assert_eq!(
            (i, e.events.as_slice()),
            (0, &["at_goal"][..]),
            "leg {legs}: {:?}",
            e.note
        );
        let mut bs = vec![
            started("Servo", Params::positional([door])),
            started("Detect", Params::new()),
        ];
        let (i, e) = rig.run_until_terminal(&mut bs, 300.0).unwrap();
        assert_eq!(
            (i, e.events.as_slice()),
            (0, &["door_completed"][..]),
            "leg {legs}: {:?}",
            e.note
        );
        plan.start(&Params::positional([Value::Point(goal)]))
            .unwrap();
    }
    assert!(legs >= 2);
    let p = rig.sim.robot(rig.id).true_pose().position();
    assert_eq!(
        rig.sim.world().room_at(p).map(|r| r.name.as_str()),
        Some("hallway"),
        "{p:?}"
    );
}

fn load_err(src: &str) -> tdlkit_sim::WorldError {
    World::from_toml_str(src, "bad.toml").unwrap_err()
}

#[test]
fn syntax_errors_name_file_line_and_column() {
    let e = load_err("[world]\nname = \"x\"\n[[wall]]\nname = \"w\"\npoints = [[0, 0], [1, 0]\n");
    assert_eq!(e.file(), "bad.toml");
    assert!(e.line().is_some(), "{e}");
    assert!(e.to_string().starts_with("bad.toml:"), "{e}");
}

#[test]
fn unknown_and_ill_typed_fields_are_errors() {
    let e = load_err("[world]\nname = \"x\"\n[[obstacle]]\nname = \"o\"\nat = [0, 0]\ncircle = 0.3\ncolour = \"red\"\n");
    assert!(e.to_string().contains("colour"), "{e}");
    assert_eq!(e.line(), Some(7), "{e}");
    let e = load_err("[world]\nname = \"x\"\n[[start]]\nname = \"s\"\nat = \"here\"\n");
    assert_eq!(e.line(), Some(5), "{e}");
}

#[test]
fn validation_errors_name_the_field_and_the_entry_line() {
    let e = load_err(
        "[world]\nname = \"x\"\n\n[[obstacle]]\nname = \"o\"\nat = [0, 0]\nbox = [1.0, -2.0]\n",
    );
    assert_eq!(e.field(), Some("obstacle[0].box"));
    assert_eq!(e.line(), Some(4));
    assert_eq!(
        e.to_string(),
        "bad.toml:4:1: obstacle[0].box: both sizes must be > 0"
    );
    let e = load_err("[world]\nname = \"x\"\n[[obstacle]]\nname = \"o\"\nat = [0, 0]\ncircle = 0.3\nbox = [1, 1]\n");
    assert!(e.to_string().contains("exactly one of"), "{e}");
    let e =
        load_err("[world]\nname = \"x\"\n[[door]]\nname = \"d\"\nposts = [[0, 0], [0.05, 0]]\n");
    assert_eq!(e.field(), Some("door[0].posts"));
    let e = load_err("[world]\nname = \"x\"\n[[goal]]\nname = \"g\"\nat = [0, 0]\n[[goal]]\nname = \"g\"\nat = [1, 0]\n");
    assert_eq!(e.field(), Some("goal[1].name"));
    assert_eq!(e.line(), Some(6));
}

#[test]
fn a_missing_file_is_an_io_error() {
    let e = World::load("/nonexistent/world.toml").unwrap_err();
    assert!(e.is_io());
    assert!(
        e.to_string()
            .starts_with("/nonexistent/world.toml: cannot read"),
        "{e}"
    );
}

#[test]
fn scripted_worlds_have_their_elements() {
    let w = world("offset_door");
    assert_eq!(w.doors().len(), 1);
    assert!(w.known_map().door("door-1").is_some());
    assert!(world("closed_door")
        .known_map()
        .door("door-1")
        .is_some_and(|d| !d.door.open));
    assert!(world("lookalike").known_map().doors().is_empty());
}
