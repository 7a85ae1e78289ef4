//! Exposure and tone mapping: from linear HDR radiance to displayable [0, 1].
//!
//! Both renderers shade in linear light, scale by the exposure `2^EV`, then apply one of
//! these per-pixel operators before the sRGB encode. The GPU does it per sample, before
//! the MSAA resolve (which antialiases bright edges better than resolving HDR values);
//! the CPU reference does the same before averaging its samples.
//!
//! With exposure 0 and [`ToneMapper::None`] an LDR environment looks exactly as it did
//! before tone mapping existed: values are only clamped to [0, 1], as a UNORM store does.

use glam::{Mat3, Vec3};
use serde::{Deserialize, Serialize};

/// A tone-mapping operator.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ToneMapper {
    /// Clamp to [0, 1].
    #[default]
    None,
    /// Stephen Hill's fit of the ACES RRT and sRGB ODT.
    AcesFitted,
    /// Khronos PBR Neutral: colours below about 0.8 pass unchanged, highlights roll off.
    PbrNeutral,
    /// Reinhard, per channel: `c / (1 + c)`.
    Reinhard,
}

impl ToneMapper {
    /// Every operator, in menu order.
    pub const ALL: [ToneMapper; 4] =
        [ToneMapper::None, ToneMapper::AcesFitted, ToneMapper::PbrNeutral, ToneMapper::Reinhard];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ToneMapper::None => "none",
            ToneMapper::AcesFitted => "aces",
            ToneMapper::PbrNeutral => "neutral",
            ToneMapper::Reinhard => "reinhard",
        }
    }

    /// Parse a command-line name.
    pub fn parse(text: &str) -> Option<ToneMapper> {
        ToneMapper::ALL.into_iter().find(|t| t.name().eq_ignore_ascii_case(text.trim()))
    }

    /// The index the shaders switch on.
    pub fn index(self) -> u32 {
        self as u32
    }

    /// Map linear radiance `c` (already exposed) to [0, 1].
    pub fn apply(self, c: Vec3) -> Vec3 {
        let c = c.max(Vec3::ZERO);
        match self {
            ToneMapper::None => c.min(Vec3::ONE),
            ToneMapper::AcesFitted => aces_fitted(c),
            ToneMapper::PbrNeutral => pbr_neutral(c),
            ToneMapper::Reinhard => c / (Vec3::ONE + c),
        }
    }
}

/// Exposure then tone mapping: `tonemap(c · 2^ev)`.
pub fn expose_and_map(c: Vec3, exposure_ev: f32, mapper: ToneMapper) -> Vec3 {
    mapper.apply(c * exposure_ev.exp2())
}

fn aces_fitted(c: Vec3) -> Vec3 {
    // sRGB to ACES-ish input space, the RRT + ODT rational fit, back to sRGB (Hill).
    // glam matrices are column-major: these are the transposes of the usual row lists.
    let input = Mat3::from_cols(
        Vec3::new(0.59719, 0.07600, 0.02840),
        Vec3::new(0.35458, 0.90834, 0.13383),
        Vec3::new(0.04823, 0.01566, 0.83777),
    );
    let output = Mat3::from_cols(
        Vec3::new(1.60475, -0.10208, -0.00327),
        Vec3::new(-0.53108, 1.10813, -0.07276),
        Vec3::new(-0.07367, -0.00605, 1.07602),
    );
    let v = input * c;
    let a = v * (v + 0.024_578_6) - 0.000_090_537;
    let b = v * (0.983_729 * v + 0.432_951) + 0.238_081;
    (output * (a / b)).clamp(Vec3::ZERO, Vec3::ONE)
}

fn pbr_neutral(c: Vec3) -> Vec3 {
    // Khronos PBR Neutral tone mapper, as specified.
    const START: f32 = 0.8 - 0.04;
    const DESATURATION: f32 = 0.15;
    let x = c.min_element();
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let c = c - offset;
    let peak = c.max_element();
    if peak < START {
        return c;
    }
    let d = 1.0 - START;
    let new_peak = 1.0 - d * d / (peak + d - START);
    let c = c * (new_peak / peak);
    let g = 1.0 - 1.0 / (DESATURATION * (peak - new_peak) + 1.0);
    c.lerp(Vec3::splat(new_peak), g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn none_at_exposure_zero_is_the_identity_on_ldr() {
        for v in [0.0, 0.001, 0.2, 0.5, 0.99, 1.0] {
            let c = Vec3::new(v, v * 0.5, 1.0 - v);
            assert_eq!(expose_and_map(c, 0.0, ToneMapper::None), c);
        }
        assert_eq!(ToneMapper::None.apply(Vec3::new(3.0, -1.0, 0.5)), Vec3::new(1.0, 0.0, 0.5));
    }

    #[test]
    fn operators_are_monotone_and_bounded() {
        for t in ToneMapper::ALL {
            assert!(t.apply(Vec3::ZERO).max_element().abs() < 1e-3, "{t:?} maps black near black");
            let mut last = -1.0f32;
            for i in 0..200 {
                let v = (i as f32 / 20.0).exp2() / 1000.0;
                let out = t.apply(Vec3::splat(v)).x;
                assert!(out >= last - 1e-6, "{t:?} is not monotone at {v}");
                assert!((0.0..=1.0).contains(&out), "{t:?}({v}) = {out}");
                last = out;
            }
            assert_eq!(ToneMapper::parse(t.name()), Some(t));
        }
        // Neutral leaves mid-tones alone (up to its small toe offset)...
        let mid = Vec3::new(0.5, 0.3, 0.2);
        assert!((pbr_neutral(mid) - (mid - 0.04)).length() < 1e-6);
        // ...and rolls highlights off below 1.
        assert!(pbr_neutral(Vec3::splat(10.0)).max_element() < 1.0);
        // Reinhard and ACES compress: 1.0 maps well below 1.
        assert!((ToneMapper::Reinhard.apply(Vec3::ONE).x - 0.5).abs() < 1e-6);
        assert!(ToneMapper::AcesFitted.apply(Vec3::ONE).x < 0.9);
        // Exposure doubles the input per stop.
        let c = Vec3::splat(0.1);
        assert_eq!(expose_and_map(c, 1.0, ToneMapper::None), Vec3::splat(0.2));
    }
}
