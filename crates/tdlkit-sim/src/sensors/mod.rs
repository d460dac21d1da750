//! Sensor models: sonar cones (module `sonar`), the stereo ground-plane detector (its frame
//! schedule and latency in module `workstation`), the door detector and the landmark
//! camera. Each takes the scene, the sensor's true pose, its configuration and its own
//! random stream, and returns readings in the robot frame.
//!
//! # Complexity
//!
//! One sonar reading is `O(s + c)` (`s` segments, `c` circles in the scene: one exact
//! cone–shape test each, no ray fan). A stereo frame is `O(k · (s + c))` for `k` grid cells
//! in the field of view; door and landmark frames are `O((d + l) · (s + c))`.

use crate::geom::{ray_circle, ray_segment, wrap_angle, Pose, Vec2};
use crate::platform::{CameraConfig, DoorDetectorConfig, StereoConfig};
use crate::rng::Pcg32;
use crate::world::{DoorKind, GCircle, GSeg, Geometry, Owner, World};

mod sonar;
pub(crate) use sonar::{sonar_scan, RingScan};
mod workstation;
pub(crate) use workstation::{PendingFrame, StereoWorkstation};

/// One sonar reading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SonarReading {
    /// Measured range from the transducer, metres (`max_range` when there was no echo).
    pub range: f64,
    /// Whether an echo came back.
    pub echo: bool,
    /// Simulated time at which the transducer fired, seconds.
    pub time: f64,
    /// Whether the transducer fired since the previous frame (a stale reading repeats the
    /// last one, as a ring fired one group at a time gives it).
    pub fresh: bool,
}

/// A floor cell the stereo detector reports as an obstacle (a cross in the paper's
/// Figure 9), as the centre of the cell in the robot frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GroundCell {
    /// Cell centre, robot frame, metres.
    pub local: Vec2,
}

/// A door as the detector sees it, in the robot frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DoorSighting {
    /// Distance to the door's centre, metres.
    pub range: f64,
    /// Bearing of the centre, radians (robot frame, counter-clockwise).
    pub bearing: f64,
    /// Direction of the door's normal pointing away from the robot (the way through),
    /// radians in the robot frame.
    pub through: f64,
    /// Estimated clear width, metres.
    pub width: f64,
    /// How door-like it looks (edges, width, darkness): about 1 for a doorway, about its
    /// `resemblance` for a look-alike, with the detector's `appearance_noise`.
    pub appearance: f64,
}

impl DoorSighting {
    /// The centre in the robot frame.
    pub fn centre(&self) -> Vec2 {
        Vec2::from_angle(self.bearing) * self.range
    }
}

/// A landmark the camera has read, in the robot frame.
#[derive(Clone, Debug, PartialEq)]
pub struct LandmarkSighting {
    /// The landmark's name (coded marker).
    pub name: String,
    /// Range, metres.
    pub range: f64,
    /// Bearing, radians.
    pub bearing: f64,
}

/// The shapes a sensor sees: the world's fixed geometry plus the movable obstacles and
/// the other robots.
pub(crate) struct Scene<'a> {
    pub layers: [&'a Geometry; 2],
    /// A footprint to leave out (the sensing robot's own).
    pub skip: Option<Owner>,
}

impl Scene<'_> {
    fn segs(&self) -> impl Iterator<Item = &GSeg> {
        self.layers.iter().flat_map(|g| g.segs.iter())
    }
    fn circles(&self) -> impl Iterator<Item = &GCircle> {
        let skip = self.skip;
        self.layers
            .iter()
            .flat_map(|g| g.circles.iter())
            .filter(move |c| Some(c.owner) != skip)
    }

    /// Distance along a unit ray to the first surface not owned by `skip`.
    pub fn ray(&self, o: Vec2, d: Vec2, skip: Option<Owner>) -> f64 {
        let mut best = f64::INFINITY;
        for s in self.segs() {
            if Some(s.owner) == skip {
                continue;
            }
            if let Some(t) = ray_segment(o, d, &s.segment()) {
                best = best.min(t);
            }
        }
        for c in self.circles() {
            if Some(c.owner) == skip {
                continue;
            }
            if let Some(t) = ray_circle(o, d, &c.c) {
                best = best.min(t);
            }
        }
        best
    }

    pub fn clearance(&self, p: Vec2) -> f64 {
        let s = self
            .segs()
            .map(|s| s.distance(p))
            .fold(f64::INFINITY, f64::min);
        self.circles()
            .map(|c| c.c.c.dist(p) - c.c.r)
            .fold(s, f64::min)
    }
}

/// The part of a [`Scene`] a sensor with a bounded view can meet (see
/// [`Scene::near_wedge`]). A surface left out could only give a ray hit farther than the
/// sensor looks, or a containment test it never makes, so the sensor gets the same answers
/// from the culled scene, bit for bit, at a fraction of the cost.
pub(crate) struct NearScene<'a> {
    segs: Vec<&'a GSeg>,
    circles: Vec<&'a GCircle>,
    polys: Vec<&'a (Vec<Vec2>, Owner)>,
    /// Table legs, and the owners of table tops (for a ground-plane detector).
    legs: Vec<&'a GCircle>,
    tables: Vec<Owner>,
}

impl<'a> Scene<'a> {
    /// The part of the scene that can come within `margin` of the wedge seen from `o`
    /// along heading `theta`: `0 ≤ x ≤ reach`, `|y| ≤ x·tan(half)` in the viewer's frame.
    /// A shape is left out only when one of the wedge's four sides (pushed out by
    /// `margin`) has all of it outside, so nothing that can matter is lost.
    pub fn near_wedge(
        &self,
        o: Vec2,
        theta: f64,
        half: f64,
        reach: f64,
        margin: f64,
    ) -> NearScene<'a> {
        let (st, ct) = theta.sin_cos();
        let (sh, ch) = half.sin_cos();
        let local = |p: Vec2| {
            let q = p - o;
            Vec2::new(ct * q.x + st * q.y, -st * q.x + ct * q.y)
        };
        // Signed distances outside each side (positive: outside).
        let sides = |p: Vec2| {
            [
                -p.x,
                p.x - reach,
                -p.x * sh + p.y * ch,
                -p.x * sh - p.y * ch,
            ]
        };
        let separated = |pts: &mut dyn Iterator<Item = Vec2>, m: f64| {
            let mut all_out = [true; 4];
            for p in pts {
                let d = sides(local(p));
                for k in 0..4 {
                    all_out[k] &= d[k] > m;
                }
                if !all_out.iter().any(|&b| b) {
                    return false;
                }
            }
            all_out.iter().any(|&b| b)
        };
        let layers = self.layers;
        let skip = self.skip;
        NearScene {
            segs: layers
                .iter()
                .flat_map(|g| g.segs.iter())
                .filter(|s| !separated(&mut [s.a, s.b].into_iter(), margin))
                .collect(),
            circles: layers
                .iter()
                .flat_map(|g| g.circles.iter())
                .filter(|c| {
                    Some(c.owner) != skip && !separated(&mut std::iter::once(c.c.c), margin + c.c.r)
                })
                .collect(),
            polys: layers
                .iter()
                .flat_map(|g| g.polys.iter())
                .filter(|(p, _)| !separated(&mut p.iter().copied(), margin))
                .collect(),
            legs: layers
                .iter()
                .flat_map(|g| g.legs.iter())
                .filter(|c| !separated(&mut std::iter::once(c.c.c), margin + c.c.r))
                .collect(),
            tables: layers
                .iter()
                .flat_map(|g| g.tables.iter().copied())
                .collect(),
        }
    }
}

impl NearScene<'_> {
    /// As [`Scene::ray`] without a skipped owner.
    fn ray(&self, o: Vec2, d: Vec2) -> f64 {
        let mut best = f64::INFINITY;
        for s in &self.segs {
            if let Some(t) = ray_segment(o, d, &s.segment()) {
                best = best.min(t);
            }
        }
        for c in &self.circles {
            if let Some(t) = ray_circle(o, d, &c.c) {
                best = best.min(t);
            }
        }
        best
    }

    /// What stands on the floor at `p` (within `tol`) as a ground-plane detector sees it:
    /// `None` for free floor (a table's top over it included), `Some(true)` for a thin
    /// structure (a leg, a disc of radius ≤ 5 cm), `Some(false)` for anything else.
    fn on_floor(&self, p: Vec2, tol: f64) -> Option<bool> {
        const THIN: f64 = 0.05;
        for c in self.circles.iter().chain(&self.legs) {
            if c.c.c.dist(p) <= c.c.r + tol {
                return Some(c.c.r <= THIN);
            }
        }
        let solid = |o: Owner| !self.tables.contains(&o);
        if self
            .polys
            .iter()
            .any(|(poly, o)| solid(*o) && crate::geom::point_in_polygon(p, poly))
            || self
                .segs
                .iter()
                .any(|s| solid(s.owner) && s.distance(p) <= tol)
        {
            return Some(false);
        }
        None
    }

    /// As [`Scene::occupied`].
    fn occupied(&self, p: Vec2, tol: f64) -> bool {
        self.circles.iter().any(|c| c.c.c.dist(p) <= c.c.r + tol)
            || self
                .polys
                .iter()
                .any(|(poly, _)| crate::geom::point_in_polygon(p, poly))
            || self.segs.iter().any(|s| s.distance(p) <= tol)
    }
}

/// The stereo frame: obstacle cells in the common field of view.
pub(crate) fn stereo_frame(
    scene: &Scene<'_>,
    pose: &Pose,
    cfg: &StereoConfig,
    rng: &mut Pcg32,
) -> Vec<GroundCell> {
    let mut out = Vec::new();
    let tan = cfg.half_fov.tan();
    let o = pose.position();
    let rows = ((cfg.max_range - cfg.min_range) / cfg.cell)
        .floor()
        .max(0.0) as i32;
    let half_cols = (cfg.max_range * tan / cfg.cell).ceil() as i32;
    // Every cell centre lies within max_range / cos(half_fov) of the camera, and its tests
    // look at most `cell` beyond it.
    let reach = (cfg.max_range + cfg.cell) / cfg.half_fov.cos().max(1e-3) + cfg.cell;
    let scene = scene.near_wedge(o, pose.theta, cfg.half_fov, reach, cfg.cell);
    // Visible free floor cells (row, column), where a false match can fall.
    let mut floor: Vec<(i32, i32)> = Vec::new();
    for i in 0..rows {
        let x = cfg.min_range + (i as f64 + 0.5) * cfg.cell;
        for j in -half_cols..=half_cols {
            let y = j as f64 * cfg.cell;
            if y.abs() > x * tan {
                continue;
            }
            let local = Vec2::new(x, y);
            let w = pose.to_world(local);
            let dist = local.norm();
            let dir = (w - o) * (1.0 / dist);
            let first = scene.ray(o, dir);
            let occupied = if cfg.ground_plane {
                match scene.on_floor(w, cfg.cell / 2.0) {
                    Some(true) => !rng.chance(cfg.thin_miss),
                    Some(false) => true,
                    None => false,
                }
            } else {
                scene.occupied(w, cfg.cell / 2.0)
            };
            let report = if occupied {
                first >= dist - cfg.depth - cfg.cell && !rng.chance(cfg.miss)
            } else {
                let visible = first >= dist;
                if visible && cfg.false_patch > 0.0 {
                    floor.push((i, j));
                }
                visible && rng.chance(cfg.false_alarm)
            };
            if report {
                out.push(GroundCell { local });
            }
        }
    }
    if cfg.false_patch > 0.0 && !floor.is_empty() && rng.chance(cfg.false_patch) {
        // A false match on untextured floor: a patch of adjacent cells along a row (the
        // correlation window slides along the epipolar line).
        let (i, j0) = floor[(rng.uniform() * floor.len() as f64) as usize % floor.len()];
        for j in j0..j0 + cfg.patch_cells.max(1) as i32 {
            if floor.contains(&(i, j)) {
                let x = cfg.min_range + (i as f64 + 0.5) * cfg.cell;
                let local = Vec2::new(x, j as f64 * cfg.cell);
                if !out.iter().any(|c| c.local == local) {
                    out.push(GroundCell { local });
                }
            }
        }
    }
    out
}

/// The door detector's frame: doorways it recognises and look-alikes it mistakes for one.
pub(crate) fn door_frame(
    scene: &Scene<'_>,
    world: &World,
    pose: &Pose,
    cfg: &DoorDetectorConfig,
    rng: &mut Pcg32,
) -> Vec<DoorSighting> {
    let mut out = Vec::new();
    let o = pose.position();
    for (i, d) in world.doors().iter().enumerate() {
        let c = d.centre();
        let local = pose.to_local(c);
        let range = local.norm();
        let bearing = local.y.atan2(local.x);
        if range < cfg.min_range || range > cfg.max_range || bearing.abs() > cfg.half_fov {
            continue;
        }
        let view = (c - o) * (1.0 / range);
        let mut n = d.normal();
        if n.dot(view) < 0.0 {
            n = -n;
        }
        // Seen too obliquely, a door is not recognised.
        if n.dot(view) < 60f64.to_radians().cos() {
            continue;
        }
        if scene.ray(o, view, Some(Owner::Door(i as u32))) < range - 0.05 {
            continue;
        }
        let p = match d.kind {
            DoorKind::Doorway => cfg.detection,
            DoorKind::LookAlike => cfg.false_positive * d.resemblance,
        };
        if !rng.chance(p) {
            continue;
        }
        let through = wrap_angle(n.angle() - pose.theta + rng.gauss(cfg.normal_noise));
        let range = range * (1.0 + rng.gauss(cfg.range_noise));
        let bearing = wrap_angle(bearing + rng.gauss(cfg.bearing_noise));
        let width = d.width() * (1.0 + rng.gauss(0.05));
        // Drawn only when the detector has appearance noise, so a detector without it
        // gives the sightings it gave before the score existed.
        let appearance = if cfg.appearance_noise > 0.0 {
            (d.resemblance * (1.0 + rng.gauss(cfg.appearance_noise))).clamp(0.0, 1.0)
        } else {
            d.resemblance
        };
        out.push(DoorSighting {
            range,
            bearing,
            through,
            width,
            appearance,
        });
    }
    out
}

/// The landmark camera's frame.
pub(crate) fn landmark_frame(
    scene: &Scene<'_>,
    world: &World,
    pose: &Pose,
    cfg: &CameraConfig,
    rng: &mut Pcg32,
) -> Vec<LandmarkSighting> {
    let mut out = Vec::new();
    let o = pose.position();
    for l in world.landmarks() {
        let local = pose.to_local(l.at);
        let range = local.norm();
        let bearing = local.y.atan2(local.x);
        if range > cfg.max_range || range < 0.2 || bearing.abs() > cfg.half_fov {
            continue;
        }
        if scene.ray(o, (l.at - o) * (1.0 / range), None) < range - 0.05 {
            continue;
        }
        out.push(LandmarkSighting {
            name: l.name.clone(),
            range: range * (1.0 + rng.gauss(cfg.range_noise)),
            bearing: wrap_angle(bearing + rng.gauss(cfg.bearing_noise)),
        });
    }
    out
}

#[cfg(test)]
mod culling_tests {
    use super::*;
    use crate::world::World;

    /// The stereo loop against the whole scene, as it was before the wedge culling.
    fn stereo_unculled(
        scene: &Scene<'_>,
        pose: &Pose,
        cfg: &StereoConfig,
        rng: &mut Pcg32,
    ) -> Vec<GroundCell> {
        let occupied = |p: Vec2, tol: f64| {
            scene.circles().any(|c| c.c.c.dist(p) <= c.c.r + tol)
                || scene.layers.iter().any(|g| {
                    g.polys
                        .iter()
                        .any(|(poly, _)| crate::geom::point_in_polygon(p, poly))
                })
                || scene.segs().any(|s| s.distance(p) <= tol)
        };
        let mut out = Vec::new();
        let tan = cfg.half_fov.tan();
        let o = pose.position();
        let rows = ((cfg.max_range - cfg.min_range) / cfg.cell)
            .floor()
            .max(0.0) as i32;
        let half_cols = (cfg.max_range * tan / cfg.cell).ceil() as i32;
        for i in 0..rows {
            let x = cfg.min_range + (i as f64 + 0.5) * cfg.cell;
            for j in -half_cols..=half_cols {
                let y = j as f64 * cfg.cell;
                if y.abs() > x * tan {
                    continue;
                }
                let local = Vec2::new(x, y);
                let w = pose.to_world(local);
                let dist = local.norm();
                let first = scene.ray(o, (w - o) * (1.0 / dist), None);
                let report = if occupied(w, cfg.cell / 2.0) {
                    first >= dist - cfg.depth - cfg.cell && !rng.chance(cfg.miss)
                } else {
                    first >= dist && rng.chance(cfg.false_alarm)
                };
                if report {
                    out.push(GroundCell { local });
                }
            }
        }
        out
    }

    #[test]
    fn the_culled_stereo_frame_is_the_unculled_one() {
        let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../python/tdlkit/data/worlds");
        let mut cfg = crate::platform::platform("labmate")
            .unwrap()
            .stereo
            .unwrap();
        // Often-reporting cells make every branch count.
        cfg.false_alarm = 0.2;
        let mut draw = Pcg32::new(7, 1);
        let mut cells = 0;
        for file in ["grasp-lab.toml", "aalborg-d1.toml"] {
            let world = World::load(root.join(file)).unwrap();
            let empty = Geometry::default();
            let scene = Scene {
                layers: [&world.fixed, &empty],
                skip: None,
            };
            let b = world.known_map().bounds();
            for k in 0..400 {
                let pose = Pose::new(
                    b.min.x + draw.uniform() * (b.max.x - b.min.x),
                    b.min.y + draw.uniform() * (b.max.y - b.min.y),
                    draw.uniform() * 6.3 - 3.15,
                );
                let (mut r1, mut r2) = (Pcg32::new(k, 3), Pcg32::new(k, 3));
                let culled = stereo_frame(&scene, &pose, &cfg, &mut r1);
                let reference = stereo_unculled(&scene, &pose, &cfg, &mut r2);
                assert_eq!(culled, reference, "{file}, pose {pose:?}");
                assert_eq!(r1.uniform(), r2.uniform(), "same draws");
                cells += reference.len();
            }
        }
        assert!(cells > 1000, "the poses see something: {cells}");
    }
}
