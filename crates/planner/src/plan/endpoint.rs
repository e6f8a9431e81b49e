//! A start or goal as a user gives it: a point, or the name of a marker
//! of the scene.

use std::str::FromStr;

use glam::DVec3;
use octree_core::Scene;

/// A start or goal as a user gives it (`--from`, `--to`, the viewer's
/// command line).
#[derive(Clone, Debug, PartialEq)]
pub enum Endpoint {
    /// A point in the scene's frame (after `--up`).
    Point(DVec3),
    /// The name of a marker node of the scene.
    Marker(String),
}

/// Why a text is no endpoint, or names no marker of the scene. The caller
/// says which endpoint it was (`--from: ...`).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum EndpointError {
    /// Three numbers, not all finite.
    #[error("{0:?} is not a finite point")]
    NotFinite(String),
    /// Comma-separated, but not three numbers.
    #[error("{0:?} is not X,Y,Z (three numbers) or a marker name")]
    NotAPoint(String),
    /// A marker the scene does not have.
    #[error("no marker {name:?}{}", markers_hint(markers))]
    NoMarker {
        /// The name asked for.
        name: String,
        /// The scene's markers.
        markers: Vec<String>,
    },
}

fn markers_hint(markers: &[String]) -> String {
    if markers.is_empty() {
        ": the scene has no markers (give X,Y,Z)".to_owned()
    } else {
        format!("; markers: {}", markers.join(", "))
    }
}

impl FromStr for Endpoint {
    type Err = EndpointError;

    /// `X,Y,Z` (three numbers) or a marker name (anything without a comma).
    fn from_str(text: &str) -> Result<Self, EndpointError> {
        if !text.contains(',') {
            return Ok(Self::Marker(text.to_owned()));
        }
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        let numbers: Option<Vec<f64>> = parts.iter().map(|p| p.parse().ok()).collect();
        match numbers.as_deref() {
            Some(&[x, y, z]) if [x, y, z].iter().all(|c| c.is_finite()) => {
                Ok(Self::Point(DVec3::new(x, y, z)))
            }
            Some(&[_, _, _]) => Err(EndpointError::NotFinite(text.to_owned())),
            _ => Err(EndpointError::NotAPoint(text.to_owned())),
        }
    }
}

impl Endpoint {
    /// The point in the scene's frame.
    ///
    /// # Errors
    /// [`EndpointError::NoMarker`] for a marker the scene does not have,
    /// with the scene's markers.
    pub fn resolve(&self, scene: &Scene) -> Result<DVec3, EndpointError> {
        match self {
            Self::Point(p) => Ok(*p),
            Self::Marker(name) => scene
                .marker(name)
                .map(|m| scene.to_world(m.position))
                .ok_or_else(|| EndpointError::NoMarker {
                    name: name.clone(),
                    markers: scene.markers().iter().map(|m| m.name.clone()).collect(),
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
            "1, 2.5,-3".parse::<Endpoint>().unwrap(),
            Endpoint::Point(DVec3::new(1.0, 2.5, -3.0))
        );
        assert_eq!(
            "S1".parse::<Endpoint>().unwrap(),
            Endpoint::Marker("S1".into())
        );
        for bad in ["1,2", "1,2,x", "1,2,3,4"] {
            let e = bad.parse::<Endpoint>().unwrap_err();
            assert_eq!(e, EndpointError::NotAPoint(bad.to_owned()));
        }
        for bad in ["nan,0,0", "inf,1,1"] {
            let e = bad.parse::<Endpoint>().unwrap_err();
            assert_eq!(e.to_string(), format!("{bad:?} is not a finite point"));
        }
        let none = EndpointError::NoMarker {
            name: "S".into(),
            markers: vec![],
        };
        assert!(none.to_string().ends_with("has no markers (give X,Y,Z)"));
        let some = EndpointError::NoMarker {
            name: "S".into(),
            markers: vec!["A".into(), "B".into()],
        };
        assert_eq!(some.to_string(), "no marker \"S\"; markers: A, B");
    }
}
