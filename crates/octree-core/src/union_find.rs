//! A union-find over `u32` ids in a plain slice (`parent[i] = i` to start),
//! with path halving and the smaller root kept, so every root is the first
//! member of its set whatever the order of the unions: labels ranked by
//! first member are deterministic.

/// The root of `x`'s set.
pub fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let up = parent[parent[x as usize] as usize];
        parent[x as usize] = up;
        x = up;
    }
    x
}

/// Joins the sets of `a` and `b`, keeping the smaller root.
pub fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi as usize] = lo;
    }
}

/// Each member's set as a dense label, sets numbered in order of their
/// first member, and the number of sets.
#[must_use]
pub fn dense_labels(parent: &mut [u32]) -> (Vec<u32>, usize) {
    let mut label = vec![0u32; parent.len()];
    let mut count = 0;
    for i in 0..parent.len() {
        let root = find(parent, i as u32) as usize;
        label[i] = if root == i {
            count += 1;
            (count - 1) as u32
        } else {
            label[root]
        };
    }
    (label, count)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn labels_follow_first_members_in_any_union_order() {
        for order in [[(4, 1), (2, 3), (3, 0)], [(3, 0), (4, 1), (2, 3)]] {
            let mut parent: Vec<u32> = (0..6).collect();
            for (a, b) in order {
                union(&mut parent, a, b);
            }
            assert_eq!(dense_labels(&mut parent), (vec![0, 1, 0, 0, 1, 2], 3));
        }
    }
}
