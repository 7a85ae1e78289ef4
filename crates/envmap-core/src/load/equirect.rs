//! Equirectangular (2:1) panoramas, resampled onto cube faces; the centre column faces
//! world −Z and row 0 is straight up, so a panorama looks unmirrored.

use super::*;

/// Convert an equirectangular panorama to a cube map with bilinear filtering.
///
/// Direction `d` reads the panorama at `u = 1/2 + atan2(d.x, −d.z) / 2π` (wrapping) and
/// `v = acos(d.y) / π` (row 0 is straight up). So the centre column faces world −Z, what
/// the default camera looks at, and east (+X) is to its right: the panorama is seen
/// unmirrored.
pub fn equirect_to_cube(img: &Decoded, face_size: u32, label: String) -> CubeMap {
    let (w, h) = img.dimensions();
    let hdr = matches!(img, Decoded::Hdr(_));
    // At the default face size (width / 4) a texel spans about one panorama pixel and one
    // bilinear tap is right. A smaller cube averages k × k taps a texel, so that small
    // bright spots (the sun) neither vanish nor flicker in and out.
    let k = (w / 4).div_ceil(face_size).clamp(1, 8);
    CubeMap::from_fn_linear_supersampled(face_size, k, label, hdr, |d| {
        let uv = equirect_uv(d);
        let x = uv.x * w as f32 - 0.5;
        let y = (uv.y * h as f32 - 0.5).clamp(0.0, h as f32 - 1.0);
        let (x0, y0) = (x.floor(), y.floor());
        let (fx, fy) = (x - x0, y - y0);
        let wrap = |i: f32| (i as i64).rem_euclid(w as i64) as u32;
        let (xa, xb) = (wrap(x0), wrap(x0 + 1.0));
        let (ya, yb) = (y0 as u32, (y0 as u32 + 1).min(h - 1));
        let top = img.linear(xa, ya).lerp(img.linear(xb, ya), fx);
        let bottom = img.linear(xa, yb).lerp(img.linear(xb, yb), fx);
        top.lerp(bottom, fy)
    })
}

/// The panorama coordinates of unit world direction `d` (see [`equirect_to_cube`]).
pub fn equirect_uv(d: Vec3) -> Vec2 {
    let u = 0.5 + d.x.atan2(-d.z) / std::f32::consts::TAU;
    let v = d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI;
    Vec2::new(u, v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn panorama_mapping_is_unmirrored() {
        let c = equirect_uv(Vec3::NEG_Z);
        assert!((c - Vec2::new(0.5, 0.5)).length() < 1e-6);
        // East (+X) is to the right of the centre, up is the top row.
        assert!(equirect_uv(Vec3::X).x > 0.5);
        assert!(equirect_uv(Vec3::Y).y < 1e-6);
        assert!((equirect_uv(Vec3::NEG_Y).y - 1.0).abs() < 1e-6);
    }
}
