//! Parallel code gives the same answers with 1 and 2 threads, on a scene
//! large enough that the parallel branches run. One test in its own binary,
//! so that no other build adds to the process-wide count of parallel
//! branches it reads.

#![allow(clippy::unwrap_used, reason = "test helpers fail loudly")]

use std::sync::Arc;

use octree_core::parallel::branches_taken;
use octree_core::{BuildLimits, OccupancyParams, TriangleParams, UpAxis};
use planner::{PlanOptions, Planner};

/// Flyers, walkers and crawlers on the bundled paper scene 2 (51,604
/// triangles, far above every parallel threshold: 64 triangles for the
/// occupancy and triangle builds, 256 gray leaves for the contact pass, 16
/// buckets for the components) give the same structures and the same
/// answers on 1 and 2 threads, and each role's build takes parallel
/// branches (`octree_core::parallel::branches_taken`).
#[test]
fn every_role_answers_the_same_on_one_and_two_threads_above_the_thresholds() {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let scene = Arc::new(
        octree_core::load(
            root.join("assets/scenes/paper_scene2.glb"),
            &octree_core::LoadOptions::default(),
        )
        .unwrap(),
    );
    let thresholds = [
        OccupancyParams::agent(1.0).parallel_threshold,
        TriangleParams::default().parallel_threshold,
        256,
    ];
    assert!(scene.triangles().len() >= 100 * thresholds.iter().max().unwrap());
    let profiles = planner::Profiles::load(root.join("assets/characters.toml")).unwrap();
    let pools = [1, 2].map(|n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    });
    let marker = |name: &str| scene.to_world(scene.marker(name).unwrap().position);
    for who in ["drone", "rabbit", "squirrel"] {
        let c = profiles.get(who).unwrap();
        let planners: Vec<Planner> = pools
            .iter()
            .map(|pool| {
                let before = branches_taken();
                let p = Planner::new(
                    Arc::clone(&scene),
                    UpAxis::Y,
                    c,
                    2,
                    None,
                    pool,
                    &BuildLimits::default(),
                )
                .unwrap();
                assert!(branches_taken() > before, "{who}: no parallel branch taken");
                p
            })
            .collect();
        assert_eq!(planners[0].tree(), planners[1].tree(), "{who}");
        assert!(planners[0].tree().gray_count() >= 256, "{who}");
        if let [Some(a), Some(b)] = [0, 1].map(|i| planners[i].flight_model()) {
            assert_eq!(a.components(), b.components(), "{who}");
            assert!(a.components().count() > 1, "{who}");
        }
        if let [Some(a), Some(b)] = [0, 1].map(|i| planners[i].surface_model()) {
            let (mut sa, mut sb) = (a.stats, b.stats);
            for s in [&mut sa, &mut sb] {
                (s.build_ms, s.contacts_ms, s.bvh_ms) = (0.0, 0.0, 0.0);
            }
            assert_eq!(sa, sb, "{who}");
        }
        for (from, to) in [("S1", "T1"), ("S2", "T2"), ("T2", "S1")] {
            let runs: Vec<_> = [0, 1]
                .iter()
                .map(|&i| {
                    let mut out = pools[i]
                        .install(|| {
                            planners[i].plan(marker(from), marker(to), &PlanOptions::default())
                        })
                        .unwrap();
                    out.plan_ms = 0.0;
                    out.validate_ms = 0.0;
                    out
                })
                .collect();
            assert_eq!(runs[0], runs[1], "{who} {from} -> {to}");
        }
    }
}
