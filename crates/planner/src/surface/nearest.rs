//! The node of some components nearest a point, where a partial path
//! ends: a k-d tree over each component's nodes where the body fits,
//! in place of a scan of every node (a third of a millisecond on
//! dungeon's 36 thousand, more than the rest of a mesh query).

use glam::Vec3;

/// Ranges of at most this many nodes are scanned, not split.
const LEAF: usize = 8;

/// The nodes where the body fits, grouped by component, each group laid
/// out as an implicit k-d tree: a range's node at its middle splits it
/// on `axis` (the axis of the range's largest extent), the nodes before
/// it not above it there and the nodes after not below.
pub(super) struct NodeTree {
    order: Vec<u32>,
    /// Component `c`'s nodes are `order[start[c]..start[c + 1]]`.
    start: Vec<u32>,
    axis: Vec<u8>,
}

impl NodeTree {
    /// The tree over the nodes at `pos` for which `valid` holds, each in
    /// its `component`.
    pub(super) fn new(pos: &[Vec3], valid: &[bool], component: &[u32]) -> Self {
        let count = component.iter().max().map_or(0, |&c| c as usize + 1);
        let mut start = vec![0u32; count + 1];
        for v in (0..pos.len()).filter(|&v| valid[v]) {
            start[component[v] as usize + 1] += 1;
        }
        for c in 0..count {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0u32; start[count] as usize];
        for v in (0..pos.len()).filter(|&v| valid[v]) {
            let c = component[v] as usize;
            order[fill[c] as usize] = v as u32;
            fill[c] += 1;
        }
        let mut tree = Self {
            axis: vec![0; order.len()],
            order,
            start,
        };
        for c in 0..count {
            tree.split(pos, tree.start[c] as usize, tree.start[c + 1] as usize);
        }
        tree
    }

    fn split(&mut self, pos: &[Vec3], lo: usize, hi: usize) {
        if hi - lo <= LEAF {
            return;
        }
        let nodes = &mut self.order[lo..hi];
        let (mut min, mut max) = (Vec3::INFINITY, Vec3::NEG_INFINITY);
        for &v in nodes.iter() {
            min = min.min(pos[v as usize]);
            max = max.max(pos[v as usize]);
        }
        let extent = max - min;
        let axis = if extent.x >= extent.y && extent.x >= extent.z {
            0
        } else if extent.y >= extent.z {
            1
        } else {
            2
        };
        let mid = (hi - lo) / 2;
        nodes.select_nth_unstable_by(mid, |&a, &b| {
            pos[a as usize][axis]
                .total_cmp(&pos[b as usize][axis])
                .then(a.cmp(&b))
        });
        self.axis[lo + mid] = axis as u8;
        self.split(pos, lo, lo + mid);
        self.split(pos, lo + mid + 1, hi);
    }

    /// The node of components `comps` nearest `p` (the least distance,
    /// then the least index), as a scan of every node would pick it.
    pub(super) fn nearest(&self, pos: &[Vec3], comps: &[u32], p: Vec3) -> Option<u32> {
        let mut best = (f32::INFINITY, u32::MAX);
        for &c in comps {
            let c = c as usize;
            if c + 1 < self.start.len() {
                self.search(
                    pos,
                    p,
                    self.start[c] as usize,
                    self.start[c + 1] as usize,
                    &mut best,
                );
            }
        }
        (best.1 != u32::MAX).then_some(best.1)
    }

    fn search(&self, pos: &[Vec3], p: Vec3, lo: usize, hi: usize, best: &mut (f32, u32)) {
        let visit = |v: u32, best: &mut (f32, u32)| {
            let d = pos[v as usize].distance(p);
            if d.total_cmp(&best.0).then(v.cmp(&best.1)).is_lt() {
                *best = (d, v);
            }
        };
        if hi - lo <= LEAF {
            for &v in &self.order[lo..hi] {
                visit(v, best);
            }
            return;
        }
        let mid = lo + (hi - lo) / 2;
        let v = self.order[mid];
        let axis = usize::from(self.axis[mid]);
        let off = p[axis] - pos[v as usize][axis];
        visit(v, best);
        let (near, far) = if off < 0.0 {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.search(pos, p, near.0, near.1, best);
        // A float distance can round below the offset on one axis: keep
        // a margin, so that ties and near-ties are still visited.
        if off.abs() <= best.0 * (1.0 + 1e-5) + f32::MIN_POSITIVE {
            self.search(pos, p, far.0, far.1, best);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The oracle: a scan of every node.
    fn scan(
        pos: &[Vec3],
        valid: &[bool],
        component: &[u32],
        comps: &[u32],
        p: Vec3,
    ) -> Option<u32> {
        (0..pos.len() as u32)
            .filter(|&v| valid[v as usize] && comps.contains(&component[v as usize]))
            .min_by(|&a, &b| {
                pos[a as usize]
                    .distance(p)
                    .total_cmp(&pos[b as usize].distance(p))
                    .then(a.cmp(&b))
            })
    }

    #[test]
    fn finds_the_node_a_scan_finds() {
        let mut units = crate::test_rng::units(1);
        let mut unit = move || units() as f32;
        for round in 0..20 {
            let n = 50 + round * 150;
            // Points on a coarse lattice (many ties) and off it.
            let pos: Vec<Vec3> = (0..n)
                .map(|i| {
                    let v = Vec3::new(unit(), unit() * 0.3, unit()) * 20.0;
                    if i % 3 == 0 { v.round() } else { v }
                })
                .collect();
            let valid: Vec<bool> = (0..n).map(|_| unit() > 0.2).collect();
            let component: Vec<u32> = (0..n).map(|_| (unit() * 4.0) as u32).collect();
            let tree = NodeTree::new(&pos, &valid, &component);
            for q in 0..200 {
                let p = if q % 4 == 0 {
                    pos[q % n]
                } else {
                    Vec3::new(unit(), unit(), unit()) * 30.0 - 5.0
                };
                let comps: &[u32] = match q % 3 {
                    0 => &[0],
                    1 => &[1, 3],
                    _ => &[2, 7],
                };
                assert_eq!(
                    tree.nearest(&pos, comps, p),
                    scan(&pos, &valid, &component, comps, p),
                    "round {round}, query {q}"
                );
            }
        }
        let tree = NodeTree::new(&[], &[], &[]);
        assert_eq!(tree.nearest(&[], &[0], Vec3::ZERO), None);
    }
}
