//! Image-based lighting beyond the mirror: glossy reflections and diffuse irradiance.
//!
//! **Glossy reflections (split sum).** A rough surface reflects a blurred environment.
//! Following Karis' split-sum approximation, the environment is prefiltered once with the
//! GGX distribution, into a chain of [`prefilter_levels`] cube maps whose level `i` holds
//! roughness `i / (levels − 1)` at face size `base >> i`, the base ([`prefilter_base`])
//! being at most 256 (level 0 is the environment itself, resampled). A surface of
//! roughness `r` reads it trilinearly at level `r · (levels − 1)`; below level 1 it blends
//! the mirror lookup itself (filtered by the pixel's footprint) into level 1, so that at
//! `r = 0` it is exactly the mirror model ([`sample_specular`]). Each prefiltered texel
//! assumes N = V = R and importance-samples GGX with [`PREFILTER_SAMPLES`] Hammersley points; each sample reads the source at the
//! mip level its pdf calls for (Colbert and Křivánek's filtered importance sampling), so
//! a few samples give a smooth result without fireflies. The GPU runs the same
//! algorithm, with the same sample points, in `shaders/prefilter.wgsl`.
//!
//! **Fresnel for rough surfaces.** The second half of the split sum, the DFG term, uses
//! Karis' analytic fit (`EnvBRDFApprox`) with a multiple-scattering energy compensation,
//! so that a white furnace stays white. Added as the change from roughness 0 to Schlick's
//! F, it leaves the mirror model exactly as it was at roughness 0 ([`specular_fresnel`]).
//!
//! **Diffuse irradiance.** Nine spherical-harmonic coefficients of the environment
//! (bands 0 to 2, Ramamoorthi and Hanrahan) give the irradiance `E(n)` for every normal;
//! the ambient part of `L_d` can use `base · E(n) / π` instead of a constant.
//!
//! Everything here happens in cube space ([`crate::cube`]), so that the CPU and the GPU
//! build their tangent frames, and thus their sample patterns, identically.

use crate::cube::{Face, face_uv_to_dir, world_to_cube};
use crate::cubemap::{CubeMap, mip_count, mip_size};
use glam::{Vec2, Vec3};

/// GGX samples per prefiltered texel.
pub const PREFILTER_SAMPLES: u32 = 64;

/// Most prefiltered levels (roughness steps of 0.2 at most).
pub const MAX_PREFILTER_LEVELS: u32 = 6;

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

/// The level of detail in the prefiltered chain for `roughness`.
pub fn roughness_lod(roughness: f32, levels: u32) -> f32 {
    roughness.clamp(0.0, 1.0) * (levels.max(1) - 1) as f32
}

/// The roughness prefiltered into `level` of a chain of `levels`.
pub fn level_roughness(level: u32, levels: u32) -> f32 {
    if levels <= 1 { 0.0 } else { level as f32 / (levels - 1) as f32 }
}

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
    let phi = std::f32::consts::TAU * xi.x;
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
    a2 / (std::f32::consts::PI * d * d)
}

/// One prefiltered texel: GGX of `roughness` around cube-space unit direction `n`, read
/// from `src` (its mip chain sampled at each sample's pdf-matched level).
pub fn prefilter_texel(src: &CubeMap, n: Vec3, roughness: f32, size: u32, samples: &[Vec2]) -> Vec3 {
    if roughness <= 0.0 {
        // The environment itself, at the mip level matching this level's texel size.
        return src.sample_cube_lod(n, (src.size() as f32 / size as f32).log2());
    }
    let alpha = roughness * roughness;
    // Solid angle of one source texel at level 0.
    let omega_p = 4.0 * std::f32::consts::PI / (6.0 * (src.size() * src.size()) as f32);
    let mut sum = Vec3::ZERO;
    let mut weight = 0.0;
    for xi in samples {
        let (h, n_dot_h) = ggx_half_vector(*xi, n, alpha);
        let l = 2.0 * n.dot(h) * h - n;
        let n_dot_l = n.dot(l);
        if n_dot_l > 0.0 {
            // pdf = D·(n·h) / (4·(v·h)), and v = n.
            let pdf = ggx_d(n_dot_h, alpha) * 0.25;
            let omega_s = 1.0 / (samples.len() as f32 * pdf + 1e-6);
            let lod = (0.5 * (omega_s / omega_p).log2() + 1.0).max(0.0);
            sum += src.sample_cube_lod(l, lod) * n_dot_l;
            weight += n_dot_l;
        }
    }
    if weight > 0.0 { sum / weight } else { src.sample_cube(n) }
}

/// The whole prefiltered chain, computed on the CPU.
pub fn prefilter(src: &CubeMap) -> Vec<CubeMap> {
    src.build_mips();
    let levels = prefilter_levels(src.size());
    let base = prefilter_base(src.size());
    let samples = prefilter_samples();
    (0..levels)
        .map(|level| {
            let size = mip_size(base, level);
            let r = level_roughness(level, levels);
            let label = format!("{} prefiltered, roughness {r:.2}", src.label());
            CubeMap::from_cube_fn(size, label, src.is_hdr(), |c| prefilter_texel(src, c, r, size, &samples))
        })
        .collect()
}

/// The environment along unit world direction `d` for a surface of `roughness`, whose
/// mirror lookup would read the environment at `mirror_lod` (the pixel's footprint,
/// [`CubeMap::lod`]): a trilinear read of the prefiltered chain at the roughness's level.
///
/// Level 0 of the chain is the mirror, so between levels 0 and 1 the read blends the
/// mirror lookup itself, filtered by the footprint, into level 1. Reading level 0
/// unfiltered would alias wherever the footprint is large (small images, silhouettes),
/// and taking a coarser level for a large footprint would over-blur, the chain's levels
/// being GGX lobes far wider than their texels (level 1 is roughness 0.2, a lobe some
/// five texels of level 0 wide). So at roughness 0 this is exactly the mirror lookup.
pub fn sample_specular(env: &CubeMap, d: Vec3, roughness: f32, mirror_lod: f32) -> Vec3 {
    let levels = prefilter_levels(env.size());
    let lod = roughness_lod(roughness, levels);
    let chain = env.prefiltered();
    let c = world_to_cube(d);
    let level = |i: u32| chain[(i as usize).min(chain.len() - 1)].sample_cube(c);
    if lod < 1.0 {
        let sharp = env.sample_lod(d, mirror_lod);
        return if lod == 0.0 { sharp } else { sharp.lerp(level(1), lod) };
    }
    let l0 = lod.floor();
    let t = lod - l0;
    let a = level(l0 as u32);
    if t == 0.0 {
        return a;
    }
    a.lerp(level(l0 as u32 + 1), t)
}

/// Karis' analytic fit of the split-sum DFG term: `(A, B)` with `F ≈ F0·A + B`.
pub fn env_brdf_approx(roughness: f32, n_dot_v: f32) -> (f32, f32) {
    let c0 = [-1.0, -0.0275, -0.572, 0.022];
    let c1 = [1.0, 0.0425, 1.04, -0.04];
    let r: [f32; 4] = std::array::from_fn(|k| roughness * c0[k] + c1[k]);
    let a004 = (r[0] * r[0]).min((-9.28 * n_dot_v).exp2()) * r[0] + r[1];
    (-1.04 * a004 + r[2], 1.04 * a004 + r[3])
}

/// The split-sum specular weight with multiple-scattering energy compensation:
/// `(F0·A + B) · (1 + F0·(1/E − 1))`, `E = A + B` being the directional albedo of a white
/// (F0 = 1) surface. For F0 = 1 it is exactly 1: a white furnace stays white.
fn split_sum(f0: f32, roughness: f32, n_dot_v: f32) -> f32 {
    let (a, b) = env_brdf_approx(roughness, n_dot_v);
    let e = (a + b).max(1e-4);
    (f0 * a + b) * (1.0 + f0 * (1.0 / e - 1.0))
}

/// The Fresnel weight `F` of the blend for a surface of `roughness`: Schlick's term plus
/// the split-sum term's change from roughness 0, so exactly Schlick at roughness 0.
pub fn specular_fresnel(f0: f32, roughness: f32, n_dot_v: f32) -> f32 {
    let s = crate::cube::schlick(f0, n_dot_v);
    if roughness <= 0.0 {
        return s;
    }
    let nv = n_dot_v.clamp(0.0, 1.0);
    (s + split_sum(f0, roughness, nv) - split_sum(f0, 0.0, nv)).clamp(0.0, 1.0)
}

/// The nine real spherical harmonics of bands 0 to 2 at unit direction `d`.
pub fn sh9_basis(d: Vec3) -> [f32; 9] {
    let (x, y, z) = (d.x, d.y, d.z);
    [
        0.282_095,
        0.488_603 * y,
        0.488_603 * z,
        0.488_603 * x,
        1.092_548 * x * y,
        1.092_548 * y * z,
        0.315_392 * (3.0 * z * z - 1.0),
        1.092_548 * x * z,
        0.546_274 * (x * x - y * y),
    ]
}

/// The band of each coefficient, for the convolution weights.
const SH_BAND: [usize; 9] = [0, 1, 1, 1, 2, 2, 2, 2, 2];

/// Project the environment's radiance (in world directions) onto the nine harmonics:
/// `L_lm = ∫ L(ω) Y_lm(ω) dω`, summed over the texels of a mip level no larger than 64²
/// a face, each weighted by its solid angle.
pub fn project_sh9(env: &CubeMap) -> [Vec3; 9] {
    let level = (0..env.mip_levels()).find(|&l| mip_size(env.size(), l) <= 64).unwrap_or(0);
    let n = mip_size(env.size(), level);
    let mut out = [Vec3::ZERO; 9];
    for face in Face::ALL {
        for y in 0..n {
            for x in 0..n {
                let uv = Vec2::new((x as f32 + 0.5) / n as f32, (y as f32 + 0.5) / n as f32);
                let c = face_uv_to_dir(face, uv);
                let st = uv * 2.0 - 1.0;
                // dω of a texel on the unit cube's face, seen from the centre.
                let d_omega = 4.0 / (n * n) as f32 / (1.0 + st.length_squared()).powf(1.5);
                let radiance = env.mip_texel(level, face, x, y);
                let world = crate::cube::cube_to_world(c.normalize());
                for (k, y_lm) in sh9_basis(world).into_iter().enumerate() {
                    out[k] += radiance * (y_lm * d_omega);
                }
            }
        }
    }
    out
}

/// The coefficients the shaders use: `L_lm · Â_l / π`, so that `Σ c_lm Y_lm(n)` is the
/// Lambertian `E(n) / π` (Â = π, 2π/3, π/4 for bands 0, 1, 2).
pub fn irradiance_coefficients(sh: &[Vec3; 9]) -> [Vec3; 9] {
    let a = [1.0, 2.0 / 3.0, 0.25];
    std::array::from_fn(|k| sh[k] * a[SH_BAND[k]])
}

/// `E(n) / π` for unit world normal `n`, from [`irradiance_coefficients`].
pub fn irradiance_over_pi(coefficients: &[Vec3; 9], n: Vec3) -> Vec3 {
    sh9_basis(n).into_iter().zip(coefficients).map(|(y, c)| *c * y).sum::<Vec3>().max(Vec3::ZERO)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn constant(size: u32, v: f32) -> CubeMap {
        CubeMap::from_fn_linear(size, "constant", true, |_| Vec3::splat(v))
    }

    #[test]
    fn sh_of_a_constant_environment() {
        // L00 = c · 4π · Y00 = 2√π · c; the rest vanish; E(n) = π c, so E/π = c.
        let env = constant(32, 0.7);
        let sh = project_sh9(&env);
        let want = 2.0 * std::f32::consts::PI.sqrt() * 0.7;
        assert!((sh[0].x - want).abs() < 1e-3 * want, "{} vs {want}", sh[0].x);
        for c in &sh[1..] {
            assert!(c.abs().max_element() < 1e-4, "{c}");
        }
        let k = irradiance_coefficients(&sh);
        for n in [Vec3::X, Vec3::NEG_Y, Vec3::new(0.3, 0.4, -0.8).normalize()] {
            assert!((irradiance_over_pi(&k, n) - Vec3::splat(0.7)).abs().max_element() < 1e-3);
        }
    }

    #[test]
    fn sh_of_a_single_direction() {
        // One lit texel at the centre of the +Y face: L_lm = Φ · Y_lm(+Y), where Φ is its
        // radiance times its solid angle.
        let n = 16u32;
        let env = CubeMap::from_fn_linear(n, "point", true, |d| {
            if d.y > 0.0 && d.x.abs() < 0.5 / n as f32 * 2.0 && d.z.abs() < 0.5 / n as f32 * 2.0 {
                Vec3::splat(100.0)
            } else {
                Vec3::ZERO
            }
        });
        let sh = project_sh9(&env);
        // The lit texels and their solid angles, summed directly.
        let mut phi = 0.0;
        for yy in 0..n {
            for xx in 0..n {
                let v = env.texel(Face::PosY, xx, yy).x;
                if v > 0.0 {
                    let st =
                        Vec2::new((xx as f32 + 0.5) / n as f32, (yy as f32 + 0.5) / n as f32) * 2.0 - 1.0;
                    phi += v * 4.0 / (n * n) as f32 / (1.0 + st.length_squared()).powf(1.5);
                }
            }
        }
        assert!(phi > 0.0);
        for (k, y) in sh9_basis(Vec3::Y).into_iter().enumerate() {
            assert!((sh[k].x - phi * y).abs() < 0.02 * phi, "coefficient {k}: {} vs {}", sh[k].x, phi * y);
        }
        // Irradiance from a point light of power Φ through bands 0 to 2: facing it,
        // Φ·(1/4 + 1/2 + 5/16) = 17/16 Φ (the exact value is Φ); facing away, the known
        // ringing Φ·(1/4 − 1/2 + 5/16) = Φ/16 (exactly 0).
        let k = irradiance_coefficients(&sh);
        let e = |n: Vec3| irradiance_over_pi(&k, n).x * std::f32::consts::PI / phi;
        assert!((e(Vec3::Y) - 17.0 / 16.0).abs() < 0.02, "{}", e(Vec3::Y));
        assert!((e(Vec3::NEG_Y) - 1.0 / 16.0).abs() < 0.01, "{}", e(Vec3::NEG_Y));
        assert!(e(Vec3::Y) > e(Vec3::X) && e(Vec3::X) > e(Vec3::NEG_Y));
    }

    #[test]
    fn fresnel_is_schlick_at_roughness_zero_and_white_stays_white() {
        for nv in [0.0, 0.1, 0.5, 0.9, 1.0] {
            for f0 in [0.0, 0.04, 0.1, 0.5, 1.0] {
                assert_eq!(specular_fresnel(f0, 0.0, nv), crate::cube::schlick(f0, nv));
            }
            for r in [0.1, 0.25, 0.5, 1.0] {
                assert!((specular_fresnel(1.0, r, nv) - 1.0).abs() < 1e-5, "F0 1, r {r}, nv {nv}");
                let f = specular_fresnel(0.04, r, nv);
                assert!((0.0..=1.0).contains(&f));
            }
        }
        // Rough dielectrics reflect less at grazing than smooth ones (the lobe spills).
        assert!(specular_fresnel(0.04, 1.0, 0.05) < specular_fresnel(0.04, 0.0, 0.05));
    }

    #[test]
    fn prefiltering_keeps_a_constant_constant_and_blurs_a_step() {
        let env = constant(16, 1.0);
        for level in env.prefiltered() {
            for face in Face::ALL {
                let v = level.texel(face, level.size() / 2, level.size() / 3);
                assert!((v - Vec3::ONE).abs().max_element() < 1e-3, "{}: {v}", level.label());
            }
        }
        // Half bright (+X side), half dark: the rougher, the more light spills to −X.
        let step =
            CubeMap::from_fn_linear(32, "step", true, |d| if d.x > 0.0 { Vec3::ONE } else { Vec3::ZERO });
        let near_edge = Vec3::new(-0.2, 0.0, -1.0).normalize();
        let mut last = sample_specular(&step, near_edge, 0.0, 0.0).x;
        assert!(last < 0.01);
        for r in [0.25, 0.5, 0.75, 1.0] {
            let v = sample_specular(&step, near_edge, r, 0.0).x;
            assert!(v > last, "roughness {r}: {v} after {last}");
            last = v;
        }
        assert!(last < 0.5, "still darker than the bright side: {last}");
        // Level 0 is the environment itself (at the size of the chain's base).
        let chain = step.prefiltered();
        assert_eq!(chain.len() as u32, prefilter_levels(32));
        assert_eq!(chain[0].texels(), step.texels());
        assert_eq!(prefilter_base(1024), 256);
    }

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
}
