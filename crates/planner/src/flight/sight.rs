//! Line of sight through the free leaves of a flight model.

use glam::{DVec3, Vec3};

use super::FlightModel;

impl FlightModel {
    /// Whether the straight segment stays in the closure of the free
    /// leaves: it may touch a blocked leaf at a point, or run along one of
    /// its faces or edges where the leaf across is free, but never enter
    /// its interior.
    #[must_use]
    pub fn line_of_sight(&self, a: Vec3, b: Vec3) -> bool {
        self.sight_from(None, a, b)
    }

    /// [`FlightModel::line_of_sight`], the walk starting from free leaf
    /// `from` of the graph (its index) when that is known.
    pub(super) fn sight_from(&self, from: Option<u32>, a: Vec3, b: Vec3) -> bool {
        let (ad, bd) = (a.as_dvec3(), b.as_dvec3());
        let root = self.tree.root();
        let finest = root.cell_size(self.tree.depth());
        // Stretches shorter than this (a length, not a parameter: a long
        // segment's 1e-9 of its length can clip a corner) only touch.
        let tol = finest * 1e-9;
        let length = ad.distance(bd);
        self.walk(from, a, b, |c| {
            if c.leaf.is_empty() || (c.t_exit - c.t_enter) * length <= tol {
                return true;
            }
            // A stretch inside a blocked leaf's closed cube: allowed only
            // when it lies on the cube's boundary (its midpoint does, so by
            // convexity all of it does) and the leaves just outside, along
            // the same stretch, are free.
            let (p, q) = (ad.lerp(bd, c.t_enter), ad.lerp(bd, c.t_exit));
            let m = 0.5 * (p + q);
            let (lo, hi) = self.bounds(c.leaf.key);
            let mut out = DVec3::ZERO;
            for i in 0..3 {
                if (m[i] - lo[i]).abs() <= tol {
                    out[i] = -1.0;
                } else if (hi[i] - m[i]).abs() <= tol {
                    out[i] = 1.0;
                }
            }
            if out == DVec3::ZERO {
                return false;
            }
            let nudge = out * (finest * 1e-3);
            let stretch = p.distance(q);
            let (p, q) = ((p + nudge).as_vec3(), (q + nudge).as_vec3());
            root.contains(p)
                && root.contains(q)
                && self.walk(None, p, q, |d| {
                    d.leaf.is_empty() || (d.t_exit - d.t_enter) * stretch <= tol
                })
        })
    }

    /// The leaves the segment `a..b` passes through, in order, until
    /// `visit` says stop: through the free-leaf graph when there is one
    /// (from leaf `from`, if known), else by look-ups.
    fn walk(
        &self,
        from: Option<u32>,
        a: Vec3,
        b: Vec3,
        visit: impl FnMut(octree_core::octree::Crossing) -> bool,
    ) -> bool {
        match &self.graph {
            Some(graph) => self.tree.walk_segment_in(graph, from, a, b, visit),
            None => self.tree.walk_segment(a, b, visit),
        }
    }
}
