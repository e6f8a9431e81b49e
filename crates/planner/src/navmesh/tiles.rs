//! A walker's mesh built in tiles (Recast's tiled build): the scene's
//! cells cut into square tiles, each voxelised with a border round it so
//! that its erosion and regions see past its edges, the tiles built on
//! the rayon pool and their polygons joined into one mesh.
//!
//! Neighbouring tiles simplify their contours apart, so the edges two
//! tiles have on the line between them need not end at the same points.
//! Each such edge is split at every end point the line has on either
//! side (the polygon gains corners on its edge, and stays convex), and
//! equal pieces on the two sides are linked where their heights agree
//! within a climb, as Detour links tiles.

use std::collections::BTreeMap;
use std::collections::HashMap;

use glam::{UVec2, Vec3};
use rayon::prelude::*;
use rerecast::{Aabb3d, TriMesh};

use super::recast::{Voxels, detail_rows, rings};
use super::{NO_SIDE, NONE, NavmeshError, NavmeshParams, Rings, WalkMesh};

/// One tile's polygons, corners in world space and in the whole grid's
/// cells (x, z).
struct Tile {
    rings: Rings,
    /// Each corner slot's tile side where its edge is the tile's outer
    /// edge (see `rings`), else [`NO_SIDE`].
    sides: Vec<u8>,
    /// Each vertex's cell in the whole grid.
    cells: Vec<UVec2>,
    detail_start: Vec<u32>,
    detail: Vec<[Vec3; 3]>,
}

/// Builds the mesh of `trimesh` (bounds `aabb`) in tiles of `tile`
/// cells.
pub(super) fn build(
    trimesh: &TriMesh,
    aabb: Aabb3d,
    params: &NavmeshParams,
    voxels: &Voxels,
    tile: u16,
) -> Result<WalkMesh, NavmeshError> {
    let cs = params.cell_size;
    let across = |extent: f32| ((extent / cs + 0.5) as u64).max(1);
    let (wide, deep) = (
        across(aabb.max.x - aabb.min.x),
        across(aabb.max.z - aabb.min.z),
    );
    // No tile wider than the scene: a heightfield is allocated a column
    // a cell.
    let tile = u16::try_from(wide.max(deep)).map_or(tile, |w| tile.min(w));
    let (nx, nz) = (
        wide.div_ceil(u64::from(tile)),
        deep.div_ceil(u64::from(tile)),
    );
    let border = voxels.radius.saturating_add(3);
    let count = usize::try_from(nx * nz)
        .ok()
        .filter(|&n| n <= 1 << 24)
        .ok_or_else(|| NavmeshError::Stage {
            stage: "heightfield",
            message: format!("{nx} x {nz} tiles of {tile} cells are too many"),
        })?;
    let bins = bin_triangles(trimesh, aabb, cs, (tile, border), (nx, nz), count);
    let tiles: Vec<Option<Tile>> = bins
        .par_iter()
        .enumerate()
        .map(|(i, triangles)| {
            if triangles.is_empty() {
                return Ok(None);
            }
            let (tx, tz) = ((i as u64 % nx) as u32, (i as u64 / nx) as u32);
            build_tile(
                trimesh,
                triangles,
                aabb,
                params,
                voxels,
                [tx, tz],
                (tile, border),
            )
            .map(Some)
        })
        .collect::<Result<_, _>>()?;
    let (rings, detail_start, detail) = stitch(
        &tiles.into_iter().flatten().collect::<Vec<_>>(),
        aabb.min,
        params,
    );
    Ok(WalkMesh::assemble(rings, detail_start, detail, *params))
}

/// The triangles of each tile (row-major, `nx` a row) whose xz bounds
/// come within its border.
fn bin_triangles(
    trimesh: &TriMesh,
    aabb: Aabb3d,
    cs: f32,
    (tile, border): (u16, u16),
    (nx, nz): (u64, u64),
    count: usize,
) -> Vec<Vec<u32>> {
    let mut bins = vec![Vec::new(); count];
    let reach = i64::from(border) + 1;
    let tile_range = |lo: f32, hi: f32, min: f32, n: u64| {
        let cell = |v: f32| ((v - min) / cs).floor() as i64;
        let first = (cell(lo) - reach).div_euclid(i64::from(tile)).max(0);
        let last = (cell(hi) + reach)
            .div_euclid(i64::from(tile))
            .min(n as i64 - 1);
        first..=last
    };
    for (t, corners) in trimesh.indices.iter().enumerate() {
        let [a, b, c] = corners.to_array().map(|v| trimesh.vertices[v as usize]);
        let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
        for tz in tile_range(lo.z, hi.z, aabb.min.z, nz) {
            for tx in tile_range(lo.x, hi.x, aabb.min.x, nx) {
                bins[(tz as u64 * nx + tx as u64) as usize].push(t as u32);
            }
        }
    }
    bins
}

/// Tile `[tx, tz]`'s polygons from its `triangles` of `trimesh`.
fn build_tile(
    trimesh: &TriMesh,
    triangles: &[u32],
    aabb: Aabb3d,
    params: &NavmeshParams,
    voxels: &Voxels,
    [tx, tz]: [u32; 2],
    (tile, border): (u16, u16),
) -> Result<Tile, NavmeshError> {
    let mut part = TriMesh::default();
    for &t in triangles {
        let corners = trimesh.indices[t as usize].to_array();
        let first = part.vertices.len() as u32;
        part.vertices
            .extend(corners.map(|v| trimesh.vertices[v as usize]));
        part.indices
            .push(glam::UVec3::new(first, first + 1, first + 2));
        part.area_types.push(trimesh.area_types[t as usize]);
    }
    let cs = f64::from(params.cell_size);
    let (tile, border) = (i64::from(tile), i64::from(border));
    let at = |min: f32, t: u32, cells: i64| {
        (f64::from(min) + (i64::from(t) * tile + cells) as f64 * cs) as f32
    };
    let bounds = Aabb3d {
        min: Vec3::new(
            at(aabb.min.x, tx, -border),
            aabb.min.y,
            at(aabb.min.z, tz, -border),
        ),
        max: Vec3::new(
            at(aabb.min.x, tx, tile + border),
            aabb.max.y,
            at(aabb.min.z, tz, tile + border),
        ),
    };
    let (poly, detail) = voxels.polygons(&part, bounds, params, border as u16)?;
    let (x0, z0) = (tx * tile as u32, tz * tile as u32);
    let cells: Vec<UVec2> = poly
        .vertices
        .iter()
        .map(|v| UVec2::new(x0 + u32::from(v.x), z0 + u32::from(v.z)))
        .collect();
    let vertices = cells
        .iter()
        .zip(&poly.vertices)
        .map(|(c, v)| world(aabb.min, params, *c, f32::from(v.y) * poly.cell_height))
        .collect();
    let (rings, sides) = rings(&poly, vertices);
    let (detail_start, detail) = detail_rows(&detail, poly.polygon_count());
    Ok(Tile {
        rings,
        sides,
        cells,
        detail_start,
        detail,
    })
}

/// The world point of grid cell corner `cell`, `up` metres over the
/// bounds' floor.
fn world(min: Vec3, params: &NavmeshParams, cell: UVec2, up: f32) -> Vec3 {
    min + Vec3::new(
        cell.x as f32 * params.cell_size,
        up,
        cell.y as f32 * params.cell_size,
    )
}

/// A piece of a tile's outer edge on the line between two tiles.
#[derive(Clone, Copy)]
struct Piece {
    /// The polygon (whole mesh) and its corner slot.
    poly: u32,
    slot: u32,
    /// Which tile of the two: 0 below the line, 1 above.
    above: bool,
    /// Its ends along the line, in cells (`lo < hi`), and their heights.
    lo: u32,
    hi: u32,
    y: [f32; 2],
    /// The polygon across once linked, else [`UNLINKED`].
    link: u32,
}

/// The pieces of each split outer edge, keyed by (polygon, slot), in the
/// order of the line, lo to hi.
type Splits = HashMap<(u32, u32), Vec<Piece>>;

/// The "not linked" value of [`Piece::link`] before the pieces are
/// matched.
const UNLINKED: u32 = NONE;

/// The tiles' polygons as one mesh: the rings with the tile edges split
/// and linked, and the detail rows.
fn stitch(tiles: &[Tile], min: Vec3, params: &NavmeshParams) -> (Rings, Vec<u32>, Vec<[Vec3; 3]>) {
    // Whole-mesh polygon numbers.
    let mut first = Vec::with_capacity(tiles.len());
    let mut total = 0u32;
    for t in tiles {
        first.push(total);
        total += (t.rings.start.len() - 1) as u32;
    }
    let tol = params.climb.max(params.cell_height) + 1e-3;
    let mut splits = Splits::new();
    for pieces in lines(tiles, &first).values() {
        for p in link_line(pieces, tol) {
            splits.entry((p.poly, p.slot)).or_default().push(p);
        }
    }
    join(tiles, (min, params), &first, &splits)
}

/// Each line between tiles (`(true, c)`: x = c, for sides 0 and 2;
/// `(false, c)`: z = c, for 1 and 3) with the tiles' outer edges on it,
/// one piece an edge.
fn lines(tiles: &[Tile], first: &[u32]) -> BTreeMap<(bool, u32), Vec<Piece>> {
    let mut lines: BTreeMap<(bool, u32), Vec<Piece>> = BTreeMap::new();
    for (t, tile) in tiles.iter().enumerate() {
        let r = &tile.rings;
        for p in 0..r.start.len() - 1 {
            let (s, e) = (r.start[p] as usize, r.start[p + 1] as usize);
            for k in s..e {
                let side = tile.sides[k];
                if side == NO_SIDE {
                    continue;
                }
                let next = if k + 1 == e { s } else { k + 1 };
                let (a, b) = (r.corners[k] as usize, r.corners[next] as usize);
                let (ca, cb) = (tile.cells[a], tile.cells[b]);
                let on_x = side % 2 == 0;
                let (coord, la, lb) = if on_x {
                    (ca.x, ca.y, cb.y)
                } else {
                    (ca.y, ca.x, cb.x)
                };
                let (ya, yb) = (r.vertices[a].y, r.vertices[b].y);
                let (lo, hi, y) = if la <= lb {
                    (la, lb, [ya, yb])
                } else {
                    (lb, la, [yb, ya])
                };
                if lo == hi {
                    continue;
                }
                lines.entry((on_x, coord)).or_default().push(Piece {
                    poly: first[t] + p as u32,
                    slot: (k - s) as u32,
                    above: side == 0 || side == 3,
                    lo,
                    hi,
                    y,
                    link: UNLINKED,
                });
            }
        }
    }
    lines
}

/// The edges of one line cut at every end point on it, and the equal
/// pieces of the two sides linked, closest heights (within `tol`) first;
/// sorted by where they lie on the line.
fn link_line(pieces: &[Piece], tol: f32) -> Vec<Piece> {
    let mut ends: Vec<u32> = pieces.iter().flat_map(|p| [p.lo, p.hi]).collect();
    ends.sort_unstable();
    ends.dedup();
    let mut cut: Vec<Piece> = Vec::new();
    for p in pieces {
        let from = ends.partition_point(|&e| e < p.lo);
        let to = ends.partition_point(|&e| e <= p.hi);
        let height = |at: u32| {
            let t = (at - p.lo) as f32 / (p.hi - p.lo) as f32;
            p.y[0] + (p.y[1] - p.y[0]) * t
        };
        for w in ends[from..to].windows(2) {
            cut.push(Piece {
                lo: w[0],
                hi: w[1],
                y: [height(w[0]), height(w[1])],
                ..*p
            });
        }
    }
    cut.sort_by_key(|p| (p.lo, p.hi, p.above, p.poly, p.slot));
    let mut i = 0;
    while i < cut.len() {
        let span = (cut[i].lo, cut[i].hi);
        let j = i + cut[i..].iter().take_while(|p| (p.lo, p.hi) == span).count();
        let mut pairs: Vec<(f32, usize, usize)> = Vec::new();
        for a in i..j {
            for b in i..j {
                let (pa, pb) = (&cut[a], &cut[b]);
                if !pa.above && pb.above {
                    let d = (pa.y[0] - pb.y[0]).abs().max((pa.y[1] - pb.y[1]).abs());
                    if d <= tol {
                        pairs.push((d, a, b));
                    }
                }
            }
        }
        pairs.sort_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
        for (_, a, b) in pairs {
            if cut[a].link == UNLINKED && cut[b].link == UNLINKED {
                cut[a].link = cut[b].poly;
                cut[b].link = cut[a].poly;
            }
        }
        i = j;
    }
    cut
}

/// The rings of `tiles` with each split outer edge's pieces in place of
/// it (corners added where it was cut), the vertices shared where they
/// coincide.
fn join(
    tiles: &[Tile],
    (min, params): (Vec3, &NavmeshParams),
    first: &[u32],
    splits: &Splits,
) -> (Rings, Vec<u32>, Vec<[Vec3; 3]>) {
    let mut out = Rings {
        vertices: Vec::new(),
        start: vec![0],
        corners: Vec::new(),
        links: Vec::new(),
    };
    let mut detail_start = vec![0u32];
    let mut detail = Vec::new();
    let mut index: HashMap<[u32; 3], u32> = HashMap::new();
    let mut vertex = |out: &mut Rings, p: Vec3| {
        *index
            .entry(p.to_array().map(f32::to_bits))
            .or_insert_with(|| {
                out.vertices.push(p);
                (out.vertices.len() - 1) as u32
            })
    };
    for (t, tile) in tiles.iter().enumerate() {
        let r = &tile.rings;
        for p in 0..r.start.len() - 1 {
            let (s, e) = (r.start[p] as usize, r.start[p + 1] as usize);
            let whole = first[t] + p as u32;
            for k in s..e {
                let a = r.vertices[r.corners[k] as usize];
                let v = vertex(&mut out, a);
                out.corners.push(v);
                let local = r.links[k];
                let Some(pieces) = splits.get(&(whole, (k - s) as u32)) else {
                    out.links.push(if local == NONE {
                        NONE
                    } else {
                        first[t] + local
                    });
                    continue;
                };
                // The pieces run lo to hi; the edge may run the other way.
                let next = if k + 1 == e { s } else { k + 1 };
                let (ca, cb) = (
                    tile.cells[r.corners[k] as usize],
                    tile.cells[r.corners[next] as usize],
                );
                let on_x = ca.x == cb.x;
                let forward = if on_x { ca.y < cb.y } else { ca.x < cb.x };
                let order: Vec<_> = if forward {
                    pieces.iter().collect()
                } else {
                    pieces.iter().rev().collect()
                };
                for (n, piece) in order.iter().enumerate() {
                    if n > 0 {
                        // The corner where this piece starts, on the line.
                        let (at, up) = if forward {
                            (piece.lo, piece.y[0])
                        } else {
                            (piece.hi, piece.y[1])
                        };
                        let cell = if on_x {
                            UVec2::new(ca.x, at)
                        } else {
                            UVec2::new(at, ca.y)
                        };
                        let v = vertex(&mut out, world(min, params, cell, up - min.y));
                        out.corners.push(v);
                    }
                    out.links.push(piece.link);
                }
            }
            out.start.push(out.corners.len() as u32);
            let rows =
                &tile.detail[tile.detail_start[p] as usize..tile.detail_start[p + 1] as usize];
            detail.extend_from_slice(rows);
            detail_start.push(detail.len() as u32);
        }
    }
    (out, detail_start, detail)
}
