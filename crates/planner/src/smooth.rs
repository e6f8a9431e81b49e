//! Shortening a found path over a `free(a, b)` predicate, for every role:
//! greedy shortcuts, and the bisection that slides a waypoint towards a
//! target as far as its moves stay free. Flight and surface planning
//! decide what "free" means (line of sight through free leaves; a surface
//! move on a common face) and what a waypoint may slide along.

/// Greedy shortcuts, farthest first: from each kept point `i`, the
/// farthest later point `j` with `free(i, j)` (the next point is always
/// kept when no farther one is free). Returns the kept indices, the first
/// and the last among them.
pub fn shortcut_farthest(n: usize, mut free: impl FnMut(usize, usize) -> bool) -> Vec<usize> {
    if n <= 2 {
        return (0..n).collect();
    }
    let mut kept = vec![0];
    let mut i = 0;
    while i + 1 < n {
        let mut j = n - 1;
        while j > i + 1 && !free(i, j) {
            j -= 1;
        }
        kept.push(j);
        i = j;
    }
    kept
}

/// Greedy shortcuts, in order: from each kept point `i`, the later points
/// `i + 2, i + 3, ...` as long as `free(i, j)` holds for each, keeping the
/// last of them (or the next point). Cheaper than [`shortcut_farthest`]
/// when a test is expensive and long shortcuts are rare. Returns the kept
/// indices, the first and the last among them (`n >= 1`).
pub fn shortcut_in_order(n: usize, mut free: impl FnMut(usize, usize) -> bool) -> Vec<usize> {
    let mut kept = vec![0];
    let mut i = 0;
    while i + 1 < n {
        let mut next = i + 1;
        while next + 1 < n && free(i, next + 1) {
            next += 1;
        }
        kept.push(next);
        i = next;
    }
    kept
}

/// The largest `t` of `[0, 1]` that `free(t)` accepts, to `halvings`
/// bisections (a multiple of `2^-halvings`, so exact in `f32` for up to 24
/// halvings); `0` when none is accepted. `free` is assumed monotone: true
/// up to some `t`, false beyond.
pub fn bisect(halvings: usize, mut free: impl FnMut(f64) -> bool) -> f64 {
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..halvings {
        let t = 0.5 * (lo + hi);
        if free(t) {
            lo = t;
        } else {
            hi = t;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on a line with walls between some pairs: `free(i, j)` when no
    /// wall lies strictly between them.
    fn walls(blocked: &[usize]) -> impl Fn(usize, usize) -> bool + '_ {
        |i, j| !blocked.iter().any(|&w| i < w && w < j)
    }

    #[test]
    fn shortcuts_keep_the_points_at_walls() {
        for n in 0..8 {
            assert_eq!(shortcut_farthest(n, |_, _| true), {
                let mut v: Vec<usize> = (0..n.min(1)).collect();
                if n >= 2 {
                    v.push(n - 1);
                }
                v
            });
        }
        // Walls at 3 and 5: the kept points are the walls themselves.
        let free = walls(&[3, 5]);
        assert_eq!(shortcut_farthest(8, &free), vec![0, 3, 5, 7]);
        assert_eq!(shortcut_in_order(8, &free), vec![0, 3, 5, 7]);
        assert_eq!(shortcut_in_order(1, &free), vec![0]);
        // In order stops at the first refusal; farthest looks past it.
        let gap = |i: usize, j: usize| !(i == 0 && j == 2);
        assert_eq!(shortcut_in_order(4, gap), vec![0, 1, 3]);
        assert_eq!(shortcut_farthest(4, gap), vec![0, 3]);
    }

    #[test]
    fn bisection_finds_the_edge_of_a_monotone_predicate() {
        for edge in [0.0, 0.1, 0.3333, 0.5, 0.99, 1.0] {
            let t = bisect(10, |t| t <= edge);
            assert!(t <= edge && edge - t <= 1.0 / 1024.0, "{edge}: {t}");
            assert_eq!(t, (t * 1024.0).round() / 1024.0);
        }
        assert_eq!(bisect(10, |_| false), 0.0);
    }
}
