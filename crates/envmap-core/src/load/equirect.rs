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

/// The unit world direction that panorama coordinates `uv` look along: the inverse of
/// [`equirect_uv`].
pub fn equirect_dir(uv: Vec2) -> Vec3 {
    let phi = (uv.x - 0.5) * std::f32::consts::TAU;
    let theta = uv.y * std::f32::consts::PI;
    Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos())
}

impl CubeMap {
    /// This cube map as a `width × width/2` panorama in envmap's mapping (see
    /// [`equirect_to_cube`]), each pixel the average of `k × k` seamless bilinear lookups
    /// over its area, `k` growing where a pixel spans several texels (near the poles it
    /// spans many fewer than one, so no more are needed). LDR maps give 8-bit sRGB, HDR
    /// maps linear floats.
    pub fn to_equirect(&self, width: u32) -> DynamicImage {
        use rayon::prelude::*;
        let (w, h) = (width.max(2), (width / 2).max(1));
        // One panorama pixel spans 2π / w radians; a texel at a face centre 2 / size.
        let k = ((std::f32::consts::PI * self.size() as f32 / w as f32).ceil() as u32).clamp(1, 8);
        let pixel = |i: usize| {
            let (x, y) = ((i % w as usize) as f32, (i / w as usize) as f32);
            let mut sum = Vec3::ZERO;
            for sy in 0..k {
                for sx in 0..k {
                    let uv = Vec2::new(
                        (x + (sx as f32 + 0.5) / k as f32) / w as f32,
                        (y + (sy as f32 + 0.5) / k as f32) / h as f32,
                    );
                    sum += self.sample(equirect_dir(uv));
                }
            }
            sum / (k * k) as f32
        };
        let n = (w * h) as usize;
        if self.is_hdr() {
            let mut data = vec![0.0f32; n * 4];
            data.par_chunks_mut(4).enumerate().for_each(|(i, px)| {
                let c = pixel(i);
                px.copy_from_slice(&[c.x, c.y, c.z, 1.0]);
            });
            DynamicImage::ImageRgba32F(image::Rgba32FImage::from_raw(w, h, data).expect("sized"))
        } else {
            let mut data = vec![0u8; n * 4];
            data.par_chunks_mut(4).enumerate().for_each(|(i, px)| {
                let [r, g, b] = linear_to_srgb8(pixel(i));
                px.copy_from_slice(&[r, g, b, 255]);
            });
            DynamicImage::ImageRgba8(image::RgbaImage::from_raw(w, h, data).expect("sized"))
        }
    }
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

    #[test]
    fn panorama_direction_inverts_the_mapping() {
        for (u, v) in [(0.5, 0.5), (0.1, 0.3), (0.9, 0.8), (0.25, 0.5), (0.7, 0.05)] {
            let uv = Vec2::new(u, v);
            let d = equirect_dir(uv);
            assert!((d.length() - 1.0).abs() < 1e-5);
            assert!((equirect_uv(d) - uv).length() < 1e-5, "{uv} -> {d} -> {}", equirect_uv(d));
        }
    }
}
