//! Walks over ground of many small faces (Recast's `undulating.obj`, 5,202
//! triangles of rolling ground, no obstacles) against the straight line
//! draped over the ground, which is walkable there: the walker's answer
//! (with `--navmesh`, the mesh's path laid on the faces) is no longer
//! than that line to within the bars (at most 1.005 at the median
//! and 1.02 at the 95th percentile), and never shorter than straight. (It
//! may be shorter than the draped line: round a hill is shorter than over
//! it.)

use std::sync::Arc;

use glam::{DVec3, Vec2, Vec3};
use octree_core::Scene;
use planner::Status;

/// The scene's triangles bucketed by the 1 m xz cells their bounds
/// overlap: the ground's height under a point without a scan of them all.
struct Ground<'s> {
    scene: &'s Scene,
    origin: Vec2,
    width: usize,
    cells: Vec<Vec<u32>>,
}

impl<'s> Ground<'s> {
    fn new(scene: &'s Scene) -> Self {
        let b = scene.bounds();
        let origin = Vec2::new(b.min.x, b.min.z);
        let width = (b.max.x - b.min.x).ceil() as usize + 1;
        let depth = (b.max.z - b.min.z).ceil() as usize + 1;
        let mut cells = vec![Vec::new(); width * depth];
        for t in 0..scene.triangles().len() {
            let tri = scene.triangle(t);
            let lo = tri[0].min(tri[1]).min(tri[2]);
            let hi = tri[0].max(tri[1]).max(tri[2]);
            let (x0, z0) = ((lo.x - origin.x) as usize, (lo.z - origin.y) as usize);
            let (x1, z1) = ((hi.x - origin.x) as usize, (hi.z - origin.y) as usize);
            for z in z0..=z1.min(depth - 1) {
                for x in x0..=x1.min(width - 1) {
                    cells[z * width + x].push(t as u32);
                }
            }
        }
        Self {
            scene,
            origin,
            width,
            cells,
        }
    }

    /// The highest face over `q` (xz, local frame): its height and its
    /// normal's y.
    fn under(&self, q: Vec2) -> Option<(f32, f32)> {
        let c = q - self.origin;
        let cell = self.cells.get(c.y as usize * self.width + c.x as usize)?;
        let mut best: Option<(f32, f32)> = None;
        for &t in cell {
            let [a, b, d] = self.scene.triangle(t as usize);
            let (pa, pb, pd) = (
                Vec2::new(a.x, a.z),
                Vec2::new(b.x, b.z),
                Vec2::new(d.x, d.z),
            );
            let area = (pb - pa).perp_dot(pd - pa);
            if area.abs() < 1e-9 {
                continue;
            }
            let u = (pb - q).perp_dot(pd - q) / area;
            let v = (pd - q).perp_dot(pa - q) / area;
            let w = 1.0 - u - v;
            if u < -1e-5 || v < -1e-5 || w < -1e-5 {
                continue;
            }
            let h = u * a.y + v * b.y + w * d.y;
            let n = (b - a).cross(d - a).normalize_or_zero();
            if best.is_none_or(|(bh, _)| h > bh) {
                best = Some((h, n.y.abs()));
            }
        }
        best
    }

    /// The straight xz line from `a` to `b` draped over the ground,
    /// sampled every 2 cm: its length, or `None` where it leaves the
    /// ground or crosses a face steeper than `cos_slope` allows.
    fn draped(&self, a: Vec2, b: Vec2, cos_slope: f32) -> Option<f64> {
        let n = (a.distance(b) / 0.02).ceil().max(1.0) as usize;
        let mut length = 0.0;
        let mut last: Option<Vec3> = None;
        for i in 0..=n {
            let q = a.lerp(b, i as f32 / n as f32);
            let (h, up) = self.under(q)?;
            if up < cos_slope {
                return None;
            }
            let p = Vec3::new(q.x, h, q.y);
            if let Some(l) = last {
                length += f64::from(l.distance(p));
            }
            last = Some(p);
        }
        Some(length)
    }
}

#[test]
fn walks_over_rolling_ground_follow_the_draped_straight_line() {
    let Some(assets) = tests::shared_assets() else {
        return;
    };
    let scene = Arc::new(tests::recast_mesh(&assets, "undulating"));
    let profiles = tests::profiles();
    let agent = profiles.get("recast-agent").unwrap();
    let pool = tests::pool(1);
    let mut planner = tests::planner(&scene, agent, &pool);
    assert!(planner.attach_navmesh().unwrap());
    // Recast's contours fail for the second mesh (half-diagonal erosion)
    // here, at either edge error: the planner keeps the first alone.
    assert_eq!(planner.navmeshes().len(), 1);
    let ground = Ground::new(&scene);
    let cos_slope = agent.max_slope_rad.cos();
    let b = scene.bounds();
    let mut rng = tests::SplitMix64(7);
    let mut coordinate = |lo: f32, hi: f32| {
        lo + 4.0 + (hi - lo - 8.0) * (rng.below(1 << 20) as f32 / (1 << 20) as f32)
    };
    let (mut ratios, mut tried, mut on_mesh, mut blocked) = (Vec::new(), 0, 0, 0);
    while ratios.len() < 1000 {
        tried += 1;
        assert!(tried < 5000, "{} walkable lines of {tried}", ratios.len());
        let a = Vec2::new(coordinate(b.min.x, b.max.x), coordinate(b.min.z, b.max.z));
        let g = Vec2::new(coordinate(b.min.x, b.max.x), coordinate(b.min.z, b.max.z));
        let Some(line) = ground.draped(a, g, cos_slope) else {
            continue;
        };
        let on = |q: Vec2| {
            let (h, _) = ground.under(q).unwrap();
            scene.to_world(Vec3::new(q.x, h, q.y))
        };
        let (start, goal): (DVec3, DVec3) = (on(a), on(g));
        let out = planner
            .plan(start, goal, &planner::PlanOptions::default())
            .unwrap_or_else(|e| panic!("{start} {goal}: {e}"));
        // An end where the body does not fit (a steep face within its
        // radius), or ends the box cannot join (slopes near the limit
        // under its corners): not a walkable pair, though its line is.
        if out.status != Status::Found {
            blocked += 1;
            continue;
        }
        if out.navmesh == Some(true) {
            on_mesh += 1;
        }
        // Never shorter than straight; shorter than the draped line where
        // going round a hill beats going over it.
        let length = out.length.unwrap();
        assert!(
            length >= start.distance(goal) - 1e-3,
            "{start} {goal}: {length}"
        );
        ratios.push(length / line);
    }
    ratios.sort_by(f64::total_cmp);
    let at = |q: f64| ratios[((ratios.len() - 1) as f64 * q) as usize];
    println!(
        "undulating: {} walkable lines of {tried} drawn ({blocked} more the box cannot walk), {on_mesh} answered by the mesh; length over the draped line \
         p5 {:.4} p50 {:.4} p95 {:.4} max {:.4}",
        ratios.len(),
        at(0.05),
        at(0.5),
        at(0.95),
        at(1.0)
    );
    assert!(blocked * 10 < tried, "{blocked} of {tried} blocked");
    assert!(at(0.5) <= 1.005, "median {}", at(0.5));
    assert!(at(0.95) <= 1.02, "p95 {}", at(0.95));
}
