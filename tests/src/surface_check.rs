//! An independent checker for walkers' and crawlers' surface paths, and a
//! lattice oracle built on it.
//!
//! [`Checker`] recomputes every rule from the profile's raw numbers
//! ([`Character`]: role, size, radius, `max_step`, `max_slope_rad`,
//! `forbidden`) and the scene's triangles. It reads nothing of the
//! planner's `SurfaceModel` (no allowed flags, normals, body sizes or link
//! reaches). Its geometry is its own (point–triangle and segment–segment
//! distances, the strict segment–triangle crossing, triangle–triangle
//! intersection, the glob matcher) except two calls into the planner:
//! `TriangleBvh::first_collision`, the swept-box test (tested on its own
//! elsewhere), and `TriangleBvh::any_in_box`, used only to list candidate
//! triangles near a query box.
//!
//! The numbers, with `tol` the scene's tolerance (`Scene::eps`, 1e-5 x the
//! bounds' diagonal: "touching" in DESIGN.md section 6):
//!
//! * A waypoint is on its face when its distance to the triangle is at most
//!   `2 tol`: a point where two faces touch (a contact, found with gaps up
//!   to `tol`) may be `tol` from either, plus the `f32` rounding of the
//!   waypoint (about 1e-7 x its coordinates).
//! * A face is open to the character when its object's name matches no
//!   forbidden pattern ([`glob`], `*` and `?`) and, for walkers, the angle
//!   of its normal (from its vertices, in `f64`) with +Y is at most
//!   `max_slope_rad + 1e-4` rad. The 1e-4 rad covers the `f32` vertices
//!   (1e-6 m over a 0.5 m edge is 2e-6 rad), not a wrong limit.
//! * A move that is not a link runs on the face it claims: both ends on
//!   that face (a triangle is convex, so the segment is on it too).
//! * A walker's link rises at most `max_step` and reaches across at most
//!   its half footprint `m` (below); a crawler's link is at most `max_step`
//!   long (the profile's "highest step between faces or objects"); each
//!   plus `tol`.
//! * [`Checker::touching_forbidden`], apart: no move comes within `tol` of
//!   a forbidden object's triangle (DESIGN.md: a path "never touches a
//!   forbidden object"); the planner's paths do, at a bank's edge.
//! * The body is inside no closed object (one whose every edge has two of
//!   its triangles) at any waypoint or at points along each move (every
//!   smallest edge of the profile): a ray from the walker's box centre, or
//!   from the crawler's feet (`8 tol` along the sum of the normals of all
//!   faces within `2 tol`), crosses its triangles an even number of
//!   times. Terrain running on through a hill, a ridge or a buried trunk
//!   is covered by them; the swept tests below only see faces.
//! * Walker body: an upright box with a square footprint of half side
//!   `m = radius`, else `max(width, length) / 2` (it holds the footprint
//!   facing along x or z), from `lift + 4 tol` to the profile's height
//!   above the waypoint, swept along each move with `first_collision`
//!   (which shrinks it by `tol`). `lift = max(max_step, tan(max_slope) m
//!   sqrt 2)`: walkable ground under the footprint rises at most
//!   `tan(max_slope)` per metre out to the footprint's corner (`m sqrt 2`
//!   away), a step at most `max_step`, so neither is a wall. The `4 tol`
//!   is the planner's own margin (`Body::new`): its paths are pulled taut
//!   until its box touches steep faces, so they graze them by up to `4 tol`
//!   below `lift` ([`Checker::with_lift_slack`] sets it; a finding reported
//!   with the tests). Below the box, the body's centre column, from `8 tol`
//!   to the profile's height above the foot, at every waypoint and every
//!   `m / 2` along each move, crosses no ceiling (a triangle seen from its
//!   front, below) strictly (its interior shrunk by `tol`, so the column
//!   at a riser's foot may touch the step's edge): a ceiling lower than
//!   `lift` is invisible to the lifted box. A face crossed from behind
//!   covers the ground, as where a road's edge runs into a hill: a step.
//! * Crawler body: the paper's marker segments, feet, middle and head at
//!   `8 tol`, `height / 2` and `height` along the face's normal, swept
//!   along each move; none may strictly cross a triangle (ends more than
//!   `tol` on either side of its plane, crossing point inside it grown by
//!   `tol`, so a crossing through an edge between two faces counts). The
//!   feet stand, at each waypoint, along the normalised sum of the normals
//!   of the faces of the moves into and out of it: where a path turns from
//!   the ground onto a wall its feet are then off both surfaces, and a move
//!   on down the wall's buried part crosses the ground. `8 tol` keeps them
//!   `2 tol` off a face folded up to 150 degrees from the next.
//! * The path's `length` is the sum of its segments within `1e-6` of it.
//!
//! [`lattice_path`] is an upper-bound oracle on the checker: Dijkstra over
//! points on the allowed faces whose every move passes
//! [`Checker::check_move`].

use std::collections::HashMap;
use std::sync::Arc;

use glam::{DVec3, Vec3};
use octree_core::Scene;
use planner::Answer as SurfacePath;
use planner::collide::TriangleBvh;
use planner::{Character, Role};

mod geometry;
mod lattice;

pub use geometry::{
    crosses_strictly, glob, point_triangle_distance, segment_triangle_distance,
    triangle_intersection,
};
pub use lattice::{LatticePath, lattice_path};

/// Why a path fails the checker. `segment` `i` is the move from waypoint
/// `i - 1` to waypoint `i` (the move that `faces[i]` and `links[i]`
/// describe).
#[derive(Clone, Debug, PartialEq)]
pub enum PathError {
    /// No waypoints, or `waypoints`, `faces` and `links` differ in length,
    /// or the first waypoint is marked as reached by a link.
    Malformed {
        /// Waypoints.
        waypoints: usize,
        /// Faces.
        faces: usize,
        /// Link flags.
        links: usize,
    },
    /// A face index outside the scene.
    NoSuchFace {
        /// Waypoint.
        waypoint: usize,
        /// The face.
        face: u32,
    },
    /// A face of zero area.
    Degenerate {
        /// Waypoint.
        waypoint: usize,
        /// The face.
        face: u32,
    },
    /// A waypoint farther than the tolerance from its face.
    OffFace {
        /// Waypoint.
        waypoint: usize,
        /// The face.
        face: u32,
        /// Metres.
        distance: f64,
    },
    /// A face of a forbidden object.
    Forbidden {
        /// Waypoint.
        waypoint: usize,
        /// The face.
        face: u32,
        /// Its object.
        object: String,
        /// The first pattern that matches it.
        pattern: String,
    },
    /// A walker on a face steeper than its limit.
    TooSteep {
        /// Waypoint.
        waypoint: usize,
        /// The face.
        face: u32,
        /// The face's slope, degrees.
        slope_deg: f64,
        /// The limit, degrees.
        max_deg: f64,
    },
    /// A waypoint inside a closed object.
    InsideSolid {
        /// Waypoint.
        waypoint: usize,
        /// The object.
        object: String,
    },
    /// A point along a move inside a closed object.
    ThroughSolid {
        /// Segment.
        segment: usize,
        /// The object.
        object: String,
    },
    /// A move (not a link) whose start is not on the face it claims.
    LeavesFace {
        /// Segment.
        segment: usize,
        /// The claimed face.
        face: u32,
        /// Metres from it.
        distance: f64,
    },
    /// A walker's link that rises more than `max_step`.
    LinkTooHigh {
        /// Segment.
        segment: usize,
        /// Metres up or down.
        rise: f64,
        /// The profile's step.
        max_step: f64,
    },
    /// A link longer than its reach (walkers: across, crawlers: in all).
    LinkTooLong {
        /// Segment.
        segment: usize,
        /// Metres.
        length: f64,
        /// The reach.
        reach: f64,
    },
    /// A move within the tolerance of a forbidden object's triangle.
    TouchesForbidden {
        /// Segment.
        segment: usize,
        /// The triangle.
        triangle: u32,
        /// Its object.
        object: String,
    },
    /// The walker's swept box meets a triangle.
    BodyCollision {
        /// Segment.
        segment: usize,
        /// The triangle.
        triangle: u32,
    },
    /// The walker's centre column crosses a triangle (a ceiling).
    Headroom {
        /// Segment.
        segment: usize,
        /// The triangle.
        triangle: u32,
    },
    /// A crawler's marker segment crosses a triangle.
    MarkerCrossing {
        /// Segment.
        segment: usize,
        /// 0 feet, 1 middle, 2 head.
        marker: usize,
        /// The triangle.
        triangle: u32,
    },
    /// `length` is missing or is not the sum of the segments.
    LengthMismatch {
        /// The path's length.
        claimed: Option<f64>,
        /// The sum of its segments.
        sum: f64,
    },
}

/// The body and limits the checker derives from a profile (metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Derived {
    /// Touching tolerance (the scene's eps).
    pub tol: f64,
    /// On-face tolerance (twice the scene's eps).
    pub on_face: f64,
    /// Walkers: half side of the square footprint (unused for crawlers).
    pub half_foot: f64,
    /// Walkers: `max(max_step, tan(max_slope) m sqrt 2)`.
    pub lift: f64,
    /// Walkers: what the swept box's bottom adds to `lift` (4 `tol`).
    pub lift_slack: f64,
    /// The profile's height: the top of the walker's box and column, the
    /// crawler's head.
    pub top: f64,
    /// Feet marker (crawlers) and column bottom (walkers): `8 tol`.
    pub feet: f64,
    /// The profile's smallest edge: the spacing of the inside tests along
    /// a move.
    pub smallest: f64,
    /// Walkers: a link's largest rise.
    pub link_rise: f64,
    /// A link's largest reach (walkers: across; crawlers: length).
    pub link_reach: f64,
}

/// The checker for one character on one scene.
pub struct Checker {
    scene: Arc<Scene>,
    character: Character,
    bvh: TriangleBvh,
    derived: Derived,
    /// Unit normals from the vertices (`f64`), zero for degenerate faces.
    normal: Vec<DVec3>,
    /// Per object: the first forbidden pattern that matches its name.
    forbidden: Vec<Option<usize>>,
    /// Per object: whether its triangles close up (every edge twice).
    closed: Vec<bool>,
}

impl Checker {
    /// The checker of `character` (a walker or crawler) on `scene`.
    ///
    /// # Panics
    /// For a flying character.
    #[must_use]
    pub fn new(scene: &Arc<Scene>, character: &Character) -> Self {
        assert!(
            character.role != Role::Fly,
            "{} flies: the surface checker is for walkers and crawlers",
            character.name
        );
        let tol = f64::from(scene.eps());
        let s = character.size.as_dvec3();
        let walker = character.role == Role::Walk;
        let half_foot = character.radius.map_or(0.5 * s.x.max(s.z), f64::from);
        let slope = f64::from(character.max_slope_rad);
        let step = f64::from(character.max_step);
        let derived = Derived {
            tol,
            on_face: 2.0 * tol,
            half_foot,
            lift: if walker {
                step.max(slope.tan() * half_foot * std::f64::consts::SQRT_2)
            } else {
                0.0
            },
            lift_slack: if walker { 4.0 * tol } else { 0.0 },
            top: s.y,
            feet: 8.0 * tol,
            smallest: s.min_element(),
            link_rise: if walker { step } else { f64::INFINITY },
            link_reach: if walker { half_foot } else { step },
        };
        let normal = (0..scene.triangles().len())
            .map(|t| {
                let [a, b, c] = scene.triangle(t).map(Vec3::as_dvec3);
                (b - a).cross(c - a).normalize_or_zero()
            })
            .collect();
        let forbidden = scene
            .objects()
            .iter()
            .map(|o| character.forbidden.iter().position(|p| glob(p, &o.name)))
            .collect();
        // Edges by their ends' bits, counted per object.
        let mut edges: HashMap<(usize, [u32; 3], [u32; 3]), u32> = HashMap::new();
        for t in 0..scene.triangles().len() {
            let o = scene.triangle_objects()[t].index();
            let v = scene.triangle(t).map(key);
            for k in 0..3 {
                let (a, b) = (v[k], v[(k + 1) % 3]);
                *edges.entry((o, a.min(b), a.max(b))).or_default() += 1;
            }
        }
        let mut closed: Vec<bool> = scene
            .objects()
            .iter()
            .map(|o| o.triangle_count > 0)
            .collect();
        for (&(o, _, _), &n) in &edges {
            if n != 2 {
                closed[o] = false;
            }
        }
        Self {
            scene: Arc::clone(scene),
            character: character.clone(),
            bvh: TriangleBvh::new(scene),
            derived,
            normal,
            forbidden,
            closed,
        }
    }

    /// The same checker with the walker's box bottom at `lift + slack`
    /// (`0` for the strict derived body).
    #[must_use]
    pub fn with_lift_slack(mut self, slack: f64) -> Self {
        self.derived.lift_slack = slack;
        self
    }

    /// The derived body and limits.
    #[must_use]
    pub fn derived(&self) -> Derived {
        self.derived
    }

    /// The scene.
    #[must_use]
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The unit normal of face `t` (zero when degenerate).
    #[must_use]
    pub fn normal(&self, t: u32) -> DVec3 {
        self.normal[t as usize]
    }

    /// The slope of face `t`: the angle of its normal with +Y, radians.
    #[must_use]
    pub fn slope(&self, t: u32) -> f64 {
        self.normal[t as usize].y.clamp(-1.0, 1.0).acos()
    }

    /// The object name of face `t`.
    #[must_use]
    pub fn object(&self, t: u32) -> &str {
        &self.scene.objects()[self.scene.triangle_objects()[t as usize].index()].name
    }

    /// Whether object `index` is closed (every edge shared by two of its
    /// triangles).
    #[must_use]
    pub fn closed(&self, index: usize) -> bool {
        self.closed[index]
    }

    fn triangle(&self, t: u32) -> [DVec3; 3] {
        self.scene.triangle(t as usize).map(Vec3::as_dvec3)
    }

    fn forbidden_face(&self, t: u32) -> Option<usize> {
        self.forbidden[self.scene.triangle_objects()[t as usize].index()]
    }

    /// Why waypoint `waypoint` may not stand on `face`, if it may not.
    #[must_use]
    pub fn face_error(&self, waypoint: usize, face: u32) -> Option<PathError> {
        if face as usize >= self.normal.len() {
            return Some(PathError::NoSuchFace { waypoint, face });
        }
        if self.normal[face as usize] == DVec3::ZERO {
            return Some(PathError::Degenerate { waypoint, face });
        }
        if let Some(k) = self.forbidden_face(face) {
            return Some(PathError::Forbidden {
                waypoint,
                face,
                object: self.object(face).to_owned(),
                pattern: self.character.forbidden[k].clone(),
            });
        }
        let max = f64::from(self.character.max_slope_rad);
        if self.character.role == Role::Walk && self.slope(face) > max + 1e-4 {
            return Some(PathError::TooSteep {
                waypoint,
                face,
                slope_deg: self.slope(face).to_degrees(),
                max_deg: max.to_degrees(),
            });
        }
        None
    }

    /// Whether the character may stand on `face`.
    #[must_use]
    pub fn allowed(&self, face: u32) -> bool {
        self.face_error(0, face).is_none()
    }

    /// The distance from `p` to face `t`.
    #[must_use]
    pub fn distance_to_face(&self, p: Vec3, t: u32) -> f64 {
        point_triangle_distance(p.as_dvec3(), self.triangle(t))
    }

    /// The normalised sum of the normals of `faces`: the direction a
    /// crawler's feet and a ray out of the surface leave a point on all of
    /// them; the first face's normal when they cancel.
    #[must_use]
    pub fn off_surface(&self, faces: &[u32]) -> DVec3 {
        let sum: DVec3 = faces.iter().map(|&f| self.normal[f as usize]).sum();
        if sum.length() > 1e-6 {
            sum.normalize()
        } else {
            faces.first().map_or(DVec3::Y, |&f| self.normal[f as usize])
        }
    }

    /// The point of the body tested for being inside a closed object, for
    /// a foot at `p` leaving the surface along `off`: a walker's box
    /// centre (a box that meets no triangle is wholly inside or outside
    /// each solid), a crawler's feet.
    fn body_point(&self, p: DVec3, off: DVec3) -> DVec3 {
        let d = self.derived;
        if self.character.role == Role::Walk {
            p + DVec3::Y * (0.5 * ((d.lift + d.lift_slack).min(d.top) + d.top))
        } else {
            p + off * d.feet
        }
    }

    /// The closed object that the body standing at `p` is inside, if any:
    /// a crawler's feet leave `p` along the sum of the normals of every
    /// face within the on-face tolerance (`hint` when none), so a point on
    /// a face of a solid (a bridge's wall met at a corner) is tested from
    /// outside it.
    fn inside_at(&self, p: DVec3, hint: DVec3) -> Option<usize> {
        let mut sum = DVec3::ZERO;
        if self.character.role == Role::Crawl {
            let r = self.derived.on_face;
            let pad = r as f32;
            self.bvh
                .any_in_box(p.as_vec3() - pad, p.as_vec3() + pad, |t| {
                    if point_triangle_distance(p, self.triangle(t)) <= r {
                        sum += self.normal[t as usize];
                    }
                    false
                });
        }
        let off = sum.try_normalize().unwrap_or(hint);
        self.inside_solid(self.body_point(p, off))
    }

    /// The closed object that `p` (a point just off the surface) is
    /// inside, if any: an odd number of crossings of its triangles by a
    /// ray from `p` up and a little aside (no axis, so it misses edges).
    #[must_use]
    pub fn inside_solid(&self, p: DVec3) -> Option<usize> {
        let dir = DVec3::new(0.0123, 1.0, 0.0371);
        let top = f64::from(self.scene.bounds().max.y) + 1.0;
        let q = p + dir * ((top - p.y).max(0.0) + 1.0);
        let mut count: HashMap<usize, u32> = HashMap::new();
        let pad = self.derived.tol as f32;
        self.bvh
            .any_in_box(p.min(q).as_vec3() - pad, p.max(q).as_vec3() + pad, |t| {
                let o = self.scene.triangle_objects()[t as usize].index();
                if self.closed[o] && crosses_strictly(p, q, self.triangle(t), 0.0, 0.0) {
                    *count.entry(o).or_default() += 1;
                }
                false
            });
        count
            .into_iter()
            .filter(|&(_, n)| n % 2 == 1)
            .map(|(o, _)| o)
            .min()
    }

    /// The nearest point within `within` of `p` on a face the character may
    /// stand on, with the face.
    #[must_use]
    pub fn snap(&self, p: Vec3, within: f32) -> Option<(Vec3, u32)> {
        let mut best: Option<(f64, u32)> = None;
        self.bvh.any_in_box(p - within, p + within, |t| {
            if self.allowed(t) {
                let d = self.distance_to_face(p, t);
                if d <= f64::from(within) && best.is_none_or(|(b, bt)| (d, t) < (b, bt)) {
                    best = Some((d, t));
                }
            }
            false
        });
        let (_, t) = best?;
        // The closest point: the foot on the plane when inside, else the
        // nearest of the edges' closest points.
        let tri = self.triangle(t);
        let n = self.normal[t as usize];
        let q = p.as_dvec3();
        let foot = q - n * n.dot(q - tri[0]);
        let inside = (0..3).all(|k| n.dot((tri[(k + 1) % 3] - tri[k]).cross(foot - tri[k])) >= 0.0);
        let point = if inside {
            foot
        } else {
            (0..3)
                .map(|k| {
                    let (a, b) = (tri[k], tri[(k + 1) % 3]);
                    let d = b - a;
                    a + d * ((q - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
                })
                .min_by(|x, y| x.distance(q).total_cmp(&y.distance(q)))
                .unwrap_or(foot)
        };
        Some((point.as_vec3(), t))
    }

    /// The lowest triangle that segment `a..b` crosses strictly, the
    /// crossing point within `grow` of it; with `front`, only triangles
    /// whose front faces `a` (the segment enters them).
    fn first_crossed(&self, a: DVec3, b: DVec3, grow: f64, front: bool) -> Option<u32> {
        let tol = self.derived.tol;
        let pad = 2.0 * tol as f32;
        let mut hit: Option<u32> = None;
        self.bvh
            .any_in_box(a.min(b).as_vec3() - pad, a.max(b).as_vec3() + pad, |t| {
                if hit.is_none_or(|u| t < u)
                    && (!front || self.normal[t as usize].dot(b - a) < 0.0)
                    && crosses_strictly(a, b, self.triangle(t), tol, grow)
                {
                    hit = Some(t);
                }
                false
            });
        hit
    }

    /// Checks one move from `a` to `b` (segment `segment`) on `face` (for
    /// a link: the face it lands on): a link's reach, else `a` on `face`;
    /// the body inside no closed object along it; the walker's swept box
    /// and centre column, or (not for links) the crawler's markers, its
    /// feet leaving `a` along `da` and `b` along `db`.
    ///
    /// # Errors
    /// The first failure.
    #[expect(clippy::too_many_arguments, reason = "one move, spelled out")]
    pub fn check_move(
        &self,
        segment: usize,
        a: Vec3,
        da: DVec3,
        b: Vec3,
        db: DVec3,
        face: u32,
        link: bool,
    ) -> Result<(), PathError> {
        let d = self.derived;
        let walker = self.character.role == Role::Walk;
        let (pa, pb) = (a.as_dvec3(), b.as_dvec3());
        if link {
            let v = pb - pa;
            if walker && v.y.abs() > d.link_rise + d.tol {
                return Err(PathError::LinkTooHigh {
                    segment,
                    rise: v.y.abs(),
                    max_step: d.link_rise,
                });
            }
            let length = if walker { v.x.hypot(v.z) } else { v.length() };
            if length > d.link_reach + d.tol {
                return Err(PathError::LinkTooLong {
                    segment,
                    length,
                    reach: d.link_reach,
                });
            }
        } else {
            let distance = self.distance_to_face(a, face);
            if distance > d.on_face {
                return Err(PathError::LeavesFace {
                    segment,
                    face,
                    distance,
                });
            }
        }
        if !link {
            // Points along the move, no farther apart than the body's
            // smallest edge, just off the face.
            let off = da.lerp(db, 0.5).normalize_or(self.normal[face as usize]);
            let count = ((pa.distance(pb) / d.smallest).ceil() as usize).max(1);
            for k in 0..count {
                let p = pa.lerp(pb, (k as f64 + 0.5) / count as f64);
                if let Some(o) = self.inside_at(p, off) {
                    return Err(PathError::ThroughSolid {
                        segment,
                        object: self.scene.objects()[o].name.clone(),
                    });
                }
            }
        }
        if walker {
            let bottom = (d.lift + d.lift_slack).min(d.top);
            let up = Vec3::Y * (0.5 * (bottom + d.top)) as f32;
            let half = DVec3::new(d.half_foot, 0.5 * (d.top - bottom), d.half_foot).as_vec3();
            if let Some((_, triangle)) = self.bvh.first_collision(&[a + up, b + up], half) {
                return Err(PathError::BodyCollision { segment, triangle });
            }
            let steps = if link {
                1
            } else {
                ((pa.distance(pb) / (0.5 * d.half_foot)).ceil() as usize).max(1)
            };
            for k in 0..=steps {
                let p = pa.lerp(pb, k as f64 / steps as f64);
                // Ceilings only (faces seen from below; one seen from
                // above covers the ground, as a hill over a road's buried
                // edge), shrunk: at a riser's foot it touches the step.
                let (lo, hi) = (p + DVec3::Y * d.feet, p + DVec3::Y * d.top);
                if let Some(triangle) = self.first_crossed(lo, hi, -d.tol, true) {
                    return Err(PathError::Headroom { segment, triangle });
                }
            }
        } else if !link {
            let n = self.normal[face as usize];
            let ends = [
                (pa + da * d.feet, pb + db * d.feet),
                (pa + n * (0.5 * d.top), pb + n * (0.5 * d.top)),
                (pa + n * d.top, pb + n * d.top),
            ];
            for (marker, &(x, y)) in ends.iter().enumerate() {
                // Grown: a crossing through an edge of two faces counts.
                if let Some(triangle) = self.first_crossed(x, y, d.tol, false) {
                    return Err(PathError::MarkerCrossing {
                        segment,
                        marker,
                        triangle,
                    });
                }
            }
        }
        Ok(())
    }

    /// The first move of `path` that comes within the tolerance of a
    /// forbidden object's triangle (DESIGN.md: a path "never touches a
    /// forbidden object"), as [`PathError::TouchesForbidden`]. Not part of
    /// [`Checker::check`]: the planner stands on the edge an allowed face
    /// shares with a forbidden one (a bank's edge at the river), which
    /// touches it; whether that is allowed is the design's to say.
    #[must_use]
    pub fn touching_forbidden(&self, path: &SurfacePath) -> Option<PathError> {
        let w = &path.waypoints;
        let tol = self.derived.tol;
        let pad = Vec3::splat(tol as f32 * 2.0);
        (0..w.len()).find_map(|i| {
            let (a, b) = (w[i.saturating_sub(1)], w[i]);
            let mut touched: Option<u32> = None;
            self.bvh.any_in_box(a.min(b) - pad, a.max(b) + pad, |t| {
                if self.forbidden_face(t).is_some()
                    && touched.is_none_or(|u| t < u)
                    && segment_triangle_distance(a.as_dvec3(), b.as_dvec3(), self.triangle(t))
                        <= tol
                {
                    touched = Some(t);
                }
                false
            });
            touched.map(|triangle| PathError::TouchesForbidden {
                segment: i,
                triangle,
                object: self.object(triangle).to_owned(),
            })
        })
    }

    /// Checks a planned path (see the module's rules).
    ///
    /// # Errors
    /// The first failure: the path's shape, then each waypoint (its face,
    /// on it, not inside a solid), then each move, then the length.
    pub fn check(&self, path: &SurfacePath) -> Result<(), PathError> {
        let (w, f, l) = (&path.waypoints, &path.faces, &path.links);
        if w.is_empty() || w.len() != f.len() || w.len() != l.len() || l[0] {
            return Err(PathError::Malformed {
                waypoints: w.len(),
                faces: f.len(),
                links: l.len(),
            });
        }
        for (i, (&p, &face)) in w.iter().zip(f).enumerate() {
            if let Some(e) = self.face_error(i, face) {
                return Err(e);
            }
            let distance = self.distance_to_face(p, face);
            if distance > self.derived.on_face {
                return Err(PathError::OffFace {
                    waypoint: i,
                    face,
                    distance,
                });
            }
        }
        // Off the surface at each waypoint: along the faces of the moves
        // into and out of it (a link's face is where it lands).
        let off: Vec<DVec3> = (0..w.len())
            .map(|i| {
                if i + 1 < w.len() && !l[i + 1] {
                    self.off_surface(&[f[i], f[i + 1]])
                } else {
                    self.off_surface(&[f[i]])
                }
            })
            .collect();
        for (i, (&p, &o)) in w.iter().zip(&off).enumerate() {
            if let Some(object) = self.inside_at(p.as_dvec3(), o) {
                return Err(PathError::InsideSolid {
                    waypoint: i,
                    object: self.scene.objects()[object].name.clone(),
                });
            }
        }
        if w.len() == 1 {
            self.check_move(0, w[0], off[0], w[0], off[0], f[0], false)?;
        }
        for i in 1..w.len() {
            self.check_move(i, w[i - 1], off[i - 1], w[i], off[i], f[i], l[i])?;
        }
        let sum: f64 = w
            .windows(2)
            .map(|p| p[0].as_dvec3().distance(p[1].as_dvec3()))
            .sum();
        match path.length {
            Some(claimed) if (claimed - sum).abs() <= 1e-6 * sum.max(1.0) => Ok(()),
            claimed => Err(PathError::LengthMismatch { claimed, sum }),
        }
    }
}

/// The bits of a point, for welding points that are the same.
fn key(p: Vec3) -> [u32; 3] {
    (p + Vec3::ZERO).to_array().map(f32::to_bits)
}
