//! Image-based lighting beyond the mirror: glossy reflections and diffuse irradiance, and
//! the prepared environment both renderers take ([`PreparedEnvironment`]).
//!
//! **Glossy reflections (split sum).** A rough surface reflects a blurred environment.
//! Following Karis' split-sum approximation, the environment is prefiltered once with the
//! GGX distribution ([`prefilter()`]), into a chain of [`prefilter_levels`] cube maps whose
//! level `i` holds roughness [`level_roughness`] (finer steps where the roughness is low).
//! A surface of roughness `r` reads it trilinearly at [`roughness_lod`]; below level 1 it
//! blends the mirror lookup itself (filtered by the pixel's footprint) into level 1, so
//! that at `r = 0` it is exactly the mirror model ([`sample_specular`]). Each prefiltered
//! texel assumes N = V = R
//! and importance-samples GGX with [`PREFILTER_SAMPLES`] Hammersley points; each sample
//! reads the source at the mip level its pdf calls for (Colbert and Křivánek's filtered
//! importance sampling), so a few samples give a smooth result without fireflies. The
//! steps are named functions in [`ggx`], twinned in `shaders/ggx.wgsl`; the GPU runs the
//! same algorithm in `shaders/prefilter.wgsl`.
//!
//! **Fresnel for rough surfaces.** The second half of the split sum, the DFG term, uses
//! Karis' analytic fit (`EnvBRDFApprox`) with a multiple-scattering energy compensation,
//! so that a white furnace stays white. Added as the change from roughness 0 to Schlick's
//! F, it leaves the mirror model exactly as it was at roughness 0 ([`specular_fresnel`]).
//!
//! **Diffuse irradiance** ([`sh`]). Nine spherical-harmonic coefficients of the
//! environment give the irradiance `E(n)` for every normal.
//!
//! Everything here happens in cube space ([`crate::cube`]), so that the CPU and the GPU
//! build their tangent frames, and thus their sample patterns, identically.

pub mod ggx;
pub mod prefilter;
pub mod prepared;
pub mod sh;

pub use ggx::{PREFILTER_SAMPLES, prefilter_samples};
pub use prefilter::{
    LEVEL_POWER, MAX_PREFILTER_LEVELS, MAX_PREFILTER_SIZE, engine_level_roughness, level_roughness,
    prefilter, prefilter_base, prefilter_levels, prefilter_texel, prefilter_with, roughness_lod,
};
pub use prepared::{Needs, PreparedEnvironment};
pub use sh::{irradiance_coefficients, irradiance_over_pi, project_sh9, sh9_basis};

use crate::cube::world_to_cube;
use crate::cubemap::CubeMap;
use crate::mips::MipChain;
use glam::Vec3;

/// The environment along unit world direction `d` for a surface of `roughness`, whose
/// neighbouring pixels' mirror lookups look along `d_dx` and `d_dy` (the pixel's
/// footprint, [`MipChain::sample_footprint`]): a trilinear read of the prefiltered `chain`
/// at the roughness's level.
///
/// Level 0 of the chain is the mirror, so between levels 0 and 1 the read blends the
/// mirror lookup itself, filtered by the footprint, into level 1. Reading level 0
/// unfiltered would alias wherever the footprint is large (small images, silhouettes),
/// and taking a coarser level for a large footprint would over-blur, the chain's levels
/// being GGX lobes wider than their texels. So at roughness 0 this is exactly the mirror
/// lookup.
pub fn sample_specular(
    env: &MipChain,
    chain: &[CubeMap],
    d: Vec3,
    neighbours: (Vec3, Vec3),
    roughness: f32,
) -> Vec3 {
    let levels = chain.len() as u32;
    let lod = roughness_lod(roughness, levels);
    let c = world_to_cube(d);
    let level = |i: u32| chain[(i as usize).min(chain.len() - 1)].sample_cube(c);
    if lod < 1.0 {
        let sharp = env.sample_footprint(d, neighbours, crate::footprint::Spread::Wide);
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

/// The direction a rough surface's reflection lobe points, seen from a view whose mirror
/// direction is `r`: R itself when smooth, bent towards the normal `n` by `α²` (α the
/// GGX width, roughness²), as Filament bends it. The prefiltered lobe is centred on R
/// (N = V = R); at grazing angles the real one leans towards N. Measured against the
/// path tracer (`tests/data/truth`, rough metal at 0.1, 0.3, 0.6, the CPU reference):
/// 2.51, 4.17, 6.57 codes centred on R, 2.50, 4.10, 5.07 bent so; Frostbite's stronger
/// bend (Lagarde and de Rousiers 2014, listing 22) 2.94, 4.53, 4.26, and its fit in N·V
/// (clamped to R) 2.51, 4.10, 4.67.
pub fn dominant_dir(n: Vec3, r: Vec3, roughness: f32) -> Vec3 {
    let a = roughness * roughness;
    r.lerp(n, a * a).normalize_or(r)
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
    glossy_fresnel(crate::optics::schlick(f0, n_dot_v), f0, roughness, n_dot_v)
}

/// A mirror's Fresnel reflectance `f` (Schlick's, or the exact equations' for a
/// transmissive material) plus the split sum's change from roughness 0 to `roughness`.
pub fn glossy_fresnel(f: f32, f0: f32, roughness: f32, n_dot_v: f32) -> f32 {
    if roughness <= 0.0 {
        return f;
    }
    let nv = n_dot_v.clamp(0.0, 1.0);
    (f + split_sum(f0, roughness, nv) - split_sum(f0, 0.0, nv)).clamp(0.0, 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::cube::Face;

    fn constant(size: u32, v: f32) -> MipChain {
        MipChain::build(CubeMap::from_fn_linear(size, "constant", true, |_| Vec3::splat(v)))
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
        let cube = CubeMap::from_fn_linear(n, "point", true, |d| {
            if d.y > 0.0 && d.x.abs() < 0.5 / n as f32 * 2.0 && d.z.abs() < 0.5 / n as f32 * 2.0 {
                Vec3::splat(100.0)
            } else {
                Vec3::ZERO
            }
        });
        // The lit texels and their solid angles, summed directly.
        let mut phi = 0.0;
        for yy in 0..n {
            for xx in 0..n {
                let v = cube.texel(Face::PosY, xx, yy).x;
                if v > 0.0 {
                    let st = glam::Vec2::new((xx as f32 + 0.5) / n as f32, (yy as f32 + 0.5) / n as f32)
                        * 2.0
                        - 1.0;
                    phi += v * 4.0 / (n * n) as f32 / (1.0 + st.length_squared()).powf(1.5);
                }
            }
        }
        let sh = project_sh9(&MipChain::build(cube));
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
                assert_eq!(specular_fresnel(f0, 0.0, nv), crate::optics::schlick(f0, nv));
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
        for level in prefilter(&env) {
            for face in Face::ALL {
                let v = level.texel(face, level.size() / 2, level.size() / 3);
                assert!((v - Vec3::ONE).abs().max_element() < 1e-3, "{}: {v}", level.label());
            }
        }
        // Half bright (+X side), half dark: the rougher, the more light spills to −X.
        let step = MipChain::build(CubeMap::from_fn_linear(32, "step", true, |d| {
            if d.x > 0.0 { Vec3::ONE } else { Vec3::ZERO }
        }));
        let chain = prefilter(&step);
        let near_edge = Vec3::new(-0.2, 0.0, -1.0).normalize();
        let mut last = sample_specular(&step, &chain, near_edge, (near_edge, near_edge), 0.0).x;
        assert!(last < 0.01);
        for r in [0.25, 0.5, 0.75, 1.0] {
            let v = sample_specular(&step, &chain, near_edge, (near_edge, near_edge), r).x;
            assert!(v > last, "roughness {r}: {v} after {last}");
            last = v;
        }
        assert!(last < 0.5, "still darker than the bright side: {last}");
        // Level 0 is the environment itself (at the size of the chain's base).
        assert_eq!(chain.len() as u32, prefilter_levels(32));
        assert_eq!(chain[0].texels(), step.base().texels());
        assert_eq!(prefilter_base(1024), 256);
    }
}
