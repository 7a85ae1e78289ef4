//! Baking an environment for other engines' image-based lighting: the GGX-prefiltered
//! specular chain, a diffuse irradiance cube, and the nine spherical-harmonic
//! coefficients, made by the same code the renderers use ([`crate::ibl`]).
//!
//! What each part holds, so that an engine reads it the way envmap drew it:
//!
//! - **specular**: mip level `i` of `levels` is the environment convolved with GGX of
//!   *perceptual* roughness `r = i / (levels − 1)` (GGX `α = r²`), with `N = V = R`
//!   (the split-sum approximation). Level 0 is the environment itself, resampled to at
//!   most [`crate::ibl::MAX_PREFILTER_SIZE`]. An engine picks the level
//!   `r · (levels − 1)`: Bevy's `EnvironmentMapLight`, the glTF sample viewer and
//!   Filament all map roughness to mip level that way. (envmap's own chain steps more
//!   finely at low roughness, [`crate::ibl::level_roughness`]; the bake keeps the engines'
//!   layout.)
//! - **diffuse**: `E(n) / π` for every normal `n`, the radiance a white Lambertian
//!   surface reflects (irradiance over π), from bands 0 to 2 of the spherical harmonics.
//!   Multiply by the albedo; this is what Bevy's diffuse map and the sample viewer's
//!   "lambertian" map hold.
//! - **sh9**: the radiance's projection `L_lm` on the real harmonics of bands 0 to 2, and
//!   the irradiance coefficients `L_lm · Â_l / π`, in world directions (+Y up, envmap's
//!   default camera looking down −Z), basis order `Y00, Y1−1, Y10, Y11, Y2−2, Y2−1, Y20,
//!   Y21, Y22` (as three.js's `SphericalHarmonics3` and Google's Filament order them).
//!
//! Both cube files store cube-space faces in layer order: a renderer that mirrors z
//! before its cube lookup, as envmap and Bevy do, sees the environment as envmap shows it.
//! [`Baked::reorient`] moves the texels for three.js, which mirrors x instead.

use crate::cube::Convention;
use crate::cubemap::CubeMap;
use crate::ibl::{Needs, PreparedEnvironment, irradiance_over_pi};
use glam::Vec3;

/// Face size of the diffuse irradiance cube: bands 0 to 2 vary slowly, 32² is plenty.
pub const DIFFUSE_SIZE: u32 = 32;

/// What [`bake`] makes.
#[derive(Clone, Debug)]
pub struct Baked {
    /// The GGX-prefiltered chain, level 0 first (see the module docs).
    pub specular: Vec<CubeMap>,
    /// Diffuse irradiance over π, [`DIFFUSE_SIZE`] a face, with its mip chain.
    pub diffuse: Vec<CubeMap>,
    /// The radiance's spherical-harmonic coefficients `L_lm`.
    pub sh9: [Vec3; 9],
    /// The irradiance coefficients `L_lm · Â_l / π`.
    pub irradiance: [Vec3; 9],
    /// How long the prefilter took, in milliseconds.
    pub prefilter_ms: f64,
    /// Whose convention the cube files' faces follow.
    pub convention: Convention,
}

/// Bake `env` (see the module docs); runs on all cores. An 8-bit environment is
/// filtered in floats, so the blurred levels keep their precision in HDR formats.
pub fn bake(env: CubeMap) -> Baked {
    let label = env.label().to_string();
    let env = env.to_linear_f32();
    let env = PreparedEnvironment::with(env, Needs { mips: true, prefiltered: false, sh9: true });
    // The engines' layout, not the renderer's own (whose steps are finer at low roughness).
    let start = std::time::Instant::now();
    let mut specular =
        crate::ibl::prefilter_with(env.mips().expect("prepared"), crate::ibl::engine_level_roughness);
    // Level 0 (roughness 0) stands for the cube itself: it keeps the alpha, where a
    // probe's bake holds one over the distance.
    if env.cube().has_alpha() {
        keep_alpha(&mut specular[0], env.cube());
    }
    let prefilter_ms = start.elapsed().as_secs_f64() * 1e3;
    let sh9 = *env.sh9().expect("prepared");
    let irradiance = env.irradiance().expect("prepared");
    let diffuse0 = CubeMap::from_fn_linear(DIFFUSE_SIZE, format!("{label} irradiance"), true, |d| {
        irradiance_over_pi(&irradiance, d)
    });
    let mut diffuse = vec![diffuse0];
    while diffuse.last().is_some_and(|c| c.size() > 1) {
        let next = diffuse.last().map(CubeMap::downsample).expect("non-empty");
        diffuse.push(next);
    }
    Baked { specular, diffuse, sh9, irradiance, prefilter_ms, convention: Convention::Envmap }
}

impl Baked {
    /// Move the cube files' texels for `convention` ([`Convention::reorient`]); the
    /// harmonics, in world directions, stay.
    pub fn reorient(&mut self, convention: Convention) {
        self.convention = convention;
        for level in self.specular.iter_mut().chain(self.diffuse.iter_mut()) {
            *level = convention
                .reorient(std::mem::replace(level, CubeMap::from_fn_linear(1, "", true, |_| Vec3::ZERO)));
        }
    }

    /// The coefficients as JSON, with what they mean.
    pub fn sh9_json(&self, source: &str) -> String {
        let rgb = |c: &[Vec3; 9]| c.iter().map(|v| [v.x, v.y, v.z]).collect::<Vec<_>>();
        let json = serde_json::json!({
            "source": source,
            "generator": format!("envmap {}", env!("CARGO_PKG_VERSION")),
            "basis": "real spherical harmonics, bands 0 to 2, order Y00 Y1-1 Y10 Y11 Y2-2 Y2-1 Y20 Y21 Y22",
            "directions": "world: +Y up, the default camera looks down -Z; Y1-1 = 0.488603 y, Y10 = 0.488603 z, Y11 = 0.488603 x",
            "radiance": rgb(&self.sh9),
            "radiance_note": "L_lm = integral of L(w) Y_lm(w) dw, linear RGB",
            "irradiance_over_pi": rgb(&self.irradiance),
            "irradiance_note": "c_lm = L_lm * A_l / pi (A = pi, 2pi/3, pi/4); sum c_lm Y_lm(n) = E(n) / pi, the radiance a white Lambertian surface reflects",
        });
        serde_json::to_string_pretty(&json).expect("plain values") + "\n"
    }

    /// KTX2 metadata for the specular chain: what its levels mean.
    pub fn specular_metadata(&self) -> Vec<(String, String)> {
        let levels = self.specular.len();
        vec![
            (
                "envmap.roughness".into(),
                format!(
                    "level i holds GGX perceptual roughness i / {} (alpha = roughness^2)",
                    levels.max(2) - 1
                ),
            ),
            ("envmap.convention".into(), convention_note(self.convention).into()),
        ]
    }

    /// KTX2 metadata for the diffuse cube.
    pub fn diffuse_metadata(&self) -> Vec<(String, String)> {
        vec![
            ("envmap.content".into(), "diffuse irradiance over pi, from SH bands 0 to 2".into()),
            ("envmap.convention".into(), convention_note(self.convention).into()),
        ]
    }
}

/// How a world direction finds its texel in files made for `convention`.
pub fn convention_note(convention: Convention) -> &'static str {
    match convention {
        Convention::Envmap => {
            "faces +X -X +Y -Y +Z -Z; world direction (x, y, z) is looked up at (x, y, -z) (envmap, Bevy, Unity, Babylon.js)"
        }
        Convention::ThreeJs => {
            "faces +X -X +Y -Y +Z -Z, turned for three.js: world direction (x, y, z) is looked up at (-x, y, z)"
        }
    }
}

/// Give `level` (the chain's level 0) `src`'s alpha: as it is where the sizes agree, else
/// filtered to the level's size as mips are (faces over `MAX_PREFILTER_SIZE` prefilter
/// from a smaller level 0).
fn keep_alpha(level: &mut CubeMap, src: &CubeMap) {
    if level.size() == src.size() {
        let kept = level.take_alpha_of(src);
        debug_assert!(kept, "level 0 of a chain is HDR");
        return;
    }
    let near = crate::mips::MipChain::build(src.alpha_cube());
    let lod = (src.size() as f32 / level.size() as f32).log2();
    let alpha = CubeMap::from_fn_rgba_supersampled(level.size(), 1, "alpha", |d| {
        Vec3::ZERO.extend(near.sample_lod(d, lod).x)
    });
    let kept = level.take_alpha_of(&alpha);
    debug_assert!(kept, "level 0 of a chain is HDR");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_sky_bakes_to_itself() {
        // A white sky: every prefiltered level is white, and so is the irradiance over π
        // (∫ cos / π over the hemisphere is 1); SH has band 0 only.
        let env = CubeMap::from_fn_linear(16, "white", true, |_| Vec3::splat(0.75));
        let baked = bake(env);
        assert_eq!(baked.specular.len(), 5);
        assert_eq!(baked.diffuse.len(), 6);
        for level in baked.specular.iter().chain(&baked.diffuse) {
            for face in crate::Face::ALL {
                let c = level.texel(face, 0, level.size() - 1);
                assert!((c - Vec3::splat(0.75)).abs().max_element() < 0.02, "{} {face}: {c}", level.label());
            }
        }
        assert!((baked.sh9[0] - Vec3::splat(0.75 * 0.282_095 * 4.0 * std::f32::consts::PI)).length() < 0.05);
        assert!(baked.sh9[1..].iter().all(|c| c.length() < 1e-3));
        let json: serde_json::Value = serde_json::from_str(&baked.sh9_json("white")).unwrap();
        assert_eq!(json["radiance"].as_array().unwrap().len(), 9);
    }

    #[test]
    fn a_probes_distances_stay_on_level_0_at_its_own_size_and_filtered_past_the_largest() {
        // Alpha 1/2 on +x's side, 1/4 elsewhere: one over the distance, as a probe bakes it.
        let near = |d: Vec3| if d.x > 0.0 { 0.5 } else { 0.25 };
        let max = crate::ibl::prefilter::MAX_PREFILTER_SIZE;
        for size in [32, 2 * max] {
            let probe = CubeMap::from_fn_rgba_supersampled(size, 1, "probe", |d| Vec3::ONE.extend(near(d)));
            let level = &bake(probe).specular[0];
            assert_eq!(level.size(), size.min(max));
            for (face, want) in [(crate::Face::PosX, 0.5), (crate::Face::NegX, 0.25)] {
                let at = level.size() / 2;
                assert_eq!(level.texel_alpha(face, at, at), want, "{size}: {face}");
            }
        }
    }
}
