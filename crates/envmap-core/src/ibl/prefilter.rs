//! The GGX prefilter on the CPU: the oracle of `shaders/prefilter.wgsl`, with the same
//! steps ([`super::ggx`]), sample points and chain layout.
//!
//! The chain has [`prefilter_levels`] levels; level `i` holds roughness
//! `(i / (levels − 1))^1.3` ([`level_roughness`]; with seven levels 0, 0.10, 0.24, 0.41,
//! 0.60, 0.79, 1) at face size `base >> i`, the base ([`prefilter_base`]) being at most
//! [`MAX_PREFILTER_SIZE`]. Level 0 is the environment itself, resampled. The steps are
//! finer at low roughness, where the lobe's long GGX tail changes the picture most: with
//! even steps of 0.2, roughness 0.1 was read halfway between the mirror and roughness
//! 0.2, 11 codes from the lobe it stands for (measured on Creek against a 4096-sample
//! convolution); between levels a read blends linearly in the level, which at every
//! roughness measured beat blending by the lobe's width squared.

use super::ggx::{
    PREFILTER_SAMPLES, filtered_lod, ggx_half_vector, ggx_pdf, prefilter_samples, texel_solid_angle,
};
use crate::cubemap::{CubeMap, mip_count, mip_size};
use crate::mips::MipChain;
use glam::{Vec2, Vec3};

/// Most prefiltered levels.
pub const MAX_PREFILTER_LEVELS: u32 = 7;

/// Level `i` of `n` holds roughness `(i / (n − 1))^LEVEL_POWER`.
pub const LEVEL_POWER: f32 = 1.3;

/// Largest face size of the prefiltered chain: a blurred reflection needs fewer texels
/// than the sky, and the cost of prefiltering grows with the square of the size.
pub const MAX_PREFILTER_SIZE: u32 = 256;

/// Face size of level 0 of the prefiltered chain for an environment of faces `size`.
pub fn prefilter_base(size: u32) -> u32 {
    size.min(MAX_PREFILTER_SIZE)
}

/// Number of prefiltered levels for an environment of faces `size`, level 0 included.
pub fn prefilter_levels(size: u32) -> u32 {
    mip_count(prefilter_base(size)).min(MAX_PREFILTER_LEVELS)
}

/// The level of detail in the prefiltered chain for `roughness`: the inverse of
/// [`level_roughness`], fractional between levels.
pub fn roughness_lod(roughness: f32, levels: u32) -> f32 {
    let r = if roughness.is_nan() { 0.0 } else { roughness.clamp(0.0, 1.0) };
    r.powf(1.0 / LEVEL_POWER) * (levels.max(1) - 1) as f32
}

/// The roughness prefiltered into `level` of a chain of `levels`.
pub fn level_roughness(level: u32, levels: u32) -> f32 {
    if levels <= 1 { 0.0 } else { (level as f32 / (levels - 1) as f32).powf(LEVEL_POWER) }
}

/// One prefiltered texel: GGX of `roughness` around cube-space unit direction `n`, read
/// from `src` (its mip chain sampled at each sample's pdf-matched level).
pub fn prefilter_texel(src: &MipChain, n: Vec3, roughness: f32, size: u32, samples: &[Vec2]) -> Vec3 {
    let src_size = src.base().size() as f32;
    if roughness <= 0.0 {
        // The environment itself, at the mip level matching this level's texel size.
        return src.sample_cube_lod(n, (src_size / size as f32).log2());
    }
    let alpha = roughness * roughness;
    let omega_texel = texel_solid_angle(src_size);
    let mut sum = Vec3::ZERO;
    let mut weight = 0.0;
    for xi in samples {
        let (h, n_dot_h) = ggx_half_vector(*xi, n, alpha);
        let l = 2.0 * n.dot(h) * h - n;
        let n_dot_l = n.dot(l);
        if n_dot_l > 0.0 {
            let lod = filtered_lod(ggx_pdf(n_dot_h, alpha), samples.len() as u32, omega_texel);
            sum += src.sample_cube_lod(l, lod) * n_dot_l;
            weight += n_dot_l;
        }
    }
    if weight > 0.0 { sum / weight } else { src.base().sample_cube(n) }
}

/// The roughness of level `level` of `levels` in the layout other engines read (Bevy,
/// Filament, the glTF sample viewer): `level / (levels − 1)`, what `envmap bake` writes.
pub fn engine_level_roughness(level: u32, levels: u32) -> f32 {
    if levels <= 1 { 0.0 } else { level as f32 / (levels - 1) as f32 }
}

/// The whole prefiltered chain of `src`, computed on the CPU (all cores).
pub fn prefilter(src: &MipChain) -> Vec<CubeMap> {
    prefilter_with(src, level_roughness)
}

/// The same, level `i` of `n` holding roughness `roughness(i, n)`.
pub fn prefilter_with(src: &MipChain, roughness: fn(u32, u32) -> f32) -> Vec<CubeMap> {
    let size0 = src.base().size();
    let levels = prefilter_levels(size0);
    let base = prefilter_base(size0);
    let samples = prefilter_samples();
    debug_assert_eq!(samples.len() as u32, PREFILTER_SAMPLES);
    (0..levels)
        .map(|level| {
            let size = mip_size(base, level);
            let r = roughness(level, levels);
            let label = format!("{} prefiltered, roughness {r:.2}", src.base().label());
            CubeMap::from_cube_fn(size, label, src.base().is_hdr(), |c| {
                prefilter_texel(src, c, r, size, &samples)
            })
        })
        .collect()
}
