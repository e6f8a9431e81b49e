//! The text reports the commands print without `--json`.

use std::fmt::Write as _;

use planner::movingai::Report;
use planner::octree_build::BuildReport;
use planner::summary::SceneSummary;
use planner::{CacheUse, Setup};

use crate::commands::{BatchReport, PlanReport};

/// `planner info`.
pub(crate) fn scene_summary(s: &SceneSummary) -> String {
    let mut out = String::new();
    let [x0, y0, z0] = s.bounds.min;
    let [x1, y1, z1] = s.bounds.max;
    let dropped: usize = s.dropped_triangles.values().sum();
    let _ = writeln!(out, "scene      {} (up {})", s.file, s.up);
    let _ = writeln!(
        out,
        "triangles  {} kept, {} dropped {:?}",
        s.triangles, dropped, s.dropped_triangles
    );
    let _ = writeln!(out, "vertices   {}", s.vertices);
    let _ = writeln!(out, "objects    {}", s.objects);
    for name in s.object_names.iter().take(10) {
        let _ = writeln!(out, "           {name}");
    }
    if s.objects > 10 {
        let _ = writeln!(out, "           ... and {} more", s.objects - 10);
    }
    let _ = writeln!(out, "markers    {}", s.markers.len());
    for m in &s.markers {
        let [x, y, z] = m.position;
        let _ = writeln!(out, "           {} at ({x:.4}, {y:.4}, {z:.4})", m.name);
    }
    let _ = writeln!(
        out,
        "bounds     ({x0:.4}, {y0:.4}, {z0:.4}) .. ({x1:.4}, {y1:.4}, {z1:.4})"
    );
    let _ = writeln!(out, "eps        {:.3e} m", s.eps);
    let _ = write!(out, "loaded in  {:.1} ms", s.load_ms);
    out
}

/// `planner build`.
pub(crate) fn build_report(r: &BuildReport) -> String {
    format!(
        "{} octree built in {:.1} ms on {} threads\nleaves     {} ({} gray, {} empty), deepest level {} (cells {:.4} m, root {:.3} m)\nbytes      {} ({:.2} per leaf)\npayload    {}{}",
        r.mode,
        r.build_ms,
        r.threads,
        r.leaves,
        r.gray_leaves,
        r.empty_leaves,
        r.max_depth,
        r.cell_size,
        r.root_size,
        r.bytes,
        r.bytes_per_leaf,
        r.payload,
        match (r.contacts, r.contacts_ms) {
            (Some(n), Some(ms)) => format!("\ncontacts   {n} between objects ({ms:.1} ms)"),
            _ => String::new(),
        }
    ) + &match (
        r.components,
        r.sealed_components,
        r.components_bytes,
        r.components_ms,
    ) {
        (Some(n), Some(sealed), Some(bytes), Some(ms)) => {
            format!("\ncomponents {n} ({sealed} sealed), {bytes} bytes ({ms:.1} ms)")
        }
        _ => String::new(),
    } + &match (r.graph_bytes, r.graph_ms) {
        (Some(bytes), Some(ms)) => format!("\ngraph      {bytes} bytes ({ms:.1} ms)"),
        _ => String::new(),
    } + &r.navmesh.as_ref().map_or_else(String::new, |n| {
        format!(
            "\nnavmesh    {} polygons, {} bytes ({:.1} ms)",
            n.polygons, n.bytes, n.build_ms
        )
    }) + &r.saved.as_ref().map_or_else(String::new, |s| {
        format!(
            "\nsaved      {} ({} bytes, {:.1} ms)",
            s.path, s.file_bytes, s.save_ms
        )
    })
}

/// `planner movingai`.
pub(crate) fn movingai_report(r: &Report) -> String {
    let worst = r.worst.map_or_else(String::new, |w| {
        let [a, b, c] = w.start;
        let [d, e, f] = w.goal;
        format!(" ({a} {b} {c} to {d} {e} {f})")
    });
    let bound = if r.grid_checks > 0 {
        format!(
            "; grid bound checked {} paths ({:.0} voxels expanded on average), replaced {}",
            r.grid_checks, r.mean_grid_voxels, r.grid_replaced
        )
    } else {
        String::new()
    };
    format!(
        "{} mode: {} of {} solved, {} mismatches; ratio mean {:.6} max {:.6}{worst}; per problem p50 {:.2} ms, p95 {:.2} ms, max {:.2} ms; {:.0} nodes expanded on average{bound}; loaded in {:.0} ms",
        r.mode,
        r.solved,
        r.problems,
        r.mismatches,
        r.mean_ratio,
        r.max_ratio,
        r.p50_ms,
        r.p95_ms,
        r.max_ms,
        r.mean_expanded,
        r.load_ms
    )
}

/// `planner plan`.
pub(crate) fn plan_report(report: &PlanReport) -> String {
    let p = &report.plan;
    let mut out = format!("{} ({}): {}", p.character, p.role, p.status);
    if let Some(r) = p.reason {
        let _ = write!(out, " ({r})");
    }
    if let Some(len) = p.length {
        let _ = write!(out, ", {len:.3} m, {} waypoints", p.waypoints.len());
    }
    if let Some(check) = p.validated {
        let _ = write!(out, ", validated ({})", check.replace('_', " "));
    }
    let _ = write!(
        out,
        "\nsearch {:.2} ms, {} expanded, {} line-of-sight or move tests; check {:.2} ms",
        p.plan_ms, p.expanded, p.los_tests, p.validate_ms
    );
    if p.start_snapped || p.goal_snapped {
        let _ = write!(
            out,
            "\nsnapped: start {}, goal {} (up to {:.3} m)",
            p.start_snapped, p.goal_snapped, p.snap_distance
        );
    }
    let _ = write!(out, "\nload {:.1} ms", report.load_ms);
    if let (Some(n), Some(ms)) = (report.edits, report.setup.update_ms) {
        let _ = write!(out, ", {} applied in {ms:.1} ms", edits_word(n));
    }
    let _ = write!(out, "; {}", setup(&report.setup));
    out
}

/// `planner batch`.
pub(crate) fn batch_report(report: &BatchReport) -> String {
    let s = &report.summary;
    format!(
        "{} queries: {} found, {} partial, {} failed; plan p50 {:.3} ms, p95 {:.3} ms, max {:.3} ms\nsetup: {}",
        s.queries,
        s.found,
        s.partial,
        s.failed,
        s.p50_ms,
        s.p95_ms,
        s.max_ms,
        setup(&report.setup)
    ) + &report
        .edits
        .zip(report.setup.update_ms)
        .map(|(n, ms)| format!("\n{} applied in {ms:.1} ms", edits_word(n)))
        .unwrap_or_default()
}

/// "1 edit", "2 edits".
fn edits_word(n: usize) -> String {
    if n == 1 {
        "1 edit".to_owned()
    } else {
        format!("{n} edits")
    }
}

/// How the planner was set up.
fn setup(s: &Setup) -> String {
    let mut out = format!(
        "octree {:?}: build {:.1} ms on {} threads",
        s.cache, s.build_ms, s.threads
    );
    if let Some(ms) = s.store_read_ms {
        let _ = write!(out, ", read {ms:.1} ms");
    }
    if let Some(ms) = s.store_write_ms {
        let _ = write!(out, ", write {ms:.1} ms");
    }
    let _ = write!(out, ", check BVH {:.1} ms", s.bvh_ms);
    if let (Some(ms), Some(bytes)) = (s.graph_ms, s.graph_bytes) {
        let _ = write!(
            out,
            ", free-leaf graph {:.1} MB {ms:.1} ms",
            bytes as f64 / 1e6
        );
    }
    if let (Some(ms), Some(bytes)) = (s.landmarks_ms, s.landmarks_bytes) {
        let _ = write!(out, ", landmarks {:.1} MB {ms:.1} ms", bytes as f64 / 1e6);
    }
    if let (Some(ms), Some(polygons)) = (s.navmesh_ms, s.navmesh_polygons) {
        let how = match s.navmesh_cache {
            Some(CacheUse::Hit) => " (read)",
            Some(CacheUse::Written | CacheUse::Rebuilt) => " (built, saved)",
            _ => "",
        };
        let _ = write!(out, ", navigation mesh {polygons} polygons {ms:.1} ms{how}");
    }
    if let Some(g) = &s.surface {
        let _ = write!(
            out,
            "\nsurface graph: {} faces allowed ({} forbidden), {} nodes ({} blocked), {} moves, {} links, {} contacts, spacing {:.3} m, {:.1} MB, {:.1} ms",
            g.allowed_faces,
            g.forbidden_faces,
            g.nodes,
            g.blocked_nodes,
            g.arcs,
            g.links,
            g.contacts,
            g.spacing,
            g.bytes as f64 / 1e6,
            g.build_ms
        );
    }
    out
}
