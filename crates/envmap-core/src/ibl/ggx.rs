//! The steps of GGX importance sampling, each a function twinned with its namesake in
//! `shaders/ggx.wgsl`, so that the CPU oracle and the GPU prefilter take the same samples
//! in the same cube-space frames.
//!
//! A prefiltered texel looks along `n` (and assumes N = V = R). Sample `xi` of the
//! Hammersley set ([`hammersley`]) gives a half vector `h` of the GGX lobe
//! ([`ggx_half_vector`]) in the frame [`tangent_frame`] builds around `n`; the light
//! direction is `n` mirrored about `h`. Its pdf ([`ggx_pdf`]) sets the mip level the source
//! is read at ([`filtered_lod`]: Colbert and Křivánek's filtered importance sampling),
//! which keeps few samples smooth and free of fireflies.

use glam::{Vec2, Vec3};
use std::f32::consts::{PI, TAU};

/// GGX samples per prefiltered texel (written into `shaders/ggx.wgsl` as
/// `PREFILTER_SAMPLES`, so the two cannot drift apart).
pub const PREFILTER_SAMPLES: u32 = 64;

/// Point `i` of `n` of the Hammersley set: `(i / n, radical inverse of i)`.
pub fn hammersley(i: u32, n: u32) -> Vec2 {
    Vec2::new(i as f32 / n as f32, i.reverse_bits() as f32 * 2.328_306_4e-10)
}

/// The Hammersley points the prefilter uses, as the GPU receives them.
pub fn prefilter_samples() -> Vec<Vec2> {
    (0..PREFILTER_SAMPLES).map(|i| hammersley(i, PREFILTER_SAMPLES)).collect()
}

/// A tangent frame around unit `n`: `(t, b)` with `t × b = n`.
pub fn tangent_frame(n: Vec3) -> (Vec3, Vec3) {
    let up = if n.z.abs() < 0.999 { Vec3::Z } else { Vec3::X };
    let t = up.cross(n).normalize();
    (t, n.cross(t))
}

/// The GGX half vector for sample `xi` around `n` with `alpha = roughness²`, and cos θ_h.
pub fn ggx_half_vector(xi: Vec2, n: Vec3, alpha: f32) -> (Vec3, f32) {
    let phi = TAU * xi.x;
    let a2 = alpha * alpha;
    let cos_t = ((1.0 - xi.y) / (1.0 + (a2 - 1.0) * xi.y)).max(0.0).sqrt();
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    let (t, b) = tangent_frame(n);
    ((t * (sin_t * phi.cos()) + b * (sin_t * phi.sin()) + n * cos_t).normalize(), cos_t)
}

/// The GGX distribution `D(n·h)` for `alpha = roughness²`.
pub fn ggx_d(n_dot_h: f32, alpha: f32) -> f32 {
    let a2 = alpha * alpha;
    let d = n_dot_h * n_dot_h * (a2 - 1.0) + 1.0;
    a2 / (PI * d * d)
}

/// The pdf of a light direction sampled through [`ggx_half_vector`] when V = N:
/// `D·(n·h) / (4·(v·h))` with `v·h = n·h`.
pub fn ggx_pdf(n_dot_h: f32, alpha: f32) -> f32 {
    ggx_d(n_dot_h, alpha) * 0.25
}

/// Solid angle of one texel of a source cube of faces `size` (at level 0, on average).
pub fn texel_solid_angle(size: f32) -> f32 {
    4.0 * PI / (6.0 * size * size)
}

/// The source mip level a sample of `pdf` reads, one of `samples` over texels of solid
/// angle `omega_texel`: half the log2 of the sample's solid angle in texels (Colbert and
/// Křivánek). Their usual extra level of bias is left out: it read every sample at twice
/// its footprint, and the chain came out as blurred as a GGX lobe 10–40 % rougher than
/// its level's (measured on Creek against a 4096-sample convolution of level 0: within
/// 0.6–1.6 codes of the level's own roughness without it, 1.6–3.6 with it).
pub fn filtered_lod(pdf: f32, samples: u32, omega_texel: f32) -> f32 {
    let omega_sample = 1.0 / (samples as f32 * pdf + 1e-6);
    (0.5 * (omega_sample / omega_texel).log2()).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hammersley_points() {
        let p = prefilter_samples();
        assert_eq!(p.len(), PREFILTER_SAMPLES as usize);
        assert_eq!(p[0], Vec2::ZERO);
        assert!((p[1].y - 0.5).abs() < 1e-7 && (p[2].y - 0.25).abs() < 1e-7);
        // A GGX half vector at roughness ~0 is the normal itself.
        let (h, c) = ggx_half_vector(Vec2::new(0.3, 0.7), Vec3::Y, 1e-4);
        assert!((h - Vec3::Y).length() < 1e-3 && (c - 1.0).abs() < 1e-3);
    }

    #[test]
    fn the_pdf_integrates_to_one_over_the_hemisphere() {
        // ∫ D(h)(n·h) dω_h = 1 for GGX; sum it numerically in (θ, φ).
        for alpha in [0.1f32, 0.3, 0.7, 1.0] {
            let steps = 4000;
            let mut sum = 0.0f64;
            for i in 0..steps {
                let theta = (i as f32 + 0.5) / steps as f32 * std::f32::consts::FRAC_PI_2;
                let c = theta.cos();
                sum += (ggx_d(c, alpha) * c * theta.sin()) as f64
                    * TAU as f64
                    * (PI as f64 / 2.0 / steps as f64);
            }
            assert!((sum - 1.0).abs() < 0.01, "alpha {alpha}: {sum}");
        }
        // A sample whose solid angle is one texel reads level 0; four texels, level 1.
        let omega = texel_solid_angle(64.0);
        let pdf = 1.0 / (16.0 * omega);
        assert!(filtered_lod(pdf, 16, omega).abs() < 1e-3);
        assert!((filtered_lod(pdf / 4.0, 16, omega) - 1.0).abs() < 1e-3);
    }
}
