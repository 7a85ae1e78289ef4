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
    /// AgX (Troy Sobotka's, as Blender ships it), in the form three.js (r160 and later)
    /// and Filament implement: highlights desaturate towards white instead of clipping to
    /// a primary.
    AgX,
}

impl ToneMapper {
    /// Every operator, in menu order.
    pub const ALL: [ToneMapper; 5] = [
        ToneMapper::None,
        ToneMapper::AcesFitted,
        ToneMapper::PbrNeutral,
        ToneMapper::Reinhard,
        ToneMapper::AgX,
    ];

    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            ToneMapper::None => "none",
            ToneMapper::AcesFitted => "aces",
            ToneMapper::PbrNeutral => "neutral",
            ToneMapper::Reinhard => "reinhard",
            ToneMapper::AgX => "agx",
        }
    }

    /// Every command-line name, for messages: "none, aces, neutral, reinhard or agx".
    pub fn names() -> String {
        let names: Vec<&str> = ToneMapper::ALL.iter().map(|t| t.name()).collect();
        format!("{} or {}", names[..names.len() - 1].join(", "), names[names.len() - 1])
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
            ToneMapper::AgX => agx(c),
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

/// AgX's log encoding covers middle grey (0.18) from 10 stops below to 6.5 above.
const AGX_MIN_EV: f32 = -12.47393;
const AGX_MAX_EV: f32 = 4.026069;

fn agx(c: Vec3) -> Vec3 {
    // Linear Rec.709 to Rec.2020 and back (ITU-R BT.2407), columns.
    let to_2020 = Mat3::from_cols(
        Vec3::new(0.6274, 0.0691, 0.0164),
        Vec3::new(0.3293, 0.9195, 0.0880),
        Vec3::new(0.0433, 0.0113, 0.8956),
    );
    let from_2020 = Mat3::from_cols(
        Vec3::new(1.6605, -0.1246, -0.0182),
        Vec3::new(-0.5876, 1.1329, -0.1006),
        Vec3::new(-0.0728, -0.0083, 1.1187),
    );
    // AgX's inset (towards the achromatic axis, so that bright saturated colours
    // desaturate before they clip) and its outset, as Filament derives them.
    let inset = Mat3::from_cols(
        Vec3::new(0.856_627_15, 0.137_318_97, 0.111_898_21),
        Vec3::new(0.095_121_24, 0.761_242, 0.076_799_42),
        Vec3::new(0.048_251_61, 0.101_439_04, 0.811_302_37),
    );
    let outset = Mat3::from_cols(
        Vec3::new(1.127_100_6, -0.141_329_76, -0.141_329_76),
        Vec3::new(-0.110_606_64, 1.157_823_7, -0.110_606_64),
        Vec3::new(-0.016_493_94, -0.016_493_94, 1.251_936_4),
    );
    let v = (inset * (to_2020 * c)).max(Vec3::splat(1e-10));
    let log = Vec3::new(v.x.log2(), v.y.log2(), v.z.log2());
    let x = ((log - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV)).clamp(Vec3::ZERO, Vec3::ONE);
    // The sigmoid: the polynomial fit of AgX's base contrast curve.
    let (x2, x4) = (x * x, x * x * x * x);
    let curve =
        15.5 * x4 * x2 - 40.14 * x4 * x + 31.96 * x4 - 6.868 * x2 * x + 0.4298 * x2 + 0.1191 * x - 0.00232;
    let display = (outset * curve).max(Vec3::ZERO).powf(2.2);
    (from_2020 * display).clamp(Vec3::ZERO, Vec3::ONE)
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
        // AgX against three.js r187's GLSL evaluated in double precision (numpy): middle
        // grey, white, and a red that desaturates towards white as it brightens.
        for (input, want) in [
            (Vec3::splat(0.18), Vec3::new(0.214_549, 0.214_502, 0.214_499)),
            (Vec3::ONE, Vec3::new(0.590_229, 0.590_136, 0.590_102)),
            (Vec3::new(0.5, 0.0, 0.0), Vec3::new(0.500_606, 0.039_989, 0.023_884)),
            (Vec3::new(50.0, 0.0, 0.0), Vec3::new(1.0, 0.905_164, 0.843_652)),
        ] {
            let got = agx(input);
            assert!((got - want).abs().max_element() < 2e-4, "agx({input}) = {got}, three.js {want}");
        }
        assert_eq!(ToneMapper::names(), "none, aces, neutral, reinhard or agx");
        // Exposure doubles the input per stop.
        let c = Vec3::splat(0.1);
        assert_eq!(expose_and_map(c, 1.0, ToneMapper::None), Vec3::splat(0.2));
    }
}
