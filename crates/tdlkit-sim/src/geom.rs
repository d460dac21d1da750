//! Planar geometry in the world frame: points, poses, segments, circles, polygons and the
//! ray casts and distances the robots and sensors need.
//!
//! Units are metres and radians. Frames follow REP-103: `x` forward, `y` left, angles
//! counter-clockwise from `+x`. Every function here is `O(1)` except where a `# Complexity`
//! section says otherwise.

use std::ops::{Add, AddAssign, Mul, Neg, Sub};

/// A point or a vector in the plane, in metres.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Vec2 {
    /// Forward (world: east) coordinate, metres.
    pub x: f64,
    /// Left (world: north) coordinate, metres.
    pub y: f64,
}

impl Vec2 {
    /// The origin.
    pub const ZERO: Vec2 = Vec2 { x: 0.0, y: 0.0 };

    /// A point from its coordinates.
    pub const fn new(x: f64, y: f64) -> Vec2 {
        Vec2 { x, y }
    }

    /// The unit vector at angle `a` (radians, counter-clockwise from `+x`).
    pub fn from_angle(a: f64) -> Vec2 {
        let (s, c) = a.sin_cos();
        Vec2 { x: c, y: s }
    }

    /// Dot product.
    pub fn dot(self, o: Vec2) -> f64 {
        self.x * o.x + self.y * o.y
    }

    /// The `z` component of the cross product (positive when `o` is to the left of `self`).
    pub fn cross(self, o: Vec2) -> f64 {
        self.x * o.y - self.y * o.x
    }

    /// Squared length.
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }

    /// Length.
    pub fn norm(self) -> f64 {
        self.norm2().sqrt()
    }

    /// This vector scaled to length 1, or zero if it is zero.
    pub fn normalized(self) -> Vec2 {
        let n = self.norm();
        if n > 0.0 {
            self * (1.0 / n)
        } else {
            Vec2::ZERO
        }
    }

    /// The vector rotated by a quarter turn counter-clockwise.
    pub fn perp(self) -> Vec2 {
        Vec2 {
            x: -self.y,
            y: self.x,
        }
    }

    /// The vector rotated by `a` radians counter-clockwise.
    pub fn rotated(self, a: f64) -> Vec2 {
        let (s, c) = a.sin_cos();
        Vec2 {
            x: c * self.x - s * self.y,
            y: s * self.x + c * self.y,
        }
    }

    /// Angle of the vector (radians, in `(-π, π]`).
    pub fn angle(self) -> f64 {
        self.y.atan2(self.x)
    }

    /// Distance to another point.
    pub fn dist(self, o: Vec2) -> f64 {
        (self - o).norm()
    }
}

impl Add for Vec2 {
    type Output = Vec2;
    fn add(self, o: Vec2) -> Vec2 {
        Vec2 {
            x: self.x + o.x,
            y: self.y + o.y,
        }
    }
}

impl AddAssign for Vec2 {
    fn add_assign(&mut self, o: Vec2) {
        self.x += o.x;
        self.y += o.y;
    }
}

impl Sub for Vec2 {
    type Output = Vec2;
    fn sub(self, o: Vec2) -> Vec2 {
        Vec2 {
            x: self.x - o.x,
            y: self.y - o.y,
        }
    }
}

impl Mul<f64> for Vec2 {
    type Output = Vec2;
    fn mul(self, k: f64) -> Vec2 {
        Vec2 {
            x: self.x * k,
            y: self.y * k,
        }
    }
}

impl Neg for Vec2 {
    type Output = Vec2;
    fn neg(self) -> Vec2 {
        Vec2 {
            x: -self.x,
            y: -self.y,
        }
    }
}

/// A planar pose: position in metres and heading `theta` in radians (counter-clockwise from
/// the world `+x` axis).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Pose {
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Radians, counter-clockwise; kept in `(-π, π]` by the simulator.
    pub theta: f64,
}

impl Pose {
    /// A pose from its components.
    pub const fn new(x: f64, y: f64, theta: f64) -> Pose {
        Pose { x, y, theta }
    }

    /// The position part.
    pub fn position(&self) -> Vec2 {
        Vec2 {
            x: self.x,
            y: self.y,
        }
    }

    /// The unit heading vector.
    pub fn heading(&self) -> Vec2 {
        Vec2::from_angle(self.theta)
    }

    /// Maps a point given in this pose's frame to the parent frame.
    pub fn to_world(&self, local: Vec2) -> Vec2 {
        self.position() + local.rotated(self.theta)
    }

    /// Maps a point of the parent frame into this pose's frame.
    pub fn to_local(&self, world: Vec2) -> Vec2 {
        (world - self.position()).rotated(-self.theta)
    }

    /// The pose `local`, given in this pose's frame, expressed in the parent frame.
    pub fn compose(&self, local: &Pose) -> Pose {
        let p = self.to_world(local.position());
        Pose {
            x: p.x,
            y: p.y,
            theta: wrap_angle(self.theta + local.theta),
        }
    }
}

/// Wraps an angle into `(-π, π]`.
pub fn wrap_angle(a: f64) -> f64 {
    use std::f64::consts::PI;
    if a > -PI && a <= PI {
        return a;
    }
    let mut r = a.rem_euclid(2.0 * PI);
    if r > PI {
        r -= 2.0 * PI;
    }
    r
}

/// A line segment from `a` to `b`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Segment {
    /// First end point.
    pub a: Vec2,
    /// Second end point.
    pub b: Vec2,
}

impl Segment {
    /// A segment between two points.
    pub const fn new(a: Vec2, b: Vec2) -> Segment {
        Segment { a, b }
    }

    /// Length in metres.
    pub fn length(&self) -> f64 {
        self.a.dist(self.b)
    }

    /// Parameter `t ∈ [0, 1]` of the point of the segment closest to `p`.
    pub fn closest_t(&self, p: Vec2) -> f64 {
        let d = self.b - self.a;
        let l2 = d.norm2();
        if l2 <= 0.0 {
            return 0.0;
        }
        ((p - self.a).dot(d) / l2).clamp(0.0, 1.0)
    }

    /// The point of the segment at parameter `t`.
    pub fn at(&self, t: f64) -> Vec2 {
        self.a + (self.b - self.a) * t
    }

    /// The point of the segment closest to `p`.
    pub fn closest_point(&self, p: Vec2) -> Vec2 {
        self.at(self.closest_t(p))
    }

    /// Distance from `p` to the segment.
    pub fn distance(&self, p: Vec2) -> f64 {
        self.closest_point(p).dist(p)
    }

    /// Whether this segment properly crosses `o` (touching end points count).
    pub fn intersects(&self, o: &Segment) -> bool {
        let d1 = (self.b - self.a).cross(o.a - self.a);
        let d2 = (self.b - self.a).cross(o.b - self.a);
        let d3 = (o.b - o.a).cross(self.a - o.a);
        let d4 = (o.b - o.a).cross(self.b - o.a);
        (d1 * d2 <= 0.0) && (d3 * d4 <= 0.0) && !(d1 == 0.0 && d2 == 0.0)
    }
}

/// A circle (round obstacle, pillar, door post, robot footprint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    /// Centre.
    pub c: Vec2,
    /// Radius in metres.
    pub r: f64,
}

/// Distance along the unit ray `o + t·d` (`t ≥ 0`) to the segment, if it is hit.
pub fn ray_segment(o: Vec2, d: Vec2, s: &Segment) -> Option<f64> {
    let e = s.b - s.a;
    let den = d.cross(e);
    if den.abs() < 1e-12 {
        return None;
    }
    let w = s.a - o;
    let t = w.cross(e) / den;
    let u = w.cross(d) / den;
    if t >= 0.0 && (0.0..=1.0).contains(&u) {
        Some(t)
    } else {
        None
    }
}

/// Distance along the unit ray `o + t·d` (`t ≥ 0`) to the circle's boundary, if it is hit
/// from outside. A ray starting inside the circle hits at `t = 0`.
pub fn ray_circle(o: Vec2, d: Vec2, c: &Circle) -> Option<f64> {
    let m = o - c.c;
    let b = m.dot(d);
    let cc = m.norm2() - c.r * c.r;
    if cc <= 0.0 {
        return Some(0.0);
    }
    if b > 0.0 {
        return None;
    }
    let disc = b * b - cc;
    if disc < 0.0 {
        return None;
    }
    Some(-b - disc.sqrt())
}

/// Whether `p` lies inside the simple polygon `poly` (even–odd rule).
///
/// # Complexity
///
/// `O(n)`, `n ~ poly.len()`.
pub fn point_in_polygon(p: Vec2, poly: &[Vec2]) -> bool {
    let mut inside = false;
    let n = poly.len();
    let mut j = n.wrapping_sub(1);
    for i in 0..n {
        let (a, b) = (poly[i], poly[j]);
        if (a.y > p.y) != (b.y > p.y) && p.x < (b.x - a.x) * (p.y - a.y) / (b.y - a.y) + a.x {
            inside = !inside;
        }
        j = i;
    }
    inside
}

/// An axis-aligned box, used for the world's bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower-left corner.
    pub min: Vec2,
    /// Upper-right corner.
    pub max: Vec2,
}

impl Aabb {
    /// The empty box (grows with [`Aabb::include`]).
    pub const EMPTY: Aabb = Aabb {
        min: Vec2 {
            x: f64::INFINITY,
            y: f64::INFINITY,
        },
        max: Vec2 {
            x: f64::NEG_INFINITY,
            y: f64::NEG_INFINITY,
        },
    };

    /// Grows the box to contain `p`.
    pub fn include(&mut self, p: Vec2) {
        self.min.x = self.min.x.min(p.x);
        self.min.y = self.min.y.min(p.y);
        self.max.x = self.max.x.max(p.x);
        self.max.y = self.max.y.max(p.y);
    }

    /// Whether `p` lies in the closed box.
    pub fn contains(&self, p: Vec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// Whether the box contains nothing.
    pub fn is_empty(&self) -> bool {
        self.min.x > self.max.x || self.min.y > self.max.y
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn wrap_angle_keeps_half_open_interval() {
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-9);
        assert!((wrap_angle(2.5 * PI) - 0.5 * PI).abs() < 1e-9);
        assert!((wrap_angle(-2.5 * PI) + 0.5 * PI).abs() < 1e-9);
    }

    #[test]
    fn pose_round_trips_points() {
        let p = Pose::new(1.0, 2.0, 0.7);
        let q = Vec2::new(-3.0, 0.5);
        let back = p.to_local(p.to_world(q));
        assert!(back.dist(q) < 1e-12);
        assert!(
            Pose::new(0.0, 0.0, PI / 2.0)
                .to_world(Vec2::new(1.0, 0.0))
                .dist(Vec2::new(0.0, 1.0))
                < 1e-12
        );
    }

    #[test]
    fn ray_casts_hit_the_near_side() {
        let s = Segment::new(Vec2::new(2.0, -1.0), Vec2::new(2.0, 1.0));
        assert_eq!(ray_segment(Vec2::ZERO, Vec2::new(1.0, 0.0), &s), Some(2.0));
        assert_eq!(ray_segment(Vec2::ZERO, Vec2::new(-1.0, 0.0), &s), None);
        let c = Circle {
            c: Vec2::new(3.0, 0.0),
            r: 1.0,
        };
        assert!((ray_circle(Vec2::ZERO, Vec2::new(1.0, 0.0), &c).unwrap() - 2.0).abs() < 1e-12);
        assert_eq!(ray_circle(Vec2::ZERO, Vec2::new(0.0, 1.0), &c), None);
    }

    #[test]
    fn polygon_contains_interior_points_only() {
        let sq = [
            Vec2::new(0.0, 0.0),
            Vec2::new(1.0, 0.0),
            Vec2::new(1.0, 1.0),
            Vec2::new(0.0, 1.0),
        ];
        assert!(point_in_polygon(Vec2::new(0.5, 0.5), &sq));
        assert!(!point_in_polygon(Vec2::new(1.5, 0.5), &sq));
    }
}
