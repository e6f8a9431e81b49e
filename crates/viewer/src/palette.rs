//! Every colour the 3D view draws, in one place, so that "a colour used by
//! nothing else" (DESIGN section 6, screenshots) can be checked by reading
//! one file: scene objects are muted (HSV saturation [`OBJECT_SATURATION`]),
//! and no light makes a muted colour saturated, so the fully saturated
//! overlay and path colours below never appear on a shaded surface.

/// An RGBA colour, 8 bits a channel, in the order the GPU reads it.
pub type Rgba = [u8; 4];

/// The clear colour of the 3D view.
pub const BACKGROUND: Rgba = [38, 42, 48, 255];
/// Ground grid lines.
pub const GRID: Rgba = [92, 96, 104, 255];
/// Wireframes of empty octree leaves.
pub const EMPTY_LEAF: Rgba = [0, 200, 255, 255];
/// Wireframes of gray octree leaves.
pub const GRAY_LEAF: Rgba = [255, 150, 0, 255];
/// Triangle-intersection contacts.
pub const CONTACT: Rgba = [255, 240, 0, 255];
/// Surface samples of the paper's sampled mode.
pub const SAMPLE: Rgba = [0, 255, 170, 255];
/// A walker's navigation mesh: polygon borders.
pub const NAVMESH: Rgba = [0, 120, 140, 255];
/// A walker's navigation mesh: the shared edges between polygons.
pub const NAVMESH_PORTAL: Rgba = [120, 255, 0, 255];
/// The start marker.
pub const START: Rgba = [0, 230, 0, 255];
/// The goal marker.
pub const GOAL: Rgba = [230, 0, 0, 255];
/// Path colours, one a character (by its place in the profile file,
/// cycling): fully saturated and far from every other colour here.
pub const PATHS: [Rgba; 4] = [
    [255, 0, 255, 255],
    [140, 0, 255, 255],
    [255, 0, 120, 255],
    [0, 80, 255, 255],
];
/// HSV saturation of object colours (paths and overlays use 1).
pub const OBJECT_SATURATION: f32 = 0.35;

/// The path colour of the character at `index` in the profile file.
#[must_use]
pub fn path_color(index: usize) -> Rgba {
    PATHS[index % PATHS.len()]
}

/// The muted colour of scene object `index`: hues spread by the golden
/// ratio, saturation [`OBJECT_SATURATION`], value 0.85.
#[must_use]
pub fn object_color(index: usize) -> Rgba {
    const GOLDEN: f32 = 0.618_034;
    let hue = (index as f32 * GOLDEN).fract();
    hsv(hue, OBJECT_SATURATION, 0.85)
}

/// HSV (all in `0..=1`) to RGBA.
#[must_use]
pub fn hsv(hue: f32, saturation: f32, value: f32) -> Rgba {
    let h = hue.rem_euclid(1.0) * 6.0;
    let c = value * saturation;
    let x = c * (1.0 - ((h % 2.0) - 1.0).abs());
    let (r, g, b) = match h as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = value - c;
    let byte = |v: f32| ((v + m).clamp(0.0, 1.0) * 255.0).round() as u8;
    [byte(r), byte(g), byte(b), 255]
}

/// An egui colour of `rgba`.
#[must_use]
pub fn to_egui(rgba: Rgba) -> egui::Color32 {
    egui::Color32::from_rgba_unmultiplied(rgba[0], rgba[1], rgba[2], rgba[3])
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Largest channel difference.
    fn distance(a: Rgba, b: Rgba) -> u8 {
        (0..3).map(|i| a[i].abs_diff(b[i])).max().unwrap_or(0)
    }

    #[test]
    fn no_shaded_object_colour_comes_near_an_overlay_colour() {
        let overlays: Vec<Rgba> = PATHS
            .iter()
            .copied()
            .chain([
                EMPTY_LEAF,
                GRAY_LEAF,
                CONTACT,
                SAMPLE,
                NAVMESH,
                NAVMESH_PORTAL,
                START,
                GOAL,
            ])
            .collect();
        for index in 0..500 {
            let base = object_color(index);
            for shade in [0.35_f32, 0.6, 1.0] {
                let lit = base.map(|c| (f32::from(c) * shade).round() as u8);
                for &o in &overlays {
                    assert!(distance(lit, o) > 60, "{lit:?} vs {o:?}");
                }
            }
        }
        for (i, &a) in overlays.iter().enumerate() {
            for &b in &overlays[i + 1..] {
                assert!(distance(a, b) > 60, "{a:?} vs {b:?}");
            }
            assert!(distance(a, BACKGROUND) > 60 && distance(a, GRID) > 60);
        }
    }
}
