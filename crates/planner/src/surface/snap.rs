//! Putting a start or goal on the surface: the nearest point of a face
//! the character may stand on, within the snap distance.

use glam::Vec3;

use super::SurfaceModel;
use crate::collide::closest_on_triangle;
use crate::outcome::Reason;

impl SurfaceModel {
    /// [`SurfaceModel::attach`]'s point: where the graph puts an end
    /// given at `p`, `None` where it puts none.
    pub(crate) fn attach_point(&self, p: Vec3, snap: f32) -> Option<Vec3> {
        self.attach(p, snap).ok().map(|(q, ..)| q)
    }

    /// Moves `p` onto the surface: the nearest allowed point within `snap`
    /// where the body fits, with its face and the distance moved.
    pub(super) fn attach(&self, p: Vec3, snap: f32) -> Result<(Vec3, u32, f32), Reason> {
        // Outside the cube round the scene's bounds (as the octree's root).
        let b = self.scene.bounds();
        let half = 0.5 * b.extent().max_element() + snap;
        if (p - b.center()).abs().cmpgt(Vec3::splat(half)).any() {
            return Err(Reason::OutsideScene);
        }
        let mut near: Vec<(f32, u32, Vec3)> = Vec::new();
        self.bvh.any_in_box(p - snap, p + snap, |t| {
            let q = closest_on_triangle(
                p.as_dvec3(),
                self.scene.triangle(t as usize).map(Vec3::as_dvec3),
            )
            .as_vec3();
            let d = q.distance(p);
            if d <= snap {
                near.push((d, t, q));
            }
            false
        });
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut reason = Reason::OffSurface;
        // The nearest fitting point: each nearby allowed face's closest
        // point, else points round it on the face (rings out to the snap
        // distance), since the closest point may be against a wall.
        let mut best: Option<(f32, u32, Vec3)> = None;
        for &(d, t, q) in &near {
            if best.is_some_and(|b| b.0 <= d) {
                break;
            }
            if self.forbidden_face[t as usize] {
                if reason == Reason::OffSurface {
                    reason = Reason::Forbidden;
                }
                continue;
            }
            let n = self.normal[t as usize];
            // A walker stands on a floor's front, above it.
            if !self.allowed[t as usize] || (!self.body.crawl && (p - q).dot(n) < -self.eps) {
                continue;
            }
            if self.fits(q, t) {
                best = Some((d, t, q));
                continue;
            }
            reason = Reason::InsideGeometry;
            let tri = self.scene.triangle(t as usize).map(Vec3::as_dvec3);
            let u = n.any_orthonormal_vector();
            let v = n.cross(u);
            for ring in 1..=8 {
                let r = snap * ring as f32 / 8.0;
                for k in 0..16 {
                    let a = std::f32::consts::TAU * k as f32 / 16.0;
                    let c = q + (u * a.cos() + v * a.sin()) * r;
                    let c = closest_on_triangle(c.as_dvec3(), tri).as_vec3();
                    let dc = c.distance(p);
                    if dc <= snap && best.is_none_or(|b| dc < b.0) && self.fits(c, t) {
                        best = Some((dc, t, c));
                    }
                }
            }
        }
        best.map(|(d, t, q)| (q, t, d)).ok_or(reason)
    }
}
