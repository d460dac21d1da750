//! Each built-in behaviour in a scripted world.

mod common;

use common::{started, world, Rig};
use tdlkit_sim::{
    arbitrate, builtin, Command, Faults, Observation, Params, Pose, Priority, Value, Vec2,
};

#[test]
fn goto_with_detect_goes_around_one_obstacle() {
    let w = world("one_obstacle");
    let goal = w.default_goal().unwrap();
    let mut rig = Rig::new(w, "labmate", 1);
    let mut bs = vec![
        started("GoTo", Params::positional([Value::Point(goal)])),
        started("Detect", Params::new()),
    ];
    let (i, s) = rig.run_until_terminal(&mut bs, 120.0).expect("GoTo ends");
    assert_eq!(
        (i, s.events.as_slice()),
        (0, &["at_goal"][..]),
        "{:?}",
        s.note
    );
    assert!(
        rig.events.iter().any(|e| e.2 == "obst"),
        "Detect saw the obstacle"
    );
    assert_eq!(rig.sim.robot(rig.id).collisions(), 0);
    let truth = rig.sim.robot(rig.id).true_pose().position();
    assert!(truth.dist(goal) < 0.6, "true position {truth:?}");
    assert!(matches!(s.values.as_slice(), [Value::Pose(_)]));
}

#[test]
fn goto_closes_in_on_a_goal_between_two_desks() {
    // Goals off the gap's centre leave 0.1-0.2 m beside the Robuter's footprint: the full
    // repulsion range stalls the field short of the tolerance, the final approach gets there.
    let w = world("desk_gap");
    let mut failures = Vec::new();
    for (k, x) in [-0.3, -0.2, 0.2, 0.3].into_iter().enumerate() {
        for (j, y) in [3.7, 3.9, 4.1].into_iter().enumerate() {
            let goal = Vec2::new(x, y);
            let seed = (10 * k + j) as u64;
            let mut rig = Rig::new(w.clone(), "robuter", seed);
            let mut bs = vec![
                started("GoTo", Params::positional([Value::Point(goal)])),
                started("Detect", Params::new()),
            ];
            let (_, s) = rig.run_until_terminal(&mut bs, 200.0).expect("GoTo ends");
            let truth = rig.sim.robot(rig.id).true_pose().position();
            if s.events != ["at_goal"]
                || rig.sim.robot(rig.id).collisions() > 0
                || truth.dist(goal) > 0.5
            {
                failures.push(format!(
                    "{goal:?}: {:?} {:?} at {truth:?}",
                    s.events, s.note
                ));
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}

#[test]
fn goto_fails_when_the_goal_is_in_an_obstacle() {
    let w = world("one_obstacle");
    let mut rig = Rig::new(w, "labmate", 2);
    let mut bs = vec![
        started(
            "GoTo",
            Params::positional([Value::Point(Vec2::new(0.0, 0.0))]),
        ),
        started("Detect", Params::new()),
    ];
    let (_, s) = rig.run_until_terminal(&mut bs, 120.0).expect("GoTo ends");
    assert_eq!(s.events, ["goal_in_obstacle"], "{:?}", s.note);
}

#[test]
fn goto_reports_platform_failure_on_a_drive_fault() {
    let mut rig = Rig::new(world("one_obstacle"), "labmate", 3);
    rig.sim.set_faults(
        rig.id,
        Faults {
            drive: true,
            sensors: false,
        },
    );
    let mut bs = vec![started(
        "GoTo",
        Params::positional([Value::Point(Vec2::new(0.0, 3.0))]),
    )];
    let (_, s) = rig.run_until_terminal(&mut bs, 5.0).unwrap();
    assert_eq!(s.events, ["platform_failure"]);
}

#[test]
fn servo_centres_on_an_offset_door_and_passes_it() {
    let w = world("offset_door");
    let door = w.known_map().door("door-1").unwrap().door.clone();
    let mut rig = Rig::new(w, "robuter", 4);
    let mut bs = vec![started("Servo", Params::positional([Value::Door(door)]))];
    let (_, s) = rig.run_until_terminal(&mut bs, 90.0).expect("Servo ends");
    assert_eq!(s.events, ["door_completed"], "{:?}", s.note);
    let r = rig.sim.robot(rig.id);
    assert!(
        r.true_pose().y > 0.5,
        "passed the wall: {:?}",
        r.true_pose()
    );
    assert!(
        (r.true_pose().x - 0.8).abs() < 0.35,
        "through the middle: {:?}",
        r.true_pose()
    );
    assert_eq!(r.collisions(), 0);
    assert!(matches!(s.values.as_slice(), [Value::Pose(p)] if p.y > 0.5));
}

#[test]
fn servo_by_door_name_and_without_a_door() {
    let mut rig = Rig::new(world("offset_door"), "robuter", 5);
    let mut bs = vec![started(
        "Servo",
        Params::positional([Value::Text("door-1".into())]),
    )];
    let (_, s) = rig.run_until_terminal(&mut bs, 90.0).unwrap();
    assert_eq!(s.events, ["door_completed"], "{:?}", s.note);

    let mut rig = Rig::new(world("offset_door"), "robuter", 5);
    let mut bs = vec![started("Servo", Params::positional([Value::None]))];
    let (_, s) = rig.run_until_terminal(&mut bs, 1.0).unwrap();
    assert_eq!(s.events, ["door_completed"]);
    let mut bs = vec![started(
        "Servo",
        Params::positional([Value::Text("no-such-door".into())]),
    )];
    let (_, s) = rig.run_until_terminal(&mut bs, 1.0).unwrap();
    assert_eq!(s.events, ["landmark_lost"]);
}

#[test]
fn servo_on_a_look_alike_fails_as_not_passable() {
    let mut rig = Rig::new(world("lookalike"), "robuter", 6);
    let mut bs = vec![started(
        "Servo",
        Params::positional([Value::Text("door".into())]),
    )];
    let (_, s) = rig.run_until_terminal(&mut bs, 90.0).expect("Servo ends");
    assert_eq!(s.events, ["landmark_lost"], "{:?}", s.note);
    assert!(
        s.note.as_deref().unwrap_or("").contains("not passable"),
        "{:?}",
        s.note
    );
    assert!(rig.sim.robot(rig.id).true_pose().y < 0.0);
}

#[test]
fn bumper_reports_collision_on_contact_and_stops() {
    let mut rig = Rig::at(
        world("one_obstacle"),
        "labmate",
        7,
        Pose::new(0.0, -2.0, std::f64::consts::FRAC_PI_2),
    );
    let mut bumper = started("Bumper", Params::new());
    let platform = rig.sim.robot(rig.id).platform().clone();
    let mut hit = None;
    for _ in 0..300 {
        let frame = rig.sim.sense(rig.id);
        let obs = Observation {
            frame: &frame,
            platform: &platform,
            map: &rig.map,
            obstacles: &rig.memory,
            agents: &[],
        };
        let s = bumper.step(&obs, 0.1);
        // Something drives it straight at the drum; Bumper's reflex overrides it.
        let cmd = arbitrate([Command::new(0.4, 0.0)].into_iter().chain(s.command));
        rig.sim.set_command(rig.id, cmd);
        rig.sim.step(0.1);
        if !s.events.is_empty() {
            hit = Some((s, cmd));
            break;
        }
    }
    let (s, cmd) = hit.expect("collision reported");
    assert_eq!(s.events, ["collision"]);
    assert_eq!((cmd.v, cmd.priority), (0.0, Priority::Reflex));
    let r = rig.sim.robot(rig.id);
    assert_eq!(r.collisions(), 1);
    assert_eq!(r.speed(), 0.0);
    // Contact stopped it at the drum's surface: centre 0.5 + 0.4 from the drum's.
    assert!(
        (r.true_pose().position().dist(Vec2::ZERO) - 0.9).abs() < 0.02,
        "{:?}",
        r.true_pose()
    );
}

#[test]
fn plan_with_no_path_is_not_accessible() {
    let w = world("closed_door");
    let goal = w.default_goal().unwrap();
    let mut rig = Rig::new(w, "robuter", 8);
    let mut bs = vec![started("Plan", Params::positional([Value::Point(goal)]))];
    let (_, s) = rig.run_until_terminal(&mut bs, 1.0).unwrap();
    assert_eq!(s.events, ["not_accessible"]);
    assert!(s.note.unwrap().contains("no path"));
}

#[test]
fn plan_through_a_door_hands_out_legs_one_by_one() {
    let w = world("offset_door");
    let goal = w.default_goal().unwrap();
    let mut rig = Rig::new(w, "robuter", 9);
    let mut plan = builtin("Plan").unwrap();
    let params = Params::positional([Value::Point(goal)]);
    plan.start(&params).unwrap();
    let mut bs = vec![plan];
    let (_, s) = rig.run_until_terminal(&mut bs, 1.0).unwrap();
    assert_eq!(s.events, ["path_available"]);
    let (leg1, door1) = match s.values.as_slice() {
        [Value::Point(g), Value::Door(d), Value::Path(p)] => {
            assert!(p.len() >= 2);
            (*g, d.clone())
        }
        v => panic!("{v:?}"),
    };
    assert_eq!(door1.name, "door-1");
    assert!(
        leg1.y < 0.0,
        "the first leg ends in front of the door: {leg1:?}"
    );

    // Restarted at once (as `::` does): it waits while the first leg is not done.
    bs[0].start(&params).unwrap();
    for _ in 0..20 {
        assert!(rig.tick(&mut bs, 0.1)[0].events.is_empty());
    }
    // Once the robot is behind the door, the next leg comes.
    rig.sim.reset_odometry(rig.id, Pose::new(0.8, 0.9, 1.57));
    let (_, s) = rig.run_until_terminal(&mut bs, 10.0).unwrap();
    assert_eq!(s.events, ["path_available"]);
    assert!(
        matches!(s.values.as_slice(), [Value::Point(g), Value::None, _] if g.dist(goal) < 1e-9)
    );
    // No more legs: the recursion of `::` ends.
    bs[0].start(&params).unwrap();
    let (_, s) = rig.run_until_terminal(&mut bs, 10.0).unwrap();
    assert_eq!(s.events, ["not_accessible"]);
    assert_eq!(s.note.as_deref(), Some("no more legs"));
}

#[test]
fn detect_reports_a_box_ahead_with_its_cells() {
    let mut rig = Rig::new(world("box_ahead"), "labmate", 10);
    let mut bs = vec![started("Detect", Params::new())];
    let steps = rig.tick(&mut bs, 0.1);
    assert_eq!(steps[0].events, ["obst"]);
    let pts = &steps[0].obstacles;
    assert!(!pts.is_empty());
    // The box spans y in [-1.5, -0.9]: its near face is at y = -1.5.
    assert!(
        pts.iter()
            .any(|p| (p.y + 1.5).abs() < 0.3 && p.x.abs() < 0.6),
        "{pts:?}"
    );
    // Stereo only still sees it (the paper's Labmate); the cells lie on the box.
    let mut bs = vec![started(
        "Detect",
        Params::new().with("source", Value::Text("stereo".into())),
    )];
    let steps = rig.tick(&mut bs, 0.1);
    assert_eq!(steps[0].events, ["obst"]);
    assert!(
        steps[0].obstacles.iter().all(|p| p.y > -1.8 && p.y < -0.7),
        "{:?}",
        steps[0].obstacles
    );
}

#[test]
fn detect_by_sonar_reports_the_space_before_each_echo_as_free() {
    // The Robuter detects by sonar: every echo within range comes with a free cone that
    // ends short of it, so the executor can forget stale cells the beam has seen through.
    let mut rig = Rig::new(world("box_ahead"), "robuter", 10);
    let mut bs = vec![started("Detect", Params::new())];
    let steps = rig.tick(&mut bs, 0.1);
    let s = &steps[0];
    assert_eq!(s.events, ["obst"]);
    assert!(!s.free.is_empty());
    for f in &s.free {
        // No echo point lies inside a free cone.
        for p in &s.obstacles {
            let v = *p - f.apex;
            let inside = v.norm() < f.range
                && (v.angle() - f.heading).sin().abs() < f.half_width.sin()
                && (v.angle() - f.heading).cos() > 0.0;
            assert!(!inside, "{p:?} inside {f:?}");
        }
    }
    let mut bs = vec![started(
        "Detect",
        Params::new().with("clear", Value::Number(0.0)),
    )];
    assert!(
        rig.tick(&mut bs, 0.1)[0].free.is_empty(),
        "clear = 0 turns it off"
    );
}

#[test]
fn detect_is_quiet_in_an_empty_corridor_and_fails_with_dead_sensors() {
    let mut rig = Rig::at(
        world("box_ahead"),
        "labmate",
        11,
        Pose::new(-3.0, -3.0, 0.0),
    );
    let mut bs = vec![started("Detect", Params::new())];
    assert!(rig.tick(&mut bs, 0.1)[0].events.is_empty());
    rig.sim.set_faults(
        rig.id,
        Faults {
            drive: false,
            sensors: true,
        },
    );
    assert_eq!(rig.tick(&mut bs, 0.1)[0].events, ["sensor_failure"]);
}

#[test]
fn init_becomes_active_or_fails() {
    let mut rig = Rig::new(world("one_obstacle"), "labmate", 12);
    let mut bs = vec![started("Init", Params::new())];
    let (_, s) = rig.run_until_terminal(&mut bs, 5.0).unwrap();
    assert_eq!(s.events, ["robot_active"]);
    assert!((rig.sim.time() - 1.0).abs() < 0.15);
    let mut rig = Rig::new(world("one_obstacle"), "labmate", 12);
    rig.sim.set_faults(
        rig.id,
        Faults {
            drive: true,
            sensors: false,
        },
    );
    let mut bs = vec![started("Init", Params::new())];
    assert_eq!(
        rig.run_until_terminal(&mut bs, 5.0).unwrap().1.events,
        ["robot_failure"]
    );
}

#[test]
fn localize_resets_a_wrong_odometry() {
    let mut rig = Rig::at(
        world("landmarks"),
        "robuter",
        13,
        Pose::new(0.0, 2.0, std::f64::consts::FRAC_PI_2),
    );
    rig.sim.reset_odometry(rig.id, Pose::new(0.7, 1.6, 1.3));
    let mut bs = vec![started("Localize", Params::new())];
    let (_, s) = rig.run_until_terminal(&mut bs, 5.0).unwrap();
    assert_eq!(s.events, ["robot_re_initialized"]);
    let p = s.odometry_reset.unwrap();
    assert!(
        p.position().dist(Vec2::new(0.0, 2.0)) < 0.15
            && (p.theta - std::f64::consts::FRAC_PI_2).abs() < 0.05,
        "{p:?}"
    );
    assert!(rig.sim.robot(rig.id).odometry_error() < 0.15);

    let south = world("landmarks").start("facing-south").unwrap();
    let mut rig = Rig::at(world("landmarks"), "robuter", 13, south);
    let mut bs = vec![started("Localize", Params::new())];
    assert_eq!(
        rig.run_until_terminal(&mut bs, 10.0).unwrap().1.events,
        ["unable_to_localize"]
    );
}

#[test]
fn lookfor_turns_until_it_sees_the_target_then_track_holds_it() {
    let south = world("landmarks").start("facing-south").unwrap();
    let mut rig = Rig::at(world("landmarks"), "robuter", 14, south);
    let mut bs = vec![started(
        "LookFor",
        Params::positional([Value::Text("L2".into())]),
    )];
    let (_, s) = rig.run_until_terminal(&mut bs, 30.0).unwrap();
    assert_eq!(s.events, ["target_found"]);
    assert_eq!(s.values[0], Value::Text("L2".into()));
    let mut bs = vec![started("Track", Params::positional([s.values[0].clone()]))];
    for _ in 0..50 {
        assert!(rig.tick(&mut bs, 0.1)[0].events.is_empty());
    }
    let th = rig.sim.robot(rig.id).true_pose().theta;
    assert!(
        (th - std::f64::consts::FRAC_PI_2).abs() < 0.1,
        "centred on L2: {th}"
    );
    let mut bs = vec![started(
        "LookFor",
        Params::positional([Value::Text("L9".into())]),
    )];
    assert_eq!(
        rig.run_until_terminal(&mut bs, 60.0).unwrap().1.events,
        ["target_not_found"]
    );
}

#[test]
fn explore_runs_along_the_heading_until_blocked() {
    let mut rig = Rig::at(
        world("one_obstacle"),
        "labmate",
        15,
        Pose::new(-3.0, -3.5, 0.0),
    );
    let mut bs = vec![
        started("Explore", Params::new()),
        started("Detect", Params::new()),
    ];
    let (i, s) = rig.run_until_terminal(&mut bs, 200.0).unwrap();
    assert_eq!((i, s.events.as_slice()), (0, &["area_explored"][..]));
    let p = rig.sim.robot(rig.id).true_pose();
    assert!(p.x > 3.0 && (p.y + 3.5).abs() < 1.5, "{p:?}");
    assert_eq!(rig.sim.robot(rig.id).collisions(), 0);
}

#[test]
fn follow_keeps_behind_the_leader_until_it_stops() {
    let w = world("landmarks");
    let map = w.known_map();
    let mut sim = tdlkit_sim::Sim::new(w, 16);
    let a = sim.add_robot(
        "A",
        tdlkit_sim::platform("labmate").unwrap(),
        Pose::new(0.0, -1.0, std::f64::consts::FRAC_PI_2),
    );
    let b = sim.add_robot(
        "B",
        tdlkit_sim::platform("robuter").unwrap(),
        Pose::new(0.0, -3.0, std::f64::consts::FRAC_PI_2),
    );
    let mem = tdlkit_sim::ObstacleMemory::default();
    let mut goto = started(
        "GoTo",
        Params::positional([Value::Point(Vec2::new(2.0, 2.0))]),
    );
    let mut follow = started("Follow", Params::positional([Value::Text("A".into())]));
    let mut result = None;
    for _ in 0..1200 {
        let agents = sim.agents();
        let fa = sim.sense(a);
        let fb = sim.sense(b);
        let pa = sim.robot(a).platform().clone();
        let pb = sim.robot(b).platform().clone();
        let sa = goto.step(
            &tdlkit_sim::Observation {
                frame: &fa,
                platform: &pa,
                map: &map,
                obstacles: &mem,
                agents: &agents,
            },
            0.1,
        );
        let sb = follow.step(
            &tdlkit_sim::Observation {
                frame: &fb,
                platform: &pb,
                map: &map,
                obstacles: &mem,
                agents: &agents,
            },
            0.1,
        );
        sim.set_command(a, sa.command.unwrap_or(tdlkit_sim::Command::STOP));
        sim.set_command(b, sb.command.unwrap_or(tdlkit_sim::Command::STOP));
        sim.step(0.1);
        if !sb.events.is_empty() {
            result = Some(sb);
            break;
        }
    }
    let s = result.expect("Follow ends");
    assert_eq!(s.events, ["leader_stopped"], "{:?}", s.note);
    let gap = sim
        .robot(a)
        .true_pose()
        .position()
        .dist(sim.robot(b).true_pose().position());
    assert!(gap < 1.8, "{gap}");
    assert_eq!(sim.robot(b).collisions(), 0);
}

#[test]
fn wait_reports_done_after_its_duration_and_never_drives() {
    let mut rig = Rig::new(world("one_obstacle"), "labmate", 13);
    let mut bs = vec![started("Wait", Params::positional([Value::Number(2.5)]))];
    let start = rig.sim.robot(rig.id).true_pose();
    let mut seen = Vec::new();
    while rig.sim.time() < 5.0 {
        let steps = rig.tick(&mut bs, 0.1);
        assert!(steps[0].command.is_none(), "Wait issues no command");
        if !steps[0].events.is_empty() {
            seen.push((rig.sim.time(), steps[0].events.clone()));
        }
    }
    // Reported once, in the tick that reaches 2.5 s (stepped at 2.4 s, time 2.5 after).
    assert_eq!(seen.len(), 1, "{seen:?}");
    assert_eq!(seen[0].1, ["done"]);
    assert!((seen[0].0 - 2.5).abs() < 1e-6, "{seen:?}");
    assert_eq!(
        rig.sim.robot(rig.id).true_pose(),
        start,
        "the robot stood still"
    );
    // The named form and the default; no capability needed; bad durations refuse to start.
    let mut b = builtin("Wait").unwrap();
    assert!(b.requirements().is_empty());
    b.start(&Params::new().with("duration", Value::Number(0.0)))
        .unwrap();
    let mut rig = Rig::new(world("one_obstacle"), "labmate", 13);
    let mut bs = vec![b];
    assert_eq!(rig.tick(&mut bs, 0.1)[0].events, ["done"]);
    let mut bs = vec![started("Wait", Params::new())];
    let (_, s) = rig.run_until_terminal(&mut bs, 5.0).unwrap();
    assert_eq!(s.events, ["done"]);
    assert!((rig.sim.time() - 1.1).abs() < 1e-6, "default 1 s");
    for bad in [
        Value::Number(-1.0),
        Value::Number(f64::NAN),
        Value::Text("x".into()),
    ] {
        assert!(builtin("Wait")
            .unwrap()
            .start(&Params::positional([bad]))
            .is_err());
    }
}

#[test]
fn timeout_reports_timed_out_after_its_duration_and_never_drives() {
    let mut rig = Rig::new(world("one_obstacle"), "labmate", 13);
    let mut bs = vec![started("Timeout", Params::positional([Value::Number(1.5)]))];
    let start = rig.sim.robot(rig.id).true_pose();
    let mut seen = Vec::new();
    while rig.sim.time() < 4.0 {
        let steps = rig.tick(&mut bs, 0.1);
        assert!(steps[0].command.is_none(), "Timeout issues no command");
        if !steps[0].events.is_empty() {
            seen.push((rig.sim.time(), steps[0].events.clone()));
        }
    }
    assert_eq!(seen.len(), 1, "{seen:?}");
    assert_eq!(seen[0].1, ["timed_out"]);
    assert!((seen[0].0 - 1.5).abs() < 1e-6, "{seen:?}");
    assert_eq!(rig.sim.robot(rig.id).true_pose(), start);
    let b = builtin("Timeout").unwrap();
    assert!(b.requirements().is_empty());
    for bad in [
        Value::Number(-1.0),
        Value::Number(f64::INFINITY),
        Value::Text("x".into()),
    ] {
        assert!(builtin("Timeout")
            .unwrap()
            .start(&Params::positional([bad]))
            .is_err());
    }
}

/// The simulator's constructors are the behaviour vocabulary's: `builtin` makes each of
/// its behaviours (the object names the process it implements, and needs what the
/// vocabulary says), and refuses a name the vocabulary lacks, listing the vocabulary's.
#[test]
fn builtin_constructs_exactly_the_vocabulary() {
    use tdlkit_ir::vocabulary::BEHAVIOURS;
    for v in BEHAVIOURS {
        let b = builtin(v.name).unwrap_or_else(|e| panic!("{}: {e}", v.name));
        assert_eq!(b.name(), v.name);
        assert_eq!(b.requirements(), v.needs, "{}", v.name);
    }
    let e = builtin("Dock").unwrap_err();
    assert!(e.is_unknown());
    let listed = e.to_string();
    for v in BEHAVIOURS {
        assert!(listed.contains(v.name), "{listed}");
    }
}
