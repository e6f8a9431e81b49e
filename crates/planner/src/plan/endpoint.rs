//! A start or goal as a user gives it: a point, or the name of a marker
//! of the scene.

use glam::DVec3;
use octree_core::Scene;

use super::PlanError;

/// A start or goal as the command line takes it.
#[derive(Clone, Debug, PartialEq)]
pub enum Endpoint {
    /// A point in the scene's frame (after `--up`).
    Point(DVec3),
    /// The name of a marker node of the scene.
    Marker(String),
}

impl Endpoint {
    /// `X,Y,Z` (three numbers) or a marker name (anything without a comma).
    ///
    /// # Errors
    /// [`PlanError::Endpoint`] for a comma-separated text that is not three
    /// finite numbers.
    pub fn parse(what: &'static str, text: &str) -> Result<Self, PlanError> {
        if !text.contains(',') {
            return Ok(Self::Marker(text.to_owned()));
        }
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let numbers: Option<Vec<f64>> = parts.iter().map(|p| p.parse().ok()).collect();
        match numbers.as_deref() {
            Some(&[x, y, z]) if [x, y, z].iter().all(|c| c.is_finite()) => {
                Ok(Self::Point(DVec3::new(x, y, z)))
            }
            Some(&[_, _, _]) => Err(PlanError::Endpoint {
                what,
                message: format!("{text:?} is not a finite point"),
            }),
            _ => Err(PlanError::Endpoint {
                what,
                message: format!("{text:?} is not X,Y,Z (three numbers) or a marker name"),
            }),
        }
    }

    /// The point in the scene's frame.
    ///
    /// # Errors
    /// [`PlanError::Endpoint`] for an unknown marker, listing the markers.
    pub fn resolve(&self, what: &'static str, scene: &Scene) -> Result<DVec3, PlanError> {
        match self {
            Self::Point(p) => Ok(*p),
            Self::Marker(name) => scene
                .marker(name)
                .map(|m| scene.to_world(m.position))
                .ok_or_else(|| {
                    let names: Vec<&str> =
                        scene.markers().iter().map(|m| m.name.as_str()).collect();
                    PlanError::Endpoint {
                        what,
                        message: if names.is_empty() {
                            format!("no marker {name:?}: the scene has no markers (give X,Y,Z)")
                        } else {
                            format!("no marker {name:?}; markers: {}", names.join(", "))
                        },
                    }
                }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_parse_points_and_markers() {
        assert_eq!(
            Endpoint::parse("--from", "1, 2.5,-3").unwrap(),
            Endpoint::Point(DVec3::new(1.0, 2.5, -3.0))
        );
        assert_eq!(
            Endpoint::parse("--from", "S1").unwrap(),
            Endpoint::Marker("S1".into())
        );
        for bad in ["1,2", "1,2,x", "1,2,3,4", "nan,0,0", "inf,1,1"] {
            let e = Endpoint::parse("--to", bad).unwrap_err().to_string();
            assert!(e.starts_with("--to: "), "{e}");
        }
    }
}
