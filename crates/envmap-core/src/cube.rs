//! Cube-map geometry: which face and texel a direction hits, and back.
//!
//! A cube map stores six square images, the *faces*, in the layer order that Vulkan,
//! WebGPU, D3D and OpenGL share: +X, −X, +Y, −Y, +Z, −Z. A lookup direction
//! `c = (x, y, z)` selects the face of its dominant axis (the *major axis* `ma`) and a
//! position `(s, t)` on it from this table (Vulkan spec, "Cube Map Face Selection";
//! WebGPU defers to the same table):
//!
//! | face | `ma` | `s`  | `t`  |
//! |------|------|------|------|
//! | +X   | +x   | −z   | −y   |
//! | −X   | −x   | +z   | −y   |
//! | +Y   | +y   | +x   | +z   |
//! | −Y   | −y   | +x   | −z   |
//! | +Z   | +z   | +x   | −y   |
//! | −Z   | −z   | −x   | −y   |
//!
//! `u = (s / |ma| + 1) / 2` and `v = (t / |ma| + 1) / 2`, with `u` growing to the right
//! and `v` growing **down** the stored image (row 0 is `v = 0`).
//!
//! **Ties.** On an edge or corner two or three components share the largest magnitude.
//! The rule here: X wins over Y and Z, Y wins over Z (the first of x, y, z, in that
//! order, whose magnitude is the largest). The sign of the winning component picks the
//! positive face when it is `>= 0`. A zero or non-finite direction has no face; it maps
//! to the centre of +X so that callers on the hot path never see a panic.
//!
//! **Cube space versus world space.** The face table is left-handed: seen from inside the
//! cube, with +Y up, the +X face has −Z on its right. Our world is right-handed, so the
//! world direction `d` is mirrored in z before the lookup, `c = (d.x, d.y, −d.z)`
//! ([`world_to_cube`]). That single reflection is what makes a face set authored for
//! OpenGL-style viewers look unmirrored, with continuous seams, in our skybox. With it the
//! default camera, looking down world −Z, sees the +Z face (`posz`, "front").
//!
//! **Other tools' conventions** ([`Convention`]). The mirror is a choice each tool makes.
//! Bevy mirrors z as envmap does. Unity and Babylon.js are left-handed with +Z forward;
//! their direction `(x, y, z)` is envmap's `(x, y, −z)`, and they look it up unmirrored,
//! which is the same texel: the same face set looks the same in all four. three.js
//! mirrors **x** instead (`flipEnvMap`): `(−x, y, z)`. The two mirrors differ by a half
//! turn about +Y, so a cube map moved between envmap and three.js looks turned by 180°;
//! [`Convention::ThreeJs`] turns envmap's lookups to match.

use glam::{Mat3, Mat4, Vec2, Vec3, Vec4};
use serde::{Deserialize, Serialize};

/// Whose world-to-cube mapping lookups follow (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Convention {
    /// envmap's own, and Bevy's, Unity's and Babylon.js's: cube `(x, y, −z)` for world
    /// `(x, y, z)`; the default camera sees the +Z face.
    #[default]
    Envmap,
    /// three.js's: cube `(−x, y, z)`; the default camera sees the −Z face.
    ThreeJs,
}

impl Convention {
    /// Every convention.
    pub const ALL: [Convention; 2] = [Convention::Envmap, Convention::ThreeJs];

    /// The turn about +Y, in degrees, that takes envmap's lookup to this one's: mirroring x
    /// is mirroring z after a half turn.
    pub fn turn_deg(self) -> f32 {
        match self {
            Convention::Envmap => 0.0,
            Convention::ThreeJs => 180.0,
        }
    }

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Convention::Envmap => "envmap",
            Convention::ThreeJs => "threejs",
        }
    }

    /// Parse a command-line name (`three.js` and `three` are accepted too).
    pub fn parse(s: &str) -> Option<Convention> {
        match s.to_ascii_lowercase().as_str() {
            "envmap" | "bevy" | "unity" | "babylon" => Some(Convention::Envmap),
            "threejs" | "three.js" | "three" => Some(Convention::ThreeJs),
            _ => None,
        }
    }

    /// The cube-space direction this convention looks up for unit world direction `d`.
    pub fn world_to_cube(self, d: Vec3) -> Vec3 {
        match self {
            Convention::Envmap => world_to_cube(d),
            Convention::ThreeJs => Vec3::new(-d.x, d.y, d.z),
        }
    }
}

/// The faces' file names in layer order ([`Face::file_name`]), the first naming scheme a
/// folder of six faces is read by.
pub const FACE_FILE_NAMES: [&str; 6] = ["posx", "negx", "posy", "negy", "posz", "negz"];

/// One of the six faces of a cube map, in GPU layer order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Face {
    /// Layer 0, +X.
    PosX = 0,
    /// Layer 1, −X.
    NegX = 1,
    /// Layer 2, +Y.
    PosY = 2,
    /// Layer 3, −Y.
    NegY = 3,
    /// Layer 4, +Z.
    PosZ = 4,
    /// Layer 5, −Z.
    NegZ = 5,
}

impl Face {
    /// All faces in GPU layer order.
    pub const ALL: [Face; 6] = [Face::PosX, Face::NegX, Face::PosY, Face::NegY, Face::PosZ, Face::NegZ];

    /// The array layer of this face in a cube texture.
    pub fn layer(self) -> usize {
        self as usize
    }

    /// The face stored at `layer`, if `layer < 6`.
    pub fn from_layer(layer: usize) -> Option<Face> {
        Face::ALL.get(layer).copied()
    }

    /// A short label such as `"+X"`.
    pub fn label(self) -> &'static str {
        match self {
            Face::PosX => "+X",
            Face::NegX => "-X",
            Face::PosY => "+Y",
            Face::NegY => "-Y",
            Face::PosZ => "+Z",
            Face::NegZ => "-Z",
        }
    }

    /// The face's file name without extension, as a folder of six faces names it
    /// (`posx` ... `negz`; `px` ... `nz` is read too).
    pub fn file_name(self) -> &'static str {
        FACE_FILE_NAMES[self.layer()]
    }

    /// The outward axis of this face in cube space.
    pub fn axis(self) -> Vec3 {
        match self {
            Face::PosX => Vec3::X,
            Face::NegX => Vec3::NEG_X,
            Face::PosY => Vec3::Y,
            Face::NegY => Vec3::NEG_Y,
            Face::PosZ => Vec3::Z,
            Face::NegZ => Vec3::NEG_Z,
        }
    }
}

impl std::fmt::Display for Face {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.label())
    }
}

/// Mirror a world-space direction into cube space (see the module docs).
#[inline]
pub fn world_to_cube(d: Vec3) -> Vec3 {
    Vec3::new(d.x, d.y, -d.z)
}

/// Inverse of [`world_to_cube`] (the mirror is its own inverse).
#[inline]
pub fn cube_to_world(c: Vec3) -> Vec3 {
    Vec3::new(c.x, c.y, -c.z)
}

/// The face a cube-space direction selects, and `(u, v)` in `[0, 1]²` on it.
///
/// Follows the table in the module docs, ties broken X before Y before Z.
#[inline]
pub fn dir_to_face_uv(c: Vec3) -> (Face, Vec2) {
    let a = c.abs();
    let (face, ma, s, t) = if a.x >= a.y && a.x >= a.z {
        if c.x >= 0.0 { (Face::PosX, a.x, -c.z, -c.y) } else { (Face::NegX, a.x, c.z, -c.y) }
    } else if a.y >= a.z {
        if c.y >= 0.0 { (Face::PosY, a.y, c.x, c.z) } else { (Face::NegY, a.y, c.x, -c.z) }
    } else if c.z >= 0.0 {
        (Face::PosZ, a.z, c.x, -c.y)
    } else {
        (Face::NegZ, a.z, -c.x, -c.y)
    };
    // `ma > 0` is false for zero and NaN directions alike.
    if !(ma > 0.0 && ma.is_finite()) {
        return (Face::PosX, Vec2::splat(0.5));
    }
    let uv = Vec2::new(s / ma, t / ma) * 0.5 + 0.5;
    (face, uv)
}

/// The face coordinates `(s / |ma|, t / |ma|)` in `[-1, 1]²` of cube-space direction `c`
/// projected onto `face`'s plane, whether or not `face` is the one `c` selects.
#[inline]
pub fn face_st(face: Face, c: Vec3) -> Vec2 {
    let (ma, s, t) = face_mst(face, c);
    // Behind the plane there is no projection; clamp far away rather than divide by ~0.
    let ma = ma.max(1e-6);
    Vec2::new(s / ma, t / ma)
}

/// `(ma, s, t)` of cube-space vector `c` on `face` by the face table (signed: `ma` is
/// positive for a direction that selects `face`). Linear in `c`.
#[inline]
pub fn face_mst(face: Face, c: Vec3) -> (f32, f32, f32) {
    match face {
        Face::PosX => (c.x, -c.z, -c.y),
        Face::NegX => (-c.x, c.z, -c.y),
        Face::PosY => (c.y, c.x, c.z),
        Face::NegY => (-c.y, c.x, -c.z),
        Face::PosZ => (c.z, c.x, -c.y),
        Face::NegZ => (-c.z, -c.x, -c.y),
    }
}

/// How the face coordinates `(s / ma, t / ma)` of direction `c` on the face it selects move
/// when `c` moves by `dc`: the derivative, as a GPU takes a cube lookup's. Unlike the
/// difference of two projections, it stays finite however far `dc` reaches (a pixel on a
/// silhouette, whose neighbour looks elsewhere).
#[inline]
pub fn face_st_derivative(c: Vec3, dc: Vec3) -> Vec2 {
    let (face, _) = dir_to_face_uv(c);
    let (ma, s, t) = face_mst(face, c);
    let (dma, ds, dt) = face_mst(face, dc);
    // Zero or NaN: no face, no derivative.
    if ma.partial_cmp(&0.0) != Some(std::cmp::Ordering::Greater) {
        return Vec2::ZERO;
    }
    Vec2::new(ds * ma - s * dma, dt * ma - t * dma) / (ma * ma)
}

/// The cube-space direction through `(u, v)` on `face`; not normalised.
///
/// Values of `u` or `v` outside `[0, 1]` extend the face's plane, which is how texel
/// filtering reaches across an edge into the neighbouring face.
#[inline]
pub fn face_uv_to_dir(face: Face, uv: Vec2) -> Vec3 {
    let s = 2.0 * uv.x - 1.0;
    let t = 2.0 * uv.y - 1.0;
    match face {
        Face::PosX => Vec3::new(1.0, -t, -s),
        Face::NegX => Vec3::new(-1.0, -t, s),
        Face::PosY => Vec3::new(s, 1.0, t),
        Face::NegY => Vec3::new(s, -1.0, -t),
        Face::PosZ => Vec3::new(s, -t, 1.0),
        Face::NegZ => Vec3::new(-s, -t, -1.0),
    }
}

/// The camera at `centre` that renders `face` of a cube map whose lookups read
/// `cube(to_env · d)` for a world direction `d` (`to_env`: the environment's rotation,
/// [`crate::Scene::env_matrix`]): its view-projection, mapping the world point along the
/// direction of the face's texel (u, v) to NDC `(2u − 1, 1 − 2v)` (row 0 of the face at
/// the top, as a render target's row 0 is), with depth 0 at `near` and 1 at `far` along
/// the face's axis; and that axis in world space. Both renderers capture dynamic cube
/// maps through this one camera.
pub fn face_camera(face: Face, centre: Vec3, to_env: Mat3, near: f32, far: f32) -> (Mat4, Vec3) {
    // face_uv_to_dir is linear in (s, t) = (ndc.x, -ndc.y): A + s·S + t·T, orthogonal.
    let a = face_uv_to_dir(face, Vec2::splat(0.5));
    let s_axis = face_uv_to_dir(face, Vec2::new(1.0, 0.5)) - a;
    let t_axis = face_uv_to_dir(face, Vec2::new(0.5, 1.0)) - a;
    // World to cube space: the environment's rotation, then the mirror.
    let to_cube = Mat3::from_diagonal(Vec3::new(1.0, 1.0, -1.0)) * to_env;
    let (k, b) = (far / (far - near), -far * near / (far - near));
    // Rows of clip = P · q for cube-space q: (q·S, −q·T, k·q·A + b, q·A).
    let p = Mat4::from_cols(
        Vec4::new(s_axis.x, -t_axis.x, k * a.x, a.x),
        Vec4::new(s_axis.y, -t_axis.y, k * a.y, a.y),
        Vec4::new(s_axis.z, -t_axis.z, k * a.z, a.z),
        Vec4::new(0.0, 0.0, b, 0.0),
    );
    let view = Mat4::from_mat3(to_cube) * Mat4::from_translation(-centre);
    (p * view, to_cube.transpose() * a)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_face_cameras_pixels_look_along_their_texels() {
        use glam::{Vec3Swizzles, Vec4Swizzles};
        let to_env = Mat3::from_rotation_y(0.7);
        let centre = Vec3::new(0.5, -1.0, 2.0);
        for face in Face::ALL {
            let (vp, forward) = face_camera(face, centre, to_env, 0.1, 100.0);
            for uv in [Vec2::new(0.5, 0.5), Vec2::new(0.1, 0.3), Vec2::new(0.9, 0.95)] {
                // The world direction whose lookup lands on (u, v) of this face...
                let c = face_uv_to_dir(face, uv).normalize();
                let d = to_env.transpose() * cube_to_world(c);
                let (f, got_uv) = dir_to_face_uv(world_to_cube(to_env * d));
                assert_eq!(f, face);
                assert!((got_uv - uv).length() < 1e-5);
                // ...projects to (2u - 1, 1 - 2v), at depth 0 on the near plane.
                for dist in [0.1f32, 3.0, 100.0] {
                    let along = dist / d.dot(forward);
                    let clip = vp * (centre + along * d).extend(1.0);
                    let ndc = clip.xyz() / clip.w;
                    let want = Vec2::new(2.0 * uv.x - 1.0, 1.0 - 2.0 * uv.y);
                    assert!((ndc.xy() - want).length() < 1e-4, "{face:?} {uv}: {ndc}");
                    let z = (dist - 0.1) / (100.0 - 0.1) * 100.0 / dist;
                    assert!((ndc.z - z).abs() < 1e-4, "{face:?} depth {} vs {z}", ndc.z);
                }
            }
            // Seen from inside, the face's image is not mirrored against a normal camera:
            // the clip transform has the same handedness as a perspective camera's.
            let m3 = Mat3::from_cols(vp.x_axis.xyw(), vp.y_axis.xyw(), vp.z_axis.xyw());
            let cam = crate::OrbitCamera::default();
            let c = cam.view_proj(1.0);
            let m_cam = Mat3::from_cols(c.x_axis.xyw(), c.y_axis.xyw(), c.z_axis.xyw());
            assert_eq!(m3.determinant().signum(), m_cam.determinant().signum(), "{face:?}");
        }
    }

    fn close(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn face_centres_follow_the_table() {
        for face in Face::ALL {
            let (f, uv) = dir_to_face_uv(face.axis());
            assert_eq!(f, face);
            assert!((uv - Vec2::splat(0.5)).abs().max_element() < 1e-6);
            assert!(close(face_uv_to_dir(face, Vec2::splat(0.5)), face.axis()));
        }
    }

    #[test]
    fn uv_corners_match_the_spec_table() {
        // u = 0, v = 0 is the top-left of the stored image: s = t = −1.
        let tl = |f| face_uv_to_dir(f, Vec2::ZERO);
        assert!(close(tl(Face::PosX), Vec3::new(1.0, 1.0, 1.0)));
        assert!(close(tl(Face::NegX), Vec3::new(-1.0, 1.0, -1.0)));
        assert!(close(tl(Face::PosY), Vec3::new(-1.0, 1.0, -1.0)));
        assert!(close(tl(Face::NegY), Vec3::new(-1.0, -1.0, 1.0)));
        assert!(close(tl(Face::PosZ), Vec3::new(-1.0, 1.0, 1.0)));
        assert!(close(tl(Face::NegZ), Vec3::new(1.0, 1.0, -1.0)));
    }

    #[test]
    fn round_trip_every_face_on_a_grid() {
        for face in Face::ALL {
            for i in 0..=16 {
                for j in 0..=16 {
                    // Stay inside the face: edges and corners are tested separately.
                    let uv = Vec2::new(0.01 + 0.98 * i as f32 / 16.0, 0.01 + 0.98 * j as f32 / 16.0);
                    let d = face_uv_to_dir(face, uv);
                    for scale in [1.0, 0.25, 37.0] {
                        let (f, uv2) = dir_to_face_uv(d * scale);
                        assert_eq!(f, face, "uv {uv} scale {scale}");
                        assert!((uv - uv2).abs().max_element() < 1e-5, "{face} {uv} {uv2}");
                    }
                }
            }
        }
    }

    #[test]
    fn corners_pick_x_and_edges_follow_the_tie_rule() {
        // The eight corners all have |x| = |y| = |z|: X wins.
        for sx in [-1.0f32, 1.0] {
            for sy in [-1.0f32, 1.0] {
                for sz in [-1.0f32, 1.0] {
                    let c = Vec3::new(sx, sy, sz);
                    let (f, uv) = dir_to_face_uv(c);
                    let want = if sx > 0.0 { Face::PosX } else { Face::NegX };
                    assert_eq!(f, want, "corner {c}");
                    assert!(uv.x == 0.0 || uv.x == 1.0);
                    assert!(uv.y == 0.0 || uv.y == 1.0);
                    // The corner's direction is reproduced from its (face, uv).
                    assert!(close(face_uv_to_dir(f, uv), c), "corner {c}");
                }
            }
        }
        // The twelve edges: midpoints where two components tie.
        let mut edges = 0;
        for axis_zero in 0..3 {
            for a in [-1.0f32, 1.0] {
                for b in [-1.0f32, 1.0] {
                    let mut c = [0.0f32; 3];
                    let others: Vec<usize> = (0..3).filter(|&k| k != axis_zero).collect();
                    c[others[0]] = a;
                    c[others[1]] = b;
                    let c = Vec3::from_array(c);
                    let (f, uv) = dir_to_face_uv(c);
                    // The winner is the first tied axis in x, y, z order.
                    let winner = others[0];
                    let want = match (winner, c[winner] > 0.0) {
                        (0, true) => Face::PosX,
                        (0, false) => Face::NegX,
                        (1, true) => Face::PosY,
                        (1, false) => Face::NegY,
                        _ => unreachable!(),
                    };
                    assert_eq!(f, want, "edge {c}");
                    assert!(close(face_uv_to_dir(f, uv), c), "edge {c}");
                    edges += 1;
                }
            }
        }
        assert_eq!(edges, 12);
    }

    #[test]
    fn degenerate_directions_do_not_panic() {
        assert_eq!(dir_to_face_uv(Vec3::ZERO), (Face::PosX, Vec2::splat(0.5)));
        assert_eq!(dir_to_face_uv(Vec3::NAN).0, Face::PosX);
        assert_eq!(dir_to_face_uv(Vec3::new(f32::INFINITY, 0.0, 0.0)).0, Face::PosX);
    }

    #[test]
    fn world_mirror_puts_front_on_pos_z() {
        // The default camera looks down world −Z and must see the +Z ("front") face.
        assert_eq!(dir_to_face_uv(world_to_cube(Vec3::NEG_Z)).0, Face::PosZ);
        assert_eq!(dir_to_face_uv(world_to_cube(Vec3::X)).0, Face::PosX);
        assert_eq!(dir_to_face_uv(world_to_cube(Vec3::Y)).0, Face::PosY);
        // Looking down −Z, world +X is to the right: it must land on the right half
        // of the +Z face (u > 0.5), and world +Y on the top half (v < 0.5).
        let (_, uv) = dir_to_face_uv(world_to_cube(Vec3::new(0.3, 0.2, -1.0)));
        assert!(uv.x > 0.5 && uv.y < 0.5);
        // Looking down +X (right = world +Z): the right half of +X.
        let (f, uv) = dir_to_face_uv(world_to_cube(Vec3::new(1.0, 0.0, 0.3)));
        assert_eq!(f, Face::PosX);
        assert!(uv.x > 0.5);
        let v = Vec3::new(0.2, -0.7, 0.4);
        assert_eq!(cube_to_world(world_to_cube(v)), v);
    }
}
