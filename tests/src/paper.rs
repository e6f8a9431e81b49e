//! The paper's two test scenes (section 4), generated deterministically:
//! `cargo run -p tests --bin paper-scenes` writes
//! `assets/scenes/paper_scene1.glb` and `paper_scene2.glb`, and the tests
//! check that the committed files are exactly what this code writes.
//!
//! Scene 1 (flight): terrain with a river across it, 13 large trees (a
//! trunk and a crown each, every part its own named object), a small
//! bridge, markers `S` and `T` on either side for the eagle.
//!
//! Scene 2 (walking and crawling, over 41,000 faces): terrain whose banks
//! drop to a `river` surface meeting both of them, a `bridge` (the only
//! thing above the water joining the banks), two steep ridges `slope-1`
//! and `slope-2` (45 degrees) between the rabbit's `S1` and `T1`, a
//! `cave`, a `hill` with a `tunnel` through it, a `spiral-road` up a
//! `spiral-hill`, trees, and the squirrel's `S2` and `T2` on opposite
//! banks.
//!
//! Coordinates are rounded to 0.1 mm before they are stored, so the bytes
//! do not depend on the last bit of `sin` and `cos`.

use std::f64::consts::TAU;

use glam::DVec3;

/// One named mesh.
#[derive(Clone, Debug, Default)]
pub struct Mesh {
    /// Vertex positions.
    pub positions: Vec<DVec3>,
    /// Triangles, counter-clockwise seen from the front.
    pub triangles: Vec<[u32; 3]>,
}

impl Mesh {
    fn vertex(&mut self, p: DVec3) -> u32 {
        self.positions.push(p);
        (self.positions.len() - 1) as u32
    }

    /// A triangle whose front faces away from `inside`.
    fn facing_out(&mut self, t: [u32; 3], inside: DVec3) {
        let [a, b, c] = t.map(|i| self.positions[i as usize]);
        let n = (b - a).cross(c - a);
        if n.dot((a + b + c) / 3.0 - inside) >= 0.0 {
            self.triangles.push(t);
        } else {
            self.triangles.push([t[0], t[2], t[1]]);
        }
    }

    /// A triangle whose front faces along `dir`.
    fn facing(&mut self, t: [u32; 3], dir: DVec3) {
        let [a, b, c] = t.map(|i| self.positions[i as usize]);
        if (b - a).cross(c - a).dot(dir) >= 0.0 {
            self.triangles.push(t);
        } else {
            self.triangles.push([t[0], t[2], t[1]]);
        }
    }

    /// A quad `a b c d` (in order round it) as two triangles facing `dir`.
    fn quad(&mut self, q: [u32; 4], dir: DVec3) {
        self.facing([q[0], q[1], q[2]], dir);
        self.facing([q[0], q[2], q[3]], dir);
    }

    /// A closed convex solid from its vertices' rings: `rings[i]` are
    /// points of one loop; consecutive loops are joined, the first and last
    /// capped. Fronts face out of `centre`.
    fn loft(&mut self, rings: &[Vec<DVec3>], centre: DVec3, caps: bool) {
        let ids: Vec<Vec<u32>> = rings
            .iter()
            .map(|r| r.iter().map(|&p| self.vertex(p)).collect())
            .collect();
        for w in ids.windows(2) {
            let n = w[0].len();
            for k in 0..n {
                let (a, b) = (w[0][k], w[0][(k + 1) % n]);
                let (c, d) = (w[1][(k + 1) % n], w[1][k]);
                self.facing_out([a, b, c], centre);
                self.facing_out([a, c, d], centre);
            }
        }
        if caps {
            for ring in [&ids[0], &ids[ids.len() - 1]] {
                for k in 1..ring.len() - 1 {
                    self.facing_out([ring[0], ring[k], ring[k + 1]], centre);
                }
            }
        }
    }
}

/// A scene: named meshes and named marker points.
#[derive(Clone, Debug, Default)]
pub struct PaperScene {
    /// Objects in order.
    pub objects: Vec<(String, Mesh)>,
    /// Markers (meshless nodes).
    pub markers: Vec<(String, DVec3)>,
}

impl PaperScene {
    fn add(&mut self, name: &str, mesh: Mesh) {
        self.objects.push((name.to_owned(), mesh));
    }

    /// Triangles in all objects.
    #[must_use]
    pub fn triangle_count(&self) -> usize {
        self.objects.iter().map(|(_, m)| m.triangles.len()).sum()
    }

    /// The scene as a GLB file: a node per object (one mesh, positions
    /// and `u32` indices), then a node per marker.
    #[must_use]
    pub fn to_glb(&self) -> Vec<u8> {
        let round = |x: f64| ((x * 1e4).round() / 1e4) as f32;
        let mut bin: Vec<u8> = Vec::new();
        let mut accessors = Vec::new();
        let mut views = Vec::new();
        let mut meshes = Vec::new();
        let mut nodes = Vec::new();
        for (i, (name, mesh)) in self.objects.iter().enumerate() {
            let points: Vec<[f32; 3]> = mesh
                .positions
                .iter()
                .map(|p| [round(p.x), round(p.y), round(p.z)])
                .collect();
            let mut lo = [f32::INFINITY; 3];
            let mut hi = [f32::NEG_INFINITY; 3];
            for p in &points {
                for k in 0..3 {
                    lo[k] = lo[k].min(p[k]);
                    hi[k] = hi[k].max(p[k]);
                }
            }
            let start = bin.len();
            bin.extend(points.iter().flatten().flat_map(|v| v.to_le_bytes()));
            views.push(serde_json::json!({
                "buffer": 0, "byteOffset": start, "byteLength": bin.len() - start, "target": 34962
            }));
            accessors.push(serde_json::json!({
                "bufferView": 2 * i, "componentType": 5126, "count": points.len(),
                "type": "VEC3", "min": lo, "max": hi
            }));
            let start = bin.len();
            bin.extend(
                mesh.triangles
                    .iter()
                    .flatten()
                    .flat_map(|v| v.to_le_bytes()),
            );
            views.push(serde_json::json!({
                "buffer": 0, "byteOffset": start, "byteLength": bin.len() - start, "target": 34963
            }));
            accessors.push(serde_json::json!({
                "bufferView": 2 * i + 1, "componentType": 5125,
                "count": 3 * mesh.triangles.len(), "type": "SCALAR"
            }));
            meshes.push(serde_json::json!({
                "name": name,
                "primitives": [{"attributes": {"POSITION": 2 * i}, "indices": 2 * i + 1, "mode": 4}]
            }));
            nodes.push(serde_json::json!({"name": name, "mesh": i}));
        }
        for (name, p) in &self.markers {
            nodes.push(serde_json::json!({"name": name, "translation": [round(p.x), round(p.y), round(p.z)]}));
        }
        let json = serde_json::json!({
            "asset": {"version": "2.0", "generator": "octree-paths paper-scenes"},
            "scene": 0,
            "scenes": [{"name": "scene", "nodes": (0..nodes.len()).collect::<Vec<_>>()}],
            "nodes": nodes,
            "meshes": meshes,
            "accessors": accessors,
            "bufferViews": views,
            "buffers": [{"byteLength": bin.len()}],
        });
        crate::glb(&json, &bin)
    }
}

/// A height field over `x0..x1` by `z0..z1` with square cells of side
/// `cell`, skipping cells for which `skip(x, z)` (at the cell's centre)
/// holds.
fn height_field(
    x: [f64; 2],
    z: [f64; 2],
    cell: f64,
    height: impl Fn(f64, f64) -> f64,
    skip: impl Fn(f64, f64) -> bool,
) -> Mesh {
    let nx = ((x[1] - x[0]) / cell).round() as usize;
    let nz = ((z[1] - z[0]) / cell).round() as usize;
    let mut mesh = Mesh::default();
    let mut ids = vec![u32::MAX; (nx + 1) * (nz + 1)];
    let mut id = |mesh: &mut Mesh, i: usize, j: usize| {
        let k = i * (nz + 1) + j;
        if ids[k] == u32::MAX {
            let (px, pz) = (x[0] + i as f64 * cell, z[0] + j as f64 * cell);
            ids[k] = mesh.vertex(DVec3::new(px, height(px, pz), pz));
        }
        ids[k]
    };
    for i in 0..nx {
        for j in 0..nz {
            let (cx, cz) = (
                x[0] + (i as f64 + 0.5) * cell,
                z[0] + (j as f64 + 0.5) * cell,
            );
            if skip(cx, cz) {
                continue;
            }
            let q = [
                id(&mut mesh, i, j),
                id(&mut mesh, i, j + 1),
                id(&mut mesh, i + 1, j + 1),
                id(&mut mesh, i + 1, j),
            ];
            mesh.quad(q, DVec3::Y);
        }
    }
    mesh
}

/// An axis-aligned box.
fn cuboid(min: DVec3, max: DVec3) -> Mesh {
    let mut m = Mesh::default();
    let ring = |y: f64| {
        vec![
            DVec3::new(min.x, y, min.z),
            DVec3::new(max.x, y, min.z),
            DVec3::new(max.x, y, max.z),
            DVec3::new(min.x, y, max.z),
        ]
    };
    m.loft(&[ring(min.y), ring(max.y)], (min + max) / 2.0, true);
    m
}

/// A vertical cylinder (`sides` sides) or cone (`top` radius 0), closed.
fn frustum(base: DVec3, r0: f64, r1: f64, height: f64, sides: usize) -> Mesh {
    let ring = |y: f64, r: f64| -> Vec<DVec3> {
        (0..sides)
            .map(|k| {
                let a = TAU * k as f64 / sides as f64;
                base + DVec3::new(r * a.cos(), y, r * a.sin())
            })
            .collect()
    };
    let mut m = Mesh::default();
    let centre = base + DVec3::Y * (height / 3.0);
    if r1 > 0.0 {
        m.loft(&[ring(0.0, r0), ring(height, r1)], centre, true);
    } else {
        let apex = m.vertex(base + DVec3::Y * height);
        let ids: Vec<u32> = ring(0.0, r0).into_iter().map(|p| m.vertex(p)).collect();
        for k in 0..sides {
            m.facing_out([ids[k], ids[(k + 1) % sides], apex], centre);
        }
        for k in 1..sides - 1 {
            m.facing_out([ids[0], ids[k], ids[k + 1]], centre);
        }
    }
    m
}

/// A tree at `(x, ground, z)`: trunk from below the ground, crown above.
fn tree(scene: &mut PaperScene, index: usize, at: DVec3, scale: f64) {
    let trunk = frustum(
        at - DVec3::Y * 1.0,
        0.3 * scale,
        0.25 * scale,
        1.0 + 4.0 * scale,
        10,
    );
    let crown = frustum(
        at + DVec3::Y * (3.0 * scale),
        2.0 * scale,
        0.0,
        5.0 * scale,
        12,
    );
    scene.add(&format!("tree-{index:02}-trunk"), trunk);
    scene.add(&format!("tree-{index:02}-crown"), crown);
}

/// Scene 1's ground: gentle hills, a river valley along z at x = 0.
fn ground1(x: f64, z: f64) -> f64 {
    let hills = 1.2 * (x / 7.0).sin() * (z / 9.0).cos() + 0.6 * ((x + z) / 5.0).sin();
    let valley = (x.abs() / 6.0).min(1.0);
    hills * valley - 1.5 * (1.0 - valley)
}

/// The flight scene.
#[must_use]
pub fn scene1() -> PaperScene {
    let mut s = PaperScene::default();
    s.add(
        "terrain",
        height_field([-30.0, 30.0], [-30.0, 30.0], 0.5, ground1, |_, _| false),
    );
    let mut river = Mesh::default();
    let r: Vec<u32> = [(-3.0, -30.0), (-3.0, 30.0), (3.0, 30.0), (3.0, -30.0)]
        .into_iter()
        .map(|(x, z)| river.vertex(DVec3::new(x, -1.0, z)))
        .collect();
    river.quad([r[0], r[1], r[2], r[3]], DVec3::Y);
    s.add("river", river);
    s.add(
        "bridge",
        cuboid(DVec3::new(-5.0, -1.1, 12.0), DVec3::new(5.0, -0.5, 14.0)),
    );
    // 13 large trees in two staggered rows across the eagle's way, each
    // crown 8 m wide, and a few beyond.
    let spots: [(f64, f64); 13] = [
        (-14.0, -8.0),
        (-14.0, 0.0),
        (-14.0, 8.0),
        (-9.0, -4.0),
        (-9.0, 4.0),
        (8.0, -6.0),
        (8.0, 2.0),
        (8.0, 10.0),
        (13.0, -2.0),
        (13.0, 6.0),
        (-20.0, 18.0),
        (18.0, -18.0),
        (20.0, 18.0),
    ];
    for (i, &(x, z)) in spots.iter().enumerate() {
        tree(&mut s, i + 1, DVec3::new(x, ground1(x, z), z), 1.6);
    }
    s.markers.push((
        "S".into(),
        DVec3::new(-24.0, ground1(-24.0, 0.0) + 4.0, 0.0),
    ));
    s.markers
        .push(("T".into(), DVec3::new(24.0, ground1(24.0, 0.0) + 4.0, 0.0)));
    s
}

/// Where the steep hill with the tunnel stands.
const HILL: (f64, f64) = (5.0, 25.0);

fn smooth(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Scene 2's ground: flat at 0 on the banks within 6 m of the river
/// (x 16..24) and round the steep hill (the tunnel's floor), gentle hills
/// elsewhere.
fn ground2(x: f64, z: f64) -> f64 {
    let d = if x < 16.0 { 16.0 - x } else { x - 24.0 }.max(0.0);
    let hill = (x - HILL.0).hypot(z - HILL.1);
    let hills = 0.9 * (x / 8.0).sin() * (z / 10.0).cos() + 0.5 * ((x - z) / 6.0).sin();
    hills * smooth((d - 6.0) / 8.0) * smooth((hill - 12.0) / 4.0)
}

/// Where scene 2's terrain has no cells: the river channel.
fn scene2_hole(x: f64, _z: f64) -> bool {
    (16.0..24.0).contains(&x)
}

/// The walking and crawling scene.
#[must_use]
#[expect(
    clippy::too_many_lines,
    reason = "the scene's objects, one after the other, as the paper lists them"
)]
pub fn scene2() -> PaperScene {
    let mut s = PaperScene::default();
    let mut terrain = height_field([-40.0, 40.0], [-40.0, 40.0], 0.5, ground2, scene2_hole);
    // Bank walls down to the water, facing the river.
    for (x, facing) in [(16.0, DVec3::X), (24.0, -DVec3::X)] {
        for j in 0..160 {
            let (z0, z1) = (-40.0 + 0.5 * f64::from(j), -40.0 + 0.5 * f64::from(j + 1));
            let q = [
                terrain.vertex(DVec3::new(x, 0.0, z0)),
                terrain.vertex(DVec3::new(x, 0.0, z1)),
                terrain.vertex(DVec3::new(x, -0.5, z1)),
                terrain.vertex(DVec3::new(x, -0.5, z0)),
            ];
            terrain.quad(q, facing);
        }
    }
    s.add("terrain", terrain);
    let mut river = Mesh::default();
    for j in 0..40 {
        let (z0, z1) = (-40.0 + 2.0 * f64::from(j), -40.0 + 2.0 * f64::from(j + 1));
        let q = [(16.0, z0), (16.0, z1), (24.0, z1), (24.0, z0)]
            .map(|(x, z)| river.vertex(DVec3::new(x, -0.5, z)));
        river.quad(q, DVec3::Y);
    }
    s.add("river", river);
    // The bridge: a deck whose ends are sunk into the banks, 0.3 m above
    // the water.
    s.add(
        "bridge",
        cuboid(DVec3::new(12.0, -0.2, -1.0), DVec3::new(28.0, 0.3, 1.0)),
    );
    // Two 45-degree ridges across the rabbit's way (S1 west, T1 east).
    for (name, x) in [("slope-1", -18.0), ("slope-2", -8.0)] {
        let (lo, apex, half) = (-2.0, 2.5, 4.5);
        let mut m = Mesh::default();
        let section = |z: f64| {
            vec![
                DVec3::new(x - half, lo, z),
                DVec3::new(x, apex, z),
                DVec3::new(x + half, lo, z),
            ]
        };
        m.loft(
            &[section(-34.0), section(-14.0)],
            DVec3::new(x, 0.0, -24.0),
            true,
        );
        s.add(name, m);
    }
    // A cave: a half-tube shell 3 m high lying on the ground.
    {
        let (cx, cz, len) = (-25.0, 22.0, 10.0);
        let mut m = Mesh::default();
        let sides = 24;
        let arc = |r: f64, z: f64| -> Vec<DVec3> {
            (0..=sides)
                .map(|k| {
                    let a = std::f64::consts::PI * k as f64 / sides as f64;
                    DVec3::new(cx + r * a.cos(), -0.5 + r * a.sin(), z)
                })
                .collect()
        };
        let (inner, outer) = (2.6, 3.2);
        let (z0, z1) = (cz - len / 2.0, cz + len / 2.0);
        let rings = [
            arc(inner, z0),
            arc(inner, z1),
            arc(outer, z0),
            arc(outer, z1),
        ];
        let ids: Vec<Vec<u32>> = rings
            .iter()
            .map(|r| r.iter().map(|&p| m.vertex(p)).collect())
            .collect();
        let axis = |p: DVec3| DVec3::new(cx, -0.5, p.z);
        for k in 0..sides {
            // Inner shell faces the axis, outer faces away; end walls face
            // along -z and +z.
            for (a, b, out) in [(0, 1, false), (2, 3, true)] {
                let q = [ids[a][k], ids[a][k + 1], ids[b][k + 1], ids[b][k]];
                let mid = (m.positions[q[0] as usize] + m.positions[q[2] as usize]) / 2.0;
                let radial = mid - axis(mid);
                m.quad(q, if out { radial } else { -radial });
            }
            for (a, b, dir) in [(0, 2, -DVec3::Z), (1, 3, DVec3::Z)] {
                let q = [ids[a][k], ids[a][k + 1], ids[b][k + 1], ids[b][k]];
                m.quad(q, dir);
            }
        }
        s.add("cave", m);
    }
    // A steep hill (a cone, 50 degrees) with a tunnel along x through it:
    // the cone's faces over the tunnel's openings are left out, the
    // tunnel's walls and roof line the passage, the ground is its floor.
    {
        let (cx, cz) = HILL;
        let (radius, height) = (9.0, 10.7);
        let (rings, sides) = (24, 72);
        let mut m = Mesh::default();
        let point = |i: usize, k: usize| {
            let r = radius - (radius - 0.6) * i as f64 / rings as f64;
            let a = TAU * k as f64 / sides as f64;
            DVec3::new(
                cx + r * a.cos(),
                -1.0 + height * i as f64 / rings as f64,
                cz + r * a.sin(),
            )
        };
        let ids: Vec<Vec<u32>> = (0..=rings)
            .map(|i| (0..sides).map(|k| m.vertex(point(i, k))).collect())
            .collect();
        let in_tunnel = |p: DVec3| (p.z - cz).abs() < 1.8 && p.y < 2.9;
        for i in 0..rings {
            for k in 0..sides {
                let q = [
                    ids[i][k],
                    ids[i][(k + 1) % sides],
                    ids[i + 1][(k + 1) % sides],
                    ids[i + 1][k],
                ];
                let c = q.iter().map(|&v| m.positions[v as usize]).sum::<DVec3>() / 4.0;
                if in_tunnel(c) {
                    continue;
                }
                let out = DVec3::new(c.x - cx, 0.0, c.z - cz).normalize() + DVec3::Y * 0.8;
                m.quad(q, out);
            }
        }
        for k in 1..sides - 1 {
            m.facing([ids[rings][0], ids[rings][k], ids[rings][k + 1]], DVec3::Y);
        }
        s.add("hill", m);
        let (x0, x1, w, h) = (cx - radius - 1.0, cx + radius + 1.0, 1.5, 2.5);
        let mut t = Mesh::default();
        let c = |x: f64, y: f64, z: f64| DVec3::new(x, y, cz + z);
        // Roof, south wall and north wall (from below the ground).
        for (a, b, dir) in [
            ((h, -w), (h, w), -DVec3::Y),
            ((-0.3, -w), (h, -w), DVec3::Z),
            ((-0.3, w), (h, w), -DVec3::Z),
        ] {
            let q = [
                t.vertex(c(x0, a.0, a.1)),
                t.vertex(c(x1, a.0, a.1)),
                t.vertex(c(x1, b.0, b.1)),
                t.vertex(c(x0, b.0, b.1)),
            ];
            t.quad(q, dir);
        }
        s.add("tunnel", t);
    }
    // A spiral road, 2.5 m wide, two and a half turns up a 45-degree hill.
    {
        let (cx, cz, radius, height) = (-22.0, -2.0, 10.0, 9.0);
        s.add(
            "spiral-hill",
            frustum(DVec3::new(cx, -1.0, cz), radius, 1.0, height + 1.0, 48),
        );
        let mut road = Mesh::default();
        let steps = 300;
        let turns = 2.5;
        let mut prev: Option<(u32, u32)> = None;
        for k in 0..=steps {
            let t = f64::from(k) / f64::from(steps);
            let y = -0.2 + t * (height - 1.5);
            // The cone's radius at height y, the road's inner edge just
            // inside it.
            let r_cone = radius - (radius - 1.0) * (y + 1.0) / (height + 1.0);
            let a = TAU * turns * t;
            let dir = DVec3::new(a.cos(), 0.0, a.sin());
            let inner = road.vertex(DVec3::new(cx, y, cz) + dir * (r_cone - 0.3));
            let outer = road.vertex(DVec3::new(cx, y, cz) + dir * (r_cone + 2.5));
            if let Some((pi, po)) = prev {
                road.quad([pi, po, outer, inner], DVec3::Y);
            }
            prev = Some((inner, outer));
        }
        s.add("spiral-road", road);
    }
    let spots: [(f64, f64, f64); 8] = [
        (-34.0, -36.0, 1.0),
        (-30.0, 34.0, 1.2),
        (-4.0, 4.0, 0.9),
        (2.0, -6.0, 1.1),
        (30.0, -30.0, 1.0),
        (34.0, 8.0, 1.3),
        (30.0, 30.0, 0.8),
        (8.0, -36.0, 1.0),
    ];
    for (i, &(x, z, scale)) in spots.iter().enumerate() {
        tree(&mut s, i + 1, DVec3::new(x, ground2(x, z), z), scale);
    }
    let at = |x: f64, z: f64| DVec3::new(x, ground2(x, z) + 0.05, z);
    s.markers.push(("S1".into(), at(-30.0, -24.0)));
    s.markers.push(("T1".into(), at(2.0, -24.0)));
    s.markers.push(("S2".into(), at(8.0, 10.0)));
    s.markers.push(("T2".into(), at(32.0, 10.0)));
    s
}
