//! Localize, LookFor / Locate and Track: behaviours on the landmark camera.

use super::{Behaviour, BehaviourError, Cause, Observation, Params, Step, Value};
use crate::geom::{wrap_angle, Pose, Vec2};
use crate::sim::Command;

/// `Localize(x, y, theta)`: landmark-based odometry reset. As soon as the camera reads at
/// least `min_landmarks` (default 2) landmarks of the a-priori map in one frame, it
/// estimates the pose (heading from every pair's bearing, position averaged), reports
/// `robot_re_initialized`, returns the pose and asks the executor to reset the odometry to
/// it ([`Step::odometry_reset`]). `unable_to_localize` after `timeout` (default 5 s). It does
/// not drive, unless `scan = 1`: then it turns in place at `turn_rate` (0.4 rad/s) looking
/// for landmarks, for at most a full turn (and at least `timeout`). The parameters are an
/// initial guess, kept for the prelude's signature.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Localize {
    timeout: f64,
    scan: bool,
    turn_rate: f64,
    min_landmarks: usize,
    elapsed: f64,
    running: bool,
}

/// The pose that best explains `pairs` of (map position, robot-frame position).
fn pose_from(pairs: &[(Vec2, Vec2)]) -> Pose {
    let (mut s, mut c) = (0.0, 0.0);
    for i in 0..pairs.len() {
        for j in i + 1..pairs.len() {
            let (wa, la) = pairs[i];
            let (wb, lb) = pairs[j];
            let th = wrap_angle((wb - wa).angle() - (lb - la).angle());
            let w = (wb - wa).norm();
            s += w * th.sin();
            c += w * th.cos();
        }
    }
    let th = s.atan2(c);
    let mut p = Vec2::ZERO;
    for &(w, l) in pairs {
        p += w - l.rotated(th);
    }
    let p = p * (1.0 / pairs.len() as f64);
    Pose::new(p.x, p.y, th)
}

/// Refines `pose` by Gauss–Newton on the bearings and ranges of `obs` (map position,
/// measured range, measured bearing), weighted by their noise.
fn refine(mut pose: Pose, obs: &[(Vec2, f64, f64)], sigma_b: f64, sigma_r: f64) -> Pose {
    for _ in 0..8 {
        let mut h = [[0.0f64; 3]; 3];
        let mut g = [0.0f64; 3];
        for &(l, range, bearing) in obs {
            let d = l - pose.position();
            let q = d.norm2().max(1e-9);
            let r = q.sqrt();
            let rows = [
                // bearing = atan2(dy, dx) − θ
                (
                    [d.y / q, -d.x / q, -1.0],
                    wrap_angle(bearing - (d.angle() - pose.theta)),
                    sigma_b.max(1e-6),
                ),
                // range = |d|
                (
                    [-d.x / r, -d.y / r, 0.0],
                    range - r,
                    (sigma_r * range).max(1e-6),
                ),
            ];
            for (j, res, s) in rows {
                let w = 1.0 / (s * s);
                for a in 0..3 {
                    g[a] += w * j[a] * res;
                    for b in 0..3 {
                        h[a][b] += w * j[a] * j[b];
                    }
                }
            }
        }
        let Some(dx) = solve3(h, g) else { break };
        pose = Pose::new(
            pose.x + dx[0],
            pose.y + dx[1],
            wrap_angle(pose.theta + dx[2]),
        );
        if dx.iter().map(|x| x.abs()).fold(0.0, f64::max) < 1e-6 {
            break;
        }
    }
    pose
}

/// Solves `h x = g` for a symmetric 3×3 `h` (Cramer's rule); `None` when singular.
fn solve3(h: [[f64; 3]; 3], g: [f64; 3]) -> Option<[f64; 3]> {
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let d = det(h);
    if d.abs() < 1e-12 {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut m = h;
        for r in 0..3 {
            m[r][k] = g[r];
        }
        *xk = det(m) / d;
    }
    Some(x)
}

impl Behaviour for Localize {
    fn name(&self) -> &'static str {
        "Localize"
    }
    fn start(&mut self, p: &Params) -> Result<(), BehaviourError> {
        self.timeout = p.number("Localize", "timeout", 5.0)?;
        self.scan = p.number("Localize", "scan", 0.0)? != 0.0;
        self.turn_rate = p.number("Localize", "turn_rate", 0.4)?.abs().max(0.05);
        self.min_landmarks = p.number("Localize", "min_landmarks", 2.0)?.max(2.0) as usize;
        self.elapsed = 0.0;
        self.running = true;
        Ok(())
    }
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step {
        if !self.running {
            return Step::default();
        }
        let mut pairs = Vec::new();
        let mut measured = Vec::new();
        for s in &obs.frame.landmarks {
            if let Some(l) = obs.map.landmarks().iter().find(|l| l.name == s.name) {
                if !pairs.iter().any(|(w, _): &(Vec2, Vec2)| *w == l.at) {
                    pairs.push((l.at, Vec2::from_angle(s.bearing) * s.range));
                    measured.push((l.at, s.range, s.bearing));
                }
            }
        }
        if pairs.len() >= self.min_landmarks {
            self.running = false;
            let (sb, sr) = obs
                .platform
                .camera
                .as_ref()
                .map_or((0.01, 0.02), |c| (c.bearing_noise, c.range_noise));
            let pose = refine(pose_from(&pairs), &measured, sb, sr);
            let mut st = Step {
                events: vec!["robot_re_initialized"],
                values: vec![Value::Pose(pose)],
                ..Step::default()
            };
            st.odometry_reset = Some(pose);
            st.note = Some(format!("{} landmarks", pairs.len()));
            return st;
        }
        self.elapsed += dt;
        let limit = if self.scan {
            self.timeout
                .max(2.0 * std::f64::consts::PI / self.turn_rate)
        } else {
            self.timeout
        };
        if self.elapsed >= limit {
            self.running = false;
            return Step {
                events: vec!["unable_to_localize"],
                note: Some(format!("{} known landmarks in view", pairs.len())),
                cause: Some(Cause::TooFewLandmarks),
                command: self.scan.then_some(Command::STOP),
                ..Step::default()
            };
        }
        if self.scan {
            return Step::drive(Command::new(0.0, self.turn_rate));
        }
        Step::default()
    }
    fn stop(&mut self) {
        self.running = false;
    }
}

/// `LookFor(target)` (and `Locate(landmark)`): turns in place (`turn_rate`, default 0.4
/// rad/s) until the camera reads the landmark `target` (or any landmark for `"any"`):
/// `target_found` (`landmark_located`), returning `[name, position]` (position in the
/// odometry frame). `target_not_found` (`landmark_not_found`) after a full turn or `timeout`
/// (default 30 s).
#[derive(Clone, Debug, PartialEq)]
pub struct LookFor {
    locate: bool,
    target: Option<String>,
    turn_rate: f64,
    timeout: f64,
    turned: f64,
    elapsed: f64,
    running: bool,
}

impl Default for LookFor {
    fn default() -> Self {
        LookFor::new()
    }
}

impl LookFor {
    /// The LookFor process.
    pub fn new() -> LookFor {
        LookFor {
            locate: false,
            target: None,
            turn_rate: 0.4,
            timeout: 30.0,
            turned: 0.0,
            elapsed: 0.0,
            running: false,
        }
    }
    /// The Locate process (same strategy, the prelude's Locate events).
    pub fn locate() -> LookFor {
        LookFor {
            locate: true,
            ..LookFor::new()
        }
    }
}

impl Behaviour for LookFor {
    fn name(&self) -> &'static str {
        if self.locate {
            "Locate"
        } else {
            "LookFor"
        }
    }
    fn start(&mut self, p: &Params) -> Result<(), BehaviourError> {
        let key = if self.locate { "landmark" } else { "target" };
        self.target = match p.get(key, 0) {
            None | Some(Value::None) => None,
            Some(Value::Text(t)) if t == "any" => None,
            Some(Value::Text(t)) => Some(t.clone()),
            Some(v) => {
                return Err(BehaviourError::bad_parameter(
                    self.name(),
                    key,
                    format!("expected a landmark name, got {v}"),
                ))
            }
        };
        self.turn_rate = p.number(self.name(), "turn_rate", 0.4)?;
        self.timeout = p.number(self.name(), "timeout", 30.0)?;
        self.turned = 0.0;
        self.elapsed = 0.0;
        self.running = true;
        Ok(())
    }
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step {
        if !self.running {
            return Step::default();
        }
        let (found, missed) = if self.locate {
            ("landmark_located", "landmark_not_found")
        } else {
            ("target_found", "target_not_found")
        };
        let hit = obs
            .frame
            .landmarks
            .iter()
            .find(|s| self.target.as_ref().is_none_or(|t| *t == s.name));
        if let Some(s) = hit {
            self.running = false;
            let at = obs.odom().to_world(Vec2::from_angle(s.bearing) * s.range);
            return Step::terminal(found)
                .with_values(vec![Value::Text(s.name.clone()), Value::Point(at)]);
        }
        self.turned += obs.frame.turn_rate.abs() * dt;
        self.elapsed += dt;
        if self.turned >= std::f64::consts::TAU || self.elapsed >= self.timeout {
            self.running = false;
            return Step::terminal(missed).with_cause(Cause::NotFound);
        }
        Step::drive(Command::new(0.0, self.turn_rate))
    }
    fn stop(&mut self) {
        self.running = false;
    }
}

/// `Track(target)`: keeps the landmark `target` centred in the camera by turning; reports
/// `target_lost` when it has not been seen for `lost_time` (default 1 s).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Track {
    target: String,
    lost_time: f64,
    unseen: f64,
    running: bool,
}

impl Behaviour for Track {
    fn name(&self) -> &'static str {
        "Track"
    }
    fn start(&mut self, p: &Params) -> Result<(), BehaviourError> {
        self.target = match p.get("target", 0) {
            Some(Value::Text(t)) => t.clone(),
            // LookFor returns [name, position]; a binder may pass the whole list.
            Some(Value::List(xs)) if matches!(xs.first(), Some(Value::Text(_))) => {
                xs[0].as_text().unwrap_or_default().to_string()
            }
            other => {
                return Err(BehaviourError::bad_parameter(
                    "Track",
                    "target",
                    format!(
                        "expected a landmark name, got {}",
                        other.cloned().unwrap_or(Value::None)
                    ),
                ))
            }
        };
        self.lost_time = p.number("Track", "lost_time", 1.0)?;
        self.unseen = 0.0;
        self.running = true;
        Ok(())
    }
    fn step(&mut self, obs: &Observation<'_>, dt: f64) -> Step {
        if !self.running {
            return Step::default();
        }
        match obs.frame.landmarks.iter().find(|s| s.name == self.target) {
            Some(s) => {
                self.unseen = 0.0;
                let w = (2.0 * s.bearing).clamp(
                    -obs.platform.drive.max_turn_rate,
                    obs.platform.drive.max_turn_rate,
                );
                Step::drive(Command::new(0.0, w))
            }
            None => {
                self.unseen += dt;
                if self.unseen > self.lost_time {
                    self.running = false;
                    return Step::terminal("target_lost").with_cause(Cause::TargetLost);
                }
                Step::drive(Command::STOP)
            }
        }
    }
    fn stop(&mut self) {
        self.running = false;
    }
}
