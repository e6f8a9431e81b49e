//! Paths after scene edits (`Planner::recheck`, `Planner::repair`): a
//! path through a doorway holds on its own scene and on one where a far
//! crate moved; with the door back it does not (the walker's box meets
//! the door, the flyer's box too), and the repair plans anew from where
//! the character is: `unreachable` for the walker, over the wall for the
//! flyer; past the door the rest of the path still holds; with the floor
//! under it removed a walker's waypoint lies on no face.

mod scenes;

use std::sync::Arc;

use glam::DVec3;
use octree_core::{Placement, SceneEdit};
use planner::{PathInvalid, PlanOptions, Planner, Repair, Status};

fn remove(name: &str) -> SceneEdit {
    SceneEdit::Remove(name.to_owned())
}

#[test]
fn a_walk_through_the_doorway_is_repaired_when_the_door_comes_back() {
    let closed = Arc::new(scenes::door_room());
    let open = Arc::new(closed.edited(&[remove("door")]).unwrap());
    let c = scenes::room_walker();
    let on_open = Planner::builder(Arc::clone(&open), &c).build().unwrap();
    let (s, g) = (DVec3::new(-5.0, 0.0, 0.0), DVec3::new(5.0, 0.0, 0.0));
    let path = on_open.plan(s, g, &scenes::no_partial()).unwrap();
    assert_eq!(path.status, Status::Found);
    // On its own scene the path holds (it passed the same check).
    on_open.recheck(&path).unwrap();

    // A crate moved in a far corner changes nothing on the way.
    let shifted = Arc::new(
        open.edited(&[SceneEdit::Move {
            name: "crate".into(),
            placement: Placement {
                translation: DVec3::new(0.0, 0.0, 0.5),
                ..Placement::default()
            },
        }])
        .unwrap(),
    );
    let on_shifted = Planner::builder(Arc::clone(&shifted), &c).build().unwrap();
    on_shifted.recheck(&path).unwrap();
    assert_eq!(
        on_shifted.repair(&path, s, &scenes::no_partial()).unwrap(),
        Repair::Valid
    );

    // The door back: the walker's box meets it.
    let on_closed = Planner::builder(Arc::clone(&closed), &c).build().unwrap();
    let why = on_closed.recheck(&path).unwrap_err();
    assert!(matches!(why, PathInvalid::Surface(_)), "{why}");
    match on_closed.repair(&path, s, &scenes::no_partial()).unwrap() {
        Repair::Replanned(again, plan) => {
            assert_eq!(again, why);
            assert_eq!(plan.status, Status::Unreachable);
        }
        Repair::Valid => panic!("the door stands in the way"),
    }
    // Past the door, the rest of the path still holds.
    let past = path
        .waypoints
        .iter()
        .map(|&p| DVec3::from(p))
        .find(|p| p.x > 1.0)
        .unwrap_or(g);
    assert_eq!(
        on_closed
            .repair(&path, past, &scenes::no_partial())
            .unwrap(),
        Repair::Valid
    );

    // Without the floor east of the wall the waypoints there lie on no
    // face.
    let floorless = Arc::new(open.edited(&[remove("floor-east")]).unwrap());
    let on_floorless = Planner::builder(Arc::clone(&floorless), &c)
        .build()
        .unwrap();
    let why = on_floorless.recheck(&path).unwrap_err();
    let PathInvalid::NoSurface(i) = why else {
        panic!("{why}");
    };
    assert!(path.waypoints[i][0] > 0.0, "{:?}", path.waypoints[i]);
}

#[test]
fn a_flight_through_the_doorway_goes_over_the_wall_once_the_door_is_back() {
    let closed = Arc::new(scenes::door_room());
    let open = Arc::new(closed.edited(&[remove("door")]).unwrap());
    let c = scenes::room_flyer();
    let on_open = Planner::builder(Arc::clone(&open), &c).build().unwrap();
    let (s, g) = (DVec3::new(-5.0, 1.0, 0.0), DVec3::new(5.0, 1.0, 0.0));
    let path = on_open.plan(s, g, &PlanOptions::default()).unwrap();
    assert_eq!(path.status, Status::Found);
    assert!(
        (path.length.unwrap() - 10.0).abs() < 0.05,
        "{:?}",
        path.length
    );
    on_open.recheck(&path).unwrap();

    let on_closed = Planner::builder(Arc::clone(&closed), &c).build().unwrap();
    let why = on_closed.recheck(&path).unwrap_err();
    let PathInvalid::Collision { triangle, .. } = why else {
        panic!("{why}");
    };
    let door = closed.object_by_name("door").unwrap();
    assert_eq!(closed.triangle_objects()[triangle as usize], door);
    let Repair::Replanned(_, plan) = on_closed.repair(&path, s, &PlanOptions::default()).unwrap()
    else {
        panic!("the door stands in the way");
    };
    assert_eq!(plan.status, Status::Found);
    // Over the 3 m wall: up past its top and down again, at least the
    // two legs to its edges with the box's half height over it
    // (2 x |(4.65, 2.25)| = 10.33).
    let top = plan.waypoints.iter().map(|p| p[1]).fold(f64::MIN, f64::max);
    assert!(top > 3.0, "{top}");
    let length = plan.length.unwrap();
    assert!(length > 10.33 && length < 11.5, "{length}");
    on_closed.recheck(&plan).unwrap();
}
