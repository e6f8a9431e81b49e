//! Collision tests independent of any octree: the character's box swept
//! along a segment against the triangles (an exact separating-axis test on
//! the Minkowski sum), a bounding volume hierarchy of the scene's
//! triangles that finds the candidates ([`TriangleBvh`], with `obvhs`),
//! and (inside the crate) the predicates surface planning moves and checks
//! with. [`first_collision`] tries every triangle: the oracle the BVH is
//! tested against.
//!
//! A public module below the crate root's facade: for checking a path of
//! your own against a scene ([`TriangleBvh::first_collision`]).

mod bvh;
mod predicates;
mod swept_box;

pub use bvh::TriangleBvh;
pub(crate) use predicates::{closest_on_triangle, segment_crosses, shortest_via_segment};
pub use swept_box::{first_collision, swept_box_meets_triangle};
