//! The search core against Dijkstra's algorithm (a slower exact method) on
//! seeded random geometric graphs, eager and lazy, with moves that fail
//! their test; and its budget and partial answers.

use glam::Vec2;

use super::*;

/// A seeded generator (splitmix64).
fn generator(mut state: u64) -> impl FnMut() -> f32 {
    move || {
        state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// Points in the unit square, each joined to the others within `radius`
/// (symmetric, Euclidean costs); `blocked` marks moves that fail their
/// test (both ways).
struct Graph {
    points: Vec<Vec2>,
    arcs: Vec<Vec<(u32, bool)>>,
    goal: u32,
    tests: usize,
}

impl Graph {
    fn random(seed: u64, n: usize, radius: f32, blocked_share: f32) -> Self {
        let mut rand = generator(seed);
        let points: Vec<Vec2> = (0..n).map(|_| Vec2::new(rand(), rand())).collect();
        let mut arcs = vec![Vec::new(); n];
        for a in 0..n {
            for b in a + 1..n {
                if points[a].distance(points[b]) <= radius {
                    let blocked = rand() < blocked_share;
                    arcs[a].push((b as u32, blocked));
                    arcs[b].push((a as u32, blocked));
                }
            }
        }
        Self {
            points,
            arcs,
            goal: 1,
            tests: 0,
        }
    }

    /// Dijkstra over the free moves: the cost from `start` to every node.
    fn dijkstra(&self, start: u32) -> Vec<f32> {
        let n = self.points.len();
        let mut dist = vec![f32::INFINITY; n];
        let mut done = vec![false; n];
        dist[start as usize] = 0.0;
        for _ in 0..n {
            let Some(u) = (0..n)
                .filter(|&u| !done[u] && dist[u].is_finite())
                .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
            else {
                break;
            };
            done[u] = true;
            for &(v, blocked) in &self.arcs[u] {
                let d = dist[u] + self.points[u].distance(self.points[v as usize]);
                if !blocked && d < dist[v as usize] {
                    dist[v as usize] = d;
                }
            }
        }
        dist
    }
}

/// The graph with its blocked moves left out (an eager search).
struct Eager<'g>(&'g Graph);

/// The graph with every move listed and the blocked ones failing their
/// test when they pop (a lazy search).
struct Lazy<'g>(&'g mut Graph);

fn steps(g: &Graph, v: u32, lazy: bool, out: &mut Vec<Step<u32, u32, f32>>) {
    out.clear();
    let p = g.points[v as usize];
    out.extend(
        g.arcs[v as usize]
            .iter()
            .filter(|&&(_, blocked)| lazy || !blocked)
            .map(|&(w, _)| Step {
                to: w,
                label: 0,
                cost: p.distance(g.points[w as usize]),
            }),
    );
}

/// The parts of [`Space`] the eager and lazy views share.
macro_rules! graph_space {
    ($lazy:expr) => {
        type Node = u32;
        type Label = u32;
        type Cost = f32;
        fn heuristic(&self, v: u32, _: &u32) -> f32 {
            let g = &*self.0;
            g.points[v as usize].distance(g.points[g.goal as usize])
        }
        fn is_goal(&self, v: u32) -> bool {
            v == self.0.goal
        }
        fn successors(
            &mut self,
            v: u32,
            _: &u32,
            _: impl FnMut(u32) -> bool,
            out: &mut Vec<Step<u32, u32, f32>>,
        ) {
            steps(&*self.0, v, $lazy, out);
        }
    };
}

impl Space for Eager<'_> {
    graph_space!(false);
}

impl Space for Lazy<'_> {
    graph_space!(true);
    fn move_free(&mut self, from: u32, to: u32, _: &u32) -> bool {
        self.0.tests += 1;
        !self.0.arcs[from as usize]
            .iter()
            .any(|&(w, blocked)| w == to && blocked)
    }
}

/// The length of a walked-back path, checked to use free moves only.
fn length(g: &Graph, path: &[(u32, u32)]) -> f32 {
    path.windows(2)
        .map(|w| {
            let (a, b) = (w[0].0, w[1].0);
            let arc = g.arcs[a as usize].iter().find(|&&(x, _)| x == b);
            assert!(arc.is_some_and(|&(_, blocked)| !blocked), "{a} -> {b}");
            g.points[a as usize].distance(g.points[b as usize])
        })
        .sum()
}

/// An eager search from node 0 (label 0) with a binary heap.
fn run_eager<S: Space<Node = u32, Label = u32>>(
    space: &mut S,
    table: &mut impl Table<u32, u32, S::Cost>,
    limits: &Limits,
) -> Outcome<u32> {
    run::<_, _, _, Settled<u32>>(space, table, &mut BinaryOpen::default(), (0, 0), limits)
}

#[test]
fn eager_and_lazy_searches_find_dijkstras_lengths() {
    let mut reached = 0;
    for seed in 0..40 {
        let mut g = Graph::random(seed, 120, 0.16, 0.25);
        let oracle = g.dijkstra(0)[g.goal as usize];
        let limits = Limits::EXACT;
        let mut table = DenseTable::default();
        table.reset(g.points.len());
        let eager = run_eager(&mut Eager(&g), &mut table, &limits);
        let eager_len = eager.end.map(|e| length(&g, &walk_back(&mut table, e)));
        table.reset(g.points.len());
        let lazy = run::<_, _, _, Arrival<u32, u32, f32>>(
            &mut Lazy(&mut g),
            &mut table,
            &mut BinaryOpen::default(),
            (0, 0),
            &limits,
        );
        let lazy_len = lazy.end.map(|e| length(&g, &walk_back(&mut table, e)));
        if oracle.is_finite() {
            reached += 1;
            assert_eq!(eager.status, Status::Found, "seed {seed}");
            assert_eq!(lazy.status, Status::Found, "seed {seed}");
            for len in [eager_len, lazy_len] {
                let len = len.unwrap_or(f32::NAN);
                assert!(
                    (len - oracle).abs() <= 1e-4 * oracle.max(1.0),
                    "seed {seed}: {len} vs {oracle}"
                );
            }
        } else {
            assert_eq!(
                (eager.status, lazy.status),
                (Status::Unreachable, Status::Unreachable)
            );
        }
    }
    // Most seeds join the two points; some do not: both cases ran.
    assert!((20..40).contains(&reached), "{reached}");
}

#[test]
fn budgets_and_partial_answers() {
    let g = Graph::random(7, 120, 0.16, 0.0);
    let mut table = HashTable::default();
    let zero = Limits {
        budget: 0,
        partial: true,
    };
    let out = run_eager(&mut Eager(&g), &mut table, &zero);
    assert_eq!(
        (out.status, out.end, out.expanded),
        (Status::BudgetExhausted, None, 0)
    );
    // An unreachable goal: the partial answer ends at the closed node
    // nearest it, the one a scan of every reachable node finds.
    let mut cut = Graph::random(7, 120, 0.16, 0.0);
    cut.arcs[1].clear();
    for a in &mut cut.arcs {
        a.retain(|&(w, _)| w != 1);
    }
    let dist = cut.dijkstra(0);
    let goal = cut.points[1];
    let nearest = (0..cut.points.len())
        .filter(|&v| dist[v].is_finite())
        .min_by(|&a, &b| {
            cut.points[a]
                .distance(goal)
                .total_cmp(&cut.points[b].distance(goal))
        })
        .unwrap() as u32;
    let mut table = HashTable::default();
    let limits = Limits {
        budget: usize::MAX,
        partial: true,
    };
    let out = run_eager(&mut Eager(&cut), &mut table, &limits);
    assert_eq!((out.status, out.end), (Status::Partial, Some(nearest)));
    let reached = dist.iter().filter(|d| d.is_finite()).count();
    assert_eq!(out.expanded, reached, "every reachable node expanded once");
}

/// A square grid of cells, some blocked, as an any-angle space: nodes are
/// the free cells (4-connected, unit steps between centres) and a straight
/// move between centres is free when the segment enters no blocked cell's
/// interior.
struct Grid {
    n: i32,
    blocked: Vec<bool>,
    goal: u32,
    lazy: bool,
}

impl Grid {
    fn random(seed: u64, n: i32, share: f32) -> Self {
        let mut rand = generator(seed);
        let mut blocked: Vec<bool> = (0..n * n).map(|_| rand() < share).collect();
        let goal = (n * n - 1) as u32;
        blocked[0] = false;
        blocked[goal as usize] = false;
        Self {
            n,
            blocked,
            goal,
            lazy: false,
        }
    }

    fn centre(&self, v: u32) -> Vec2 {
        let v = v as i32;
        Vec2::new((v % self.n) as f32 + 0.5, (v / self.n) as f32 + 0.5)
    }

    /// The exact test: the segment against every blocked cell's open
    /// square (slab clipping).
    fn clear(&self, a: Vec2, b: Vec2) -> bool {
        let d = b - a;
        (0..self.n * self.n)
            .filter(|&c| self.blocked[c as usize])
            .all(|c| {
                let lo = Vec2::new((c % self.n) as f32, (c / self.n) as f32);
                let hi = lo + Vec2::ONE;
                let (mut t0, mut t1) = (0.0f32, 1.0f32);
                for i in 0..2 {
                    if d[i].abs() < 1e-12 {
                        if a[i] <= lo[i] || a[i] >= hi[i] {
                            return true;
                        }
                    } else {
                        let (u, w) = ((lo[i] - a[i]) / d[i], (hi[i] - a[i]) / d[i]);
                        t0 = t0.max(u.min(w));
                        t1 = t1.min(u.max(w));
                    }
                }
                // Touching a corner or running along an edge is allowed.
                t1 - t0 <= 1e-6
            })
    }

    /// Dijkstra over the 4-connected free cells: the grid path's length.
    fn grid_length(&self) -> f32 {
        let cells = (self.n * self.n) as usize;
        let mut dist = vec![f32::INFINITY; cells];
        let mut done = vec![false; cells];
        dist[0] = 0.0;
        while let Some(u) = (0..cells)
            .filter(|&u| !done[u] && dist[u].is_finite())
            .min_by(|&a, &b| dist[a].total_cmp(&dist[b]))
        {
            done[u] = true;
            let mut out = Vec::new();
            self.steps(u as u32, &mut out);
            for s in out {
                dist[s.to as usize] = dist[s.to as usize].min(dist[u] + s.cost);
            }
        }
        dist[self.goal as usize]
    }

    fn steps(&self, v: u32, out: &mut Vec<Step<u32, u32, f32>>) {
        out.clear();
        let (x, y) = (v as i32 % self.n, v as i32 / self.n);
        for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            let (a, b) = (x + dx, y + dy);
            if (0..self.n).contains(&a) && (0..self.n).contains(&b) {
                let w = (b * self.n + a) as u32;
                if !self.blocked[w as usize] {
                    out.push(Step {
                        to: w,
                        label: 0,
                        cost: 1.0,
                    });
                }
            }
        }
    }
}

impl Space for Grid {
    type Node = u32;
    type Label = u32;
    type Cost = f32;
    fn heuristic(&self, v: u32, _: &u32) -> f32 {
        self.centre(v).distance(self.centre(self.goal))
    }
    fn is_goal(&self, v: u32) -> bool {
        v == self.goal
    }
    fn successors(
        &mut self,
        v: u32,
        _: &u32,
        _: impl FnMut(u32) -> bool,
        out: &mut Vec<Step<u32, u32, f32>>,
    ) {
        self.steps(v, out);
    }
    fn any_angle(&self) -> AnyAngle {
        if self.lazy {
            AnyAngle::Lazy
        } else {
            AnyAngle::Eager
        }
    }
    fn straight(&mut self, (p, _): (u32, &u32), (w, _): (u32, &u32)) -> Option<f32> {
        let (a, b) = (self.centre(p), self.centre(w));
        (self.lazy || self.clear(a, b)).then(|| a.distance(b))
    }
    fn sight(&mut self, (p, _): (u32, &u32), (w, _): (u32, &u32)) -> bool {
        self.clear(self.centre(p), self.centre(w))
    }
    fn step_into(&mut self, (from, _): (u32, &u32), to: u32) -> Option<(u32, f32)> {
        let mut out = Vec::new();
        self.steps(from, &mut out);
        out.iter().find(|s| s.to == to).map(|s| (s.label, s.cost))
    }
}

/// Theta* and Lazy Theta* on seeded random grids: every link of the path
/// is a grid step or in sight (the exact test, run again here), the
/// search's cost is the path's length, no path is longer than the grid
/// optimum, and on an empty grid both give the straight line.
#[test]
fn any_angle_searches_give_paths_in_sight_and_no_longer_than_the_grid() {
    let mut found = 0;
    for seed in 0..30 {
        let share = if seed == 0 { 0.0 } else { 0.3 };
        let mut grid = Grid::random(seed, 16, share);
        let optimum = grid.grid_length();
        for lazy in [false, true] {
            grid.lazy = lazy;
            let mut table = HashTable::default();
            let out = run_eager(&mut grid, &mut table, &Limits::EXACT);
            if !optimum.is_finite() {
                assert_eq!(out.status, Status::Unreachable, "seed {seed}");
                continue;
            }
            assert_eq!(out.status, Status::Found, "seed {seed}");
            let g = table.get(grid.goal).g;
            let path = walk_back(&mut table, grid.goal);
            let mut length = 0.0;
            for w in path.windows(2) {
                let (a, b) = (grid.centre(w[0].0), grid.centre(w[1].0));
                assert!(grid.clear(a, b), "seed {seed} lazy {lazy}: {a} -> {b}");
                length += a.distance(b);
            }
            assert!((length - g).abs() <= 1e-4, "seed {seed}: {length} vs {g}");
            assert!(
                length <= optimum + 1e-4,
                "seed {seed} lazy {lazy}: {length} > {optimum}"
            );
            if seed == 0 {
                let straight = grid.centre(0).distance(grid.centre(grid.goal));
                assert!((length - straight).abs() <= 1e-4, "{length} vs {straight}");
                assert_eq!(path.len(), 2);
            }
            found += 1;
        }
    }
    assert!(found >= 20, "{found}");
}
