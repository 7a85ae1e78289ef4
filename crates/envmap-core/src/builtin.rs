//! Built-in environments, generated in code so that envmap works with no files at all.
//!
//! - `builtin:sky`: a sky gradient with a sun, over a ground plane with a grid. The red
//!   line on the ground runs along world X, the blue one along world Z, and they cross
//!   under the origin. The sun sits at [`DirectionalLight::DEFAULT_DIRECTION`], so with
//!   the default light the Phong highlight lines up with the sun's reflection.
//! - `builtin:debug`: each face a flat colour with its name (`+X`, …), a right-pointing
//!   arrow under the name (towards +u) and a dark square in the face's top-left corner
//!   (u = 0, v = 0), so a mirrored or rotated face is obvious at a glance. Colours:
//!   +X red, −X cyan, +Y green, −Y magenta, +Z blue, −Z yellow.
//! - `builtin:room`: a box room ([`ROOM`]) captured from its centre: a tiled floor, a
//!   ceiling with a light panel, four walls of distinct colours each labelled with the
//!   axis it faces (`+X` on the wall at +X, readable from inside), vertical panel lines
//!   a unit apart, a dark skirting board, and a window in the −Z wall that looks out on
//!   the sky. The room is also geometry ([`room_radiance`]): with a local probe of its
//!   own box ([`crate::probe::LocalProbe::room`]) the lookups are exact, and the ray
//!   tracer ([`crate::trace`]) sees the same walls.
//!
//! All are LDR (8-bit sRGB), like most cube maps users bring.

use crate::cube::Face;
use crate::cubemap::CubeMap;
use crate::material::DirectionalLight;
use glam::{Vec3, Vec3Swizzles};

/// The sky, with faces of `size × size`.
pub fn sky(size: u32) -> CubeMap {
    let texel_angle = std::f32::consts::FRAC_PI_2 / size as f32;
    CubeMap::from_fn_linear(size, "builtin:sky", false, |d| sky_radiance(d, texel_angle))
}

/// Linear radiance of the built-in sky along unit world direction `d`; `texel_angle` is
/// the angular size of one texel, used to keep the grid from aliasing.
pub fn sky_radiance(d: Vec3, texel_angle: f32) -> Vec3 {
    let sun_dir = DirectionalLight::DEFAULT_DIRECTION;
    let horizon = Vec3::new(0.70, 0.80, 0.95);
    let haze = Vec3::new(0.62, 0.66, 0.72);
    if d.y >= 0.0 {
        let zenith = Vec3::new(0.06, 0.20, 0.62);
        let mut c = horizon.lerp(zenith, d.y.powf(0.45));
        let cos_sun = d.dot(sun_dir);
        // Disc of about 2.5° radius, a soft edge, and a warm glow around it.
        let disc = smoothstep(0.9988, 0.9992, cos_sun);
        // cos^48 and cos^6 by squaring: no powf in the texel loop (a third of the sky's
        // making time in the browser went to powf).
        let k = cos_sun.max(0.0);
        let k6 = (k * k * k) * (k * k * k);
        let k24 = (k6 * k6) * (k6 * k6);
        let glow = (k24 * k24) * 0.55 + k6 * 0.12;
        c += Vec3::new(1.0, 0.75, 0.45) * glow;
        c = c.lerp(Vec3::new(1.0, 0.97, 0.88), disc);
        c.min(Vec3::ONE)
    } else {
        // Ground plane one unit below the eye.
        let down = -d.y;
        let dist = 1.0 / down;
        let p = d.xz() * dist;
        // Ground distance covered by one texel, stretched towards the horizon.
        let footprint = texel_angle * dist / down.max(1e-3);
        let ground = Vec3::new(0.30, 0.27, 0.22);
        let line = Vec3::new(0.85, 0.85, 0.80);
        let mut c = ground;
        // Unit grid; lines fade out where a texel covers a sizeable part of a cell.
        let fade = (1.0 - footprint * 3.0).clamp(0.0, 1.0);
        let cover = |coord: f32, half_width: f32| -> f32 {
            let dist_to_line = (coord - coord.round()).abs();
            1.0 - smoothstep(half_width - footprint, half_width + footprint, dist_to_line)
        };
        let grid = cover(p.x, 0.02).max(cover(p.y, 0.02)) * fade;
        c = c.lerp(line, grid);
        // Axis lines: red along X (z = 0), blue along Z (x = 0).
        let axis = |coord: f32| 1.0 - smoothstep(0.05 - footprint, 0.05 + footprint, coord.abs());
        c = c.lerp(Vec3::new(0.85, 0.08, 0.06), axis(p.y) * fade.max(0.3));
        c = c.lerp(Vec3::new(0.08, 0.25, 0.90), axis(p.x) * fade.max(0.3));
        // Haze towards the horizon: (1 - down)^12 by squaring, as the glow's powers.
        let a = 1.0 - down;
        let a6 = (a * a * a) * (a * a * a);
        c.lerp(haze, a6 * a6)
    }
}

/// The built-in room: an axis-aligned box and the point its cube map is captured from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RoomGeometry {
    /// Lower corner (the floor is at `min.y`).
    pub min: Vec3,
    /// Upper corner (the ceiling is at `max.y`).
    pub max: Vec3,
    /// Where the cube map is captured: the box's centre.
    pub capture: Vec3,
}

/// The room: 10 × 5 × 10 units, its floor one unit below the origin, so that the default
/// unit sphere rests on the floor 1.5 units below the capture point and the default
/// camera stands inside.
pub const ROOM: RoomGeometry = RoomGeometry {
    min: Vec3::new(-5.0, -1.0, -5.0),
    max: Vec3::new(5.0, 4.0, 5.0),
    capture: Vec3::new(0.0, 1.5, 0.0),
};

/// Sub-texel samples a side when the room's cube map is captured: its tiles and letters
/// are hard-edged, so each texel averages 3 × 3 of them.
const ROOM_SUPERSAMPLING: u32 = 3;

/// The room's cube map, captured from [`RoomGeometry::capture`], with faces of
/// `size × size`.
pub fn room(size: u32) -> CubeMap {
    CubeMap::from_fn_linear_supersampled(size, ROOM_SUPERSAMPLING, "builtin:room", false, |d| {
        let (_, t_far) = crate::geometry::slabs(ROOM.capture, d, ROOM.min, ROOM.max);
        let t = if t_far > 0.0 { t_far } else { 0.0 };
        room_radiance(ROOM.capture + t * d, d)
    })
}

/// Linear radiance leaving the room's surface at point `p` (on the box) towards a viewer
/// looking along `d` (only the window, which shows the sky behind it, depends on `d`).
pub fn room_radiance(p: Vec3, d: Vec3) -> Vec3 {
    let (lo, hi) = (ROOM.min, ROOM.max);
    // The face p lies on: the coordinate nearest its bound.
    let gaps = [
        (p.x - lo.x).abs(),
        (hi.x - p.x).abs(),
        (p.y - lo.y).abs(),
        (hi.y - p.y).abs(),
        (p.z - lo.z).abs(),
        (hi.z - p.z).abs(),
    ];
    let face = (0..6).min_by(|&a, &b| gaps[a].total_cmp(&gaps[b])).unwrap_or(0);
    match face {
        2 => floor(p.x, p.z),
        3 => ceiling(p.x, p.z),
        _ => {
            // (a, height): a runs left to right as seen from inside, facing the wall.
            let (a, label, base) = match face {
                0 => (-p.z, "-X", Vec3::new(0.16, 0.42, 0.22)),
                1 => (p.z, "+X", Vec3::new(0.55, 0.13, 0.10)),
                4 => (p.x, "-Z", Vec3::new(0.70, 0.52, 0.16)),
                _ => (-p.x, "+Z", Vec3::new(0.12, 0.22, 0.55)),
            };
            if face == 4
                && let Some(c) = window(a, p.y, d)
            {
                return c;
            }
            wall(a, p.y - lo.y, label, base)
        }
    }
}

/// Floor tiles a unit square, in two colours, with grout between.
fn floor(x: f32, z: f32) -> Vec3 {
    let grout = |t: f32| (t - t.round()).abs() < 0.025;
    if grout(x) || grout(z) {
        return Vec3::new(0.08, 0.08, 0.08);
    }
    if (x.floor() as i32 + z.floor() as i32).rem_euclid(2) == 0 {
        Vec3::new(0.72, 0.66, 0.55)
    } else {
        Vec3::new(0.36, 0.16, 0.09)
    }
}

/// Off-white, with a light panel over the room's middle and beams two units apart.
fn ceiling(x: f32, z: f32) -> Vec3 {
    if x.abs() < 1.5 && z.abs() < 1.5 {
        return Vec3::new(1.0, 0.98, 0.92);
    }
    let beam = |t: f32| (t * 0.5 - (t * 0.5).round()).abs() < 0.04;
    if beam(x) || beam(z) { Vec3::new(0.45, 0.42, 0.38) } else { Vec3::new(0.78, 0.78, 0.76) }
}

/// A wall at horizontal position `a` and `h` above the floor: its colour, panel lines a
/// unit apart, a skirting board, and its label centred at eye height.
fn wall(a: f32, h: f32, label: &str, base: Vec3) -> Vec3 {
    let ink = Vec3::new(0.03, 0.03, 0.04);
    if h < 0.3 {
        return Vec3::new(0.10, 0.07, 0.05);
    }
    // Label: 5 × 7 glyphs, cells of 0.22 units, centred at a = 0 and 2.5 units up.
    let glyphs: [&[&str; 7]; 2] = {
        let mut chars = label.chars().filter_map(glyph);
        let first = chars.next().unwrap_or(&ARROW_RIGHT);
        [first, chars.next().unwrap_or(first)]
    };
    let cell = 0.22;
    let (x0, y0) = (-cell * 11.0 / 2.0, -(2.5 + cell * 3.5));
    if bitmap_hit(&glyphs, a, -h, x0, y0, cell) == Some(1.0) {
        return ink;
    }
    if (a - a.round()).abs() < 0.02 {
        return base * 0.6;
    }
    base
}

/// The window in the −Z wall, `a` across and `y` up: the sky seen along `d` through the
/// panes, inside a white frame with a cross of mullions; `None` outside it.
fn window(a: f32, y: f32, d: Vec3) -> Option<Vec3> {
    let (a0, a1, y0, y1) = (1.5, 4.0, 0.2, 3.0);
    if !(a0..=a1).contains(&a) || !(y0..=y1).contains(&y) {
        return None;
    }
    let frame = 0.08;
    let (am, ym) = ((a0 + a1) / 2.0, (y0 + y1) / 2.0);
    let edge = a - a0 < frame || a1 - a < frame || y - y0 < frame || y1 - y < frame;
    let mullion = (a - am).abs() < frame / 2.0 || (y - ym).abs() < frame / 2.0;
    if edge || mullion {
        return Some(Vec3::new(0.92, 0.92, 0.9));
    }
    // The sky's grid filter needs some footprint: a small one, for a sharp view.
    Some(sky_radiance(d.normalize(), 0.002))
}

fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// The sRGB colour of each debug face, in layer order.
pub const DEBUG_COLORS: [[u8; 3]; 6] =
    [[220, 40, 40], [40, 190, 205], [50, 190, 60], [190, 50, 190], [50, 90, 230], [230, 205, 40]];

/// The debug cube, with faces of `size × size`.
pub fn debug(size: u32) -> CubeMap {
    let n = size as usize;
    let mut data = vec![0u8; 6 * n * n * 4];
    for face in Face::ALL {
        let base = DEBUG_COLORS[face.layer()];
        let label = face.label();
        let out = &mut data[face.layer() * n * n * 4..][..n * n * 4];
        for y in 0..n {
            for x in 0..n {
                // 4×4 supersampling of the ink coverage keeps glyph edges smooth.
                let mut ink = 0.0;
                for sy in 0..4 {
                    for sx in 0..4 {
                        let u = (x as f32 + (sx as f32 + 0.5) / 4.0) / size as f32;
                        let v = (y as f32 + (sy as f32 + 0.5) / 4.0) / size as f32;
                        ink += debug_ink(label, u, v) / 16.0;
                    }
                }
                let dark = [15.0, 15.0, 20.0];
                let px = &mut out[(y * n + x) * 4..][..4];
                for k in 0..3 {
                    px[k] = (base[k] as f32 * (1.0 - ink) + dark[k] * ink).round() as u8;
                }
                px[3] = 255;
            }
        }
    }
    CubeMap::from_srgb8(size, data, "builtin:debug").expect("six faces")
}

/// How much dark ink covers face position `(u, v)`: 0 or 1 (or a faint 0.35 for the
/// guide grid).
fn debug_ink(label: &str, u: f32, v: f32) -> f32 {
    // Border and corner marker.
    if !(0.012..=0.988).contains(&u) || !(0.012..=0.988).contains(&v) {
        return 1.0;
    }
    if u < 0.12 && v < 0.12 {
        return 1.0;
    }
    // Label: glyphs of 5×7 cells with one empty column between, centred, 0.5 wide.
    let glyphs: Vec<&[&str; 7]> = label.chars().filter_map(glyph).collect();
    let cols = glyphs.len() * 6 - 1;
    let cell = 0.5 / cols as f32;
    let (x0, y0) = (0.5 - cell * cols as f32 / 2.0, 0.42 - cell * 3.5);
    if let Some(hit) = bitmap_hit(&glyphs, u, v, x0, y0, cell) {
        return hit;
    }
    // Arrow under the label, pointing to +u.
    let arrow_cell = cell * 0.8;
    let (ax, ay) = (0.5 - arrow_cell * 3.5, y0 + cell * 7.0 + cell * 1.5);
    if let Some(hit) = bitmap_hit(&[&ARROW_RIGHT], u, v, ax, ay, arrow_cell) {
        return hit;
    }
    // A faint 8×8 guide grid.
    let g = |t: f32| ((t * 8.0) - (t * 8.0).round()).abs() < 0.02;
    if g(u) || g(v) { 0.35 } else { 0.0 }
}

/// Ink of a row of bitmap glyphs whose top-left is `(x0, y0)` with square cells of
/// `cell`; `None` outside the glyphs' box.
fn bitmap_hit(glyphs: &[&[&str; 7]], u: f32, v: f32, x0: f32, y0: f32, cell: f32) -> Option<f32> {
    let cx = ((u - x0) / cell).floor();
    let cy = ((v - y0) / cell).floor();
    if !(0.0..7.0).contains(&cy) || cx < 0.0 {
        return None;
    }
    let (cx, cy) = (cx as usize, cy as usize);
    let mut col = cx;
    for g in glyphs {
        let w = g[0].len();
        if col < w {
            return Some(if g[cy].as_bytes()[col] == b'#' { 1.0 } else { 0.0 });
        }
        if col == w {
            return Some(0.0);
        }
        col -= w + 1;
    }
    None
}

fn glyph(c: char) -> Option<&'static [&'static str; 7]> {
    Some(match c {
        '+' => &[".....", "..#..", "..#..", "#####", "..#..", "..#..", "....."],
        '-' => &[".....", ".....", ".....", "#####", ".....", ".....", "....."],
        'X' => &["#...#", "#...#", ".#.#.", "..#..", ".#.#.", "#...#", "#...#"],
        'Y' => &["#...#", "#...#", ".#.#.", "..#..", "..#..", "..#..", "..#.."],
        'Z' => &["#####", "....#", "...#.", "..#..", ".#...", "#....", "#####"],
        _ => return None,
    })
}

const ARROW_RIGHT: [&str; 7] = ["...#...", "....#..", ".....#.", "#######", ".....#.", "....#..", "...#..."];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::srgb8_to_linear;

    #[test]
    fn sky_has_sun_ground_and_axes() {
        let sun = sky_radiance(DirectionalLight::DEFAULT_DIRECTION, 0.003);
        assert!(sun.min_element() > 0.85, "sun {sun}");
        let zenith = sky_radiance(Vec3::Y, 0.003);
        assert!(zenith.z > zenith.x * 3.0, "zenith is blue: {zenith}");
        // Straight down is the crossing of the two axis lines (blue drawn last).
        let below = sky_radiance(Vec3::NEG_Y, 0.003);
        assert!(below.z > 0.5 && below.x < 0.2, "{below}");
        // Ground along the red line (z = 0, x = 3) is red.
        let red = sky_radiance(Vec3::new(3.0, -1.0, 0.0).normalize(), 0.003);
        assert!(red.x > 0.5 && red.z < 0.2, "{red}");
        // Plain ground between grid lines is dark.
        let plain = sky_radiance(Vec3::new(0.5, -1.0, 0.5).normalize(), 0.003);
        assert!(plain.max_element() < 0.4, "{plain}");
    }

    #[test]
    fn debug_faces_are_distinct_and_labelled() {
        let cube = debug(64);
        for face in Face::ALL {
            // Background colour near the right edge, halfway down.
            let bg = cube.texel(face, 50, 20);
            assert!((bg - srgb8_to_linear(DEBUG_COLORS[face.layer()])).abs().max_element() < 1e-6);
            // Top-left corner marker is dark, top-right corner is not.
            assert!(cube.texel(face, 3, 3).max_element() < 0.01);
            assert!(cube.texel(face, 60, 3).max_element() > 0.1);
            // Some ink in the label's box.
            let ink = (16..48)
                .flat_map(|x| (18..36).map(move |y| (x, y)))
                .filter(|&(x, y)| cube.texel(face, x, y).max_element() < 0.01)
                .count();
            assert!(ink > 40, "{face}: {ink}");
        }
    }
}
