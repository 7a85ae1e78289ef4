//! Materials, Fresnel parameters and the shading model.
//!
//! A reflective surface's outgoing radiance is the Fresnel-weighted blend
//!
//! ```text
//! L_o = F · L_m + (1 − F) · L_d
//! ```
//!
//! of the mirror term `L_m` (the environment along the reflection vector) and local
//! Phong shading `L_d`. `F` is Schlick's approximation with the material's reflectance at
//! normal incidence `F0`; presets cover a dielectric (0.04, glass or plastic), a
//! moderately reflective surface (0.1) and a metal (1.0). Turning environment mapping
//! off leaves `L_o = L_d`, the classic comparison.
//!
//! The same functions run in the CPU reference renderer and, transcribed, in the WGSL
//! shaders; the GPU tests compare the two.

mod transmission;

pub use crate::params::ParamError;
pub use transmission::{IOR_RANGE, Transmission};

use crate::optics::{f0_from_ior, reflect, schlick};
use crate::params::check_range;
use glam::Vec3;
use serde::{Deserialize, Serialize};
use std::fmt;

/// Reflectance at normal incidence, always a finite value in `[0, 1]`.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd, Serialize, Deserialize)]
#[serde(try_from = "f32", into = "f32")]
pub struct F0(f32);

impl F0 {
    /// Glass, water, plastic: 4 % reflected head-on.
    pub const DIELECTRIC: F0 = F0(0.04);
    /// A moderately reflective surface.
    pub const MODERATE: F0 = F0(0.1);
    /// A perfect mirror metal: everything reflected.
    pub const METAL: F0 = F0(1.0);

    /// Validate `value`: finite and within `[0, 1]`.
    pub fn new(value: f32) -> Result<F0, ParamError> {
        check_range("F0", "a number in [0, 1]", value, 0.0, 1.0).map(F0)
    }

    /// The value.
    pub fn get(self) -> f32 {
        self.0
    }

    /// Parse a preset name (`dielectric`, `moderate`, `metal`) or a number.
    pub fn parse(text: &str) -> Result<F0, ParamError> {
        match text.trim().to_ascii_lowercase().as_str() {
            "dielectric" => Ok(F0::DIELECTRIC),
            "moderate" => Ok(F0::MODERATE),
            "metal" => Ok(F0::METAL),
            other => match other.parse::<f32>() {
                Ok(v) => F0::new(v),
                Err(_) => Err(ParamError::new(
                    "F0",
                    "dielectric, moderate, metal or a number in [0, 1]",
                    format!("{text:?}"),
                )),
            },
        }
    }
}

impl Default for F0 {
    fn default() -> Self {
        F0::MODERATE
    }
}

impl TryFrom<f32> for F0 {
    type Error = ParamError;
    fn try_from(v: f32) -> Result<F0, ParamError> {
        F0::new(v)
    }
}

impl From<F0> for f32 {
    fn from(f: F0) -> f32 {
        f.0
    }
}

impl fmt::Display for F0 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.0)
    }
}

/// The named F0 presets, for menus and buttons.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum F0Preset {
    /// 0.04.
    Dielectric,
    /// 0.1.
    Moderate,
    /// 1.0.
    Metal,
}

impl F0Preset {
    /// All presets, from least to most reflective.
    pub const ALL: [F0Preset; 3] = [F0Preset::Dielectric, F0Preset::Moderate, F0Preset::Metal];

    /// The F0 value of this preset.
    pub fn f0(self) -> F0 {
        match self {
            F0Preset::Dielectric => F0::DIELECTRIC,
            F0Preset::Moderate => F0::MODERATE,
            F0Preset::Metal => F0::METAL,
        }
    }

    /// A human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            F0Preset::Dielectric => "Dielectric",
            F0Preset::Moderate => "Moderate",
            F0Preset::Metal => "Metal",
        }
    }
}

/// One directional light ("the sun").
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct DirectionalLight {
    /// Unit direction from the surface **towards** the light.
    pub direction: Vec3,
    /// Linear RGB radiance scale.
    pub color: Vec3,
}

impl DirectionalLight {
    /// The default light direction; the built-in sky puts its sun here too, so the Phong
    /// highlight and the sun's reflection agree.
    pub const DEFAULT_DIRECTION: Vec3 = Vec3::new(0.455_842_3, 0.683_763_5, 0.569_802_9);

    /// A light from `direction` (normalised here), which must be finite and non-zero.
    pub fn new(direction: Vec3, color: Vec3) -> Result<Self, ParamError> {
        let len = direction.length();
        if !(len.is_finite() && len > 1e-6) {
            return Err(ParamError::new("light direction", "a finite, non-zero vector", direction));
        }
        if !(color.is_finite() && color.min_element() >= 0.0) {
            return Err(ParamError::new("light colour", "finite and non-negative", color));
        }
        Ok(DirectionalLight { direction: direction / len, color })
    }
}

impl DirectionalLight {
    /// The direction as (azimuth, elevation) in degrees: azimuth about +Y from +Z
    /// towards +X, elevation above the horizon.
    pub fn azimuth_elevation_deg(&self) -> (f32, f32) {
        let d = self.direction;
        (d.x.atan2(d.z).to_degrees(), d.y.clamp(-1.0, 1.0).asin().to_degrees())
    }

    /// The unit direction of (azimuth, elevation) in degrees, as
    /// [`DirectionalLight::azimuth_elevation_deg`] measures them.
    pub fn direction_from_azimuth_elevation_deg(azimuth: f32, elevation: f32) -> Vec3 {
        let (az, el) = (azimuth.to_radians(), elevation.to_radians());
        Vec3::new(el.cos() * az.sin(), el.sin(), el.cos() * az.cos())
    }
}

impl Default for DirectionalLight {
    fn default() -> Self {
        DirectionalLight { direction: Self::DEFAULT_DIRECTION, color: Vec3::ONE }
    }
}

/// Surface parameters of the reflective object.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Material {
    /// Linear RGB albedo of the Phong term.
    pub base_color: Vec3,
    /// Phong exponent; larger is a tighter highlight.
    pub shininess: f32,
    /// Weight of the Phong specular highlight.
    pub specular: f32,
    /// Weight of the ambient term (a fraction of the base colour), when the scene does
    /// not use diffuse image-based lighting.
    pub ambient: f32,
    /// GGX roughness in [0, 1]: 0 is the mirror, larger blurs the reflection
    /// ([`crate::ibl`]).
    pub roughness: f32,
    /// Reflectance at normal incidence.
    pub f0: F0,
    /// Environment mapping on: `L_o = F·L_m + (1 − F)·L_d`; off: `L_o = L_d`.
    pub env_mapping: bool,
    /// For a glTF model: take F0 from each primitive's metallic factor instead of
    /// [`Material::f0`], and the base colour from its material (see [`crate::model`]).
    pub f0_from_model: bool,
    /// Light through the object ([`crate::refract`]); opaque by default. When on, `F`
    /// comes from its index of refraction instead of [`Material::f0`].
    pub transmission: Transmission,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            base_color: Vec3::new(0.8, 0.1, 0.1),
            shininess: 64.0,
            specular: 0.5,
            ambient: 0.1,
            roughness: 0.0,
            f0: F0::default(),
            env_mapping: true,
            f0_from_model: false,
            transmission: Transmission::default(),
        }
    }
}

impl Material {
    /// Set the index of refraction, and F0 to the reflectance it gives head-on from air,
    /// `((n − 1)/(n + 1))²`, so that the two agree when transmission is switched off.
    pub fn set_ior(&mut self, n: f32) {
        self.transmission.ior = n;
        if let Ok(f0) = F0::new(f0_from_ior(1.0, n)) {
            self.f0 = f0;
        }
    }

    /// Check every field: finite, colours in `[0, 1]`, shininess in `[1, 10000]`,
    /// weights in `[0, 1]`.
    pub fn validate(&self) -> Result<(), ParamError> {
        let c = self.base_color;
        if !(c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= 1.0) {
            return Err(ParamError::new("base colour", "three numbers in [0, 1]", c));
        }
        check_range("shininess", "a number in [1, 10000]", self.shininess, 1.0, 10000.0)?;
        check_range("specular", "a number in [0, 1]", self.specular, 0.0, 1.0)?;
        check_range("ambient", "a number in [0, 1]", self.ambient, 0.0, 1.0)?;
        check_range("roughness", "a number in [0, 1]", self.roughness, 0.0, 1.0)?;
        F0::new(self.f0.get())?;
        self.transmission.validate()
    }
}

/// Everything the shading model needs at one surface point, all unit vectors.
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    /// Unit surface normal, facing the viewer.
    pub n: Vec3,
    /// Unit vector from the surface to the eye.
    pub v: Vec3,
}

impl SurfacePoint {
    /// The mirror direction `R = 2(N·V)N − V`.
    pub fn reflection(&self) -> Vec3 {
        reflect(self.n, self.v)
    }

    /// `cos θ = max(N·V, 0)`.
    pub fn n_dot_v(&self) -> f32 {
        self.n.dot(self.v).max(0.0)
    }
}

/// Local Phong shading `L_d`: ambient + Lambert diffuse + specular highlight, with the
/// constant ambient weight [`Material::ambient`].
pub fn phong(material: &Material, light: &DirectionalLight, p: &SurfacePoint) -> Vec3 {
    phong_with_ambient(material, light, p, Vec3::splat(material.ambient))
}

/// Local Phong shading `L_d`:
/// `ambient·base + base·light·max(N·L, 0) + specular·light·max(R_L·V, 0)^shininess`,
/// with `R_L` the light direction mirrored about `N`. The highlight is gated by `N·L > 0`
/// so that no light leaks through to the dark side. `ambient` is the ambient light: the
/// constant weight, or the environment's irradiance `E(N)/π` ([`crate::ibl`]).
pub fn phong_with_ambient(
    material: &Material,
    light: &DirectionalLight,
    p: &SurfacePoint,
    ambient: Vec3,
) -> Vec3 {
    let n_dot_l = p.n.dot(light.direction);
    let ambient = ambient * material.base_color;
    if n_dot_l <= 0.0 {
        return ambient;
    }
    let diffuse = material.base_color * light.color * n_dot_l;
    let r_l = reflect(p.n, light.direction);
    let spec = material.specular * r_l.dot(p.v).max(0.0).powf(material.shininess);
    ambient + diffuse + light.color * spec
}

/// The Fresnel weight `F` of an opaque material at this point (a transmissive one takes
/// `F` from its index: [`Transmission::fresnel`]).
pub fn fresnel(material: &Material, p: &SurfacePoint) -> f32 {
    schlick(material.f0.get(), p.n_dot_v())
}

/// Blend the mirror term `l_m` with local shading `l_d`: `F·L_m + (1 − F)·L_d`, or just
/// `L_d` with environment mapping off.
pub fn blend(material: &Material, f: f32, l_m: Vec3, l_d: Vec3) -> Vec3 {
    if material.env_mapping { f * l_m + (1.0 - f) * l_d } else { l_d }
}

/// The material presets: an opaque plastic and metal, and three clear dielectrics.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum MaterialPreset {
    /// Opaque, F0 0.04.
    Plastic,
    /// Opaque mirror, F0 1.
    Metal,
    /// Clear glass, n = 1.5.
    Glass,
    /// Water, n = 1.33.
    Water,
    /// Diamond, n = 2.42, with its dispersion (Abbe number 55).
    Diamond,
}

impl MaterialPreset {
    /// All presets, in menu order.
    pub const ALL: [MaterialPreset; 5] = [
        MaterialPreset::Plastic,
        MaterialPreset::Metal,
        MaterialPreset::Glass,
        MaterialPreset::Water,
        MaterialPreset::Diamond,
    ];

    /// A human-readable name.
    pub fn name(self) -> &'static str {
        match self {
            MaterialPreset::Plastic => "Plastic",
            MaterialPreset::Metal => "Metal",
            MaterialPreset::Glass => "Glass",
            MaterialPreset::Water => "Water",
            MaterialPreset::Diamond => "Diamond",
        }
    }

    /// Parse a name, in any case.
    pub fn parse(text: &str) -> Option<MaterialPreset> {
        Self::ALL.into_iter().find(|p| p.name().eq_ignore_ascii_case(text.trim()))
    }

    /// The index of refraction of the clear presets.
    pub fn ior(self) -> Option<f32> {
        match self {
            MaterialPreset::Glass => Some(1.5),
            MaterialPreset::Water => Some(1.33),
            MaterialPreset::Diamond => Some(2.42),
            MaterialPreset::Plastic | MaterialPreset::Metal => None,
        }
    }

    /// Lay this preset over `m`: F0, transmission and IOR; colour, roughness and the
    /// rest stay.
    pub fn apply(self, m: &mut Material) {
        match self {
            MaterialPreset::Plastic => {
                m.f0 = F0::DIELECTRIC;
                m.transmission.weight = 0.0;
            }
            MaterialPreset::Metal => {
                m.f0 = F0::METAL;
                m.transmission.weight = 0.0;
            }
            clear => {
                m.set_ior(clear.ior().unwrap_or(1.5));
                m.transmission.weight = 1.0;
                m.transmission.thin_walled = false;
                // Diamond's Abbe number is 55 (dispersion 0.36); glass ~ 60, water ~ 56.
                m.transmission.dispersion = if clear == MaterialPreset::Diamond { 20.0 / 55.0 } else { 0.0 };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    fn close3(a: Vec3, b: Vec3) -> bool {
        (a - b).abs().max_element() < 1e-5
    }

    #[test]
    fn light_angles_round_trip() {
        let l = DirectionalLight::default();
        let (az, el) = l.azimuth_elevation_deg();
        let back = DirectionalLight::direction_from_azimuth_elevation_deg(az, el);
        assert!(close3(back, l.direction), "{back} vs {}", l.direction);
        // Straight ahead of the default camera's eye (+Z) is azimuth 0; +X is 90.
        assert!(close3(DirectionalLight::direction_from_azimuth_elevation_deg(0.0, 0.0), Vec3::Z));
        assert!(close3(DirectionalLight::direction_from_azimuth_elevation_deg(90.0, 0.0), Vec3::X));
        assert!(close3(DirectionalLight::direction_from_azimuth_elevation_deg(0.0, 90.0), Vec3::Y));
    }

    #[test]
    fn reflection_known_cases() {
        // Head-on: the mirror sends the view straight back.
        assert!(close3(reflect(Vec3::Z, Vec3::Z), Vec3::Z));
        // 45° incidence on a floor.
        let v = Vec3::new(-1.0, 1.0, 0.0).normalize();
        assert!(close3(reflect(Vec3::Y, v), Vec3::new(1.0, 1.0, 0.0).normalize()));
        // Grazing: R = −V.
        assert!(close3(reflect(Vec3::Y, Vec3::X), Vec3::NEG_X));
        // R is unit, and the angle to N equals that of V.
        let n = Vec3::new(0.3, 0.9, -0.2).normalize();
        let v = Vec3::new(-0.5, 0.4, 0.7).normalize();
        let r = reflect(n, v);
        assert!((r.length() - 1.0).abs() < 1e-6);
        assert!((r.dot(n) - v.dot(n)).abs() < 1e-6);
        // N, V and R are coplanar.
        assert!(n.cross(v).dot(r).abs() < 1e-6);
    }

    #[test]
    fn schlick_known_cases() {
        assert_eq!(schlick(0.04, 1.0), 0.04);
        assert_eq!(schlick(1.0, 0.3), 1.0);
        assert_eq!(schlick(0.04, 0.0), 1.0);
        // Behind the surface clamps like grazing.
        assert_eq!(schlick(0.1, -0.5), 1.0);
        // 60°: (1 − 0.5)^5 = 1/32.
        let f = schlick(0.04, 0.5);
        assert!((f - (0.04 + 0.96 / 32.0)).abs() < 1e-7);
        // Monotone in angle.
        let mut last = 0.0;
        for i in (0..=100).rev() {
            let f = schlick(0.1, i as f32 / 100.0);
            assert!(f >= last);
            last = f;
        }
    }

    use super::*;

    #[test]
    fn f0_presets_and_parsing() {
        assert_eq!(F0::parse("dielectric").unwrap().get(), 0.04);
        assert_eq!(F0::parse("Moderate").unwrap().get(), 0.1);
        assert_eq!(F0::parse("metal").unwrap().get(), 1.0);
        assert_eq!(F0::parse("0.5").unwrap().get(), 0.5);
        assert_eq!(F0::parse("0").unwrap().get(), 0.0);
        assert_eq!(F0::parse("1").unwrap().get(), 1.0);
        for bad in ["-0.1", "1.01", "NaN", "inf", "shiny", ""] {
            let e = F0::parse(bad).unwrap_err();
            assert!(e.to_string().starts_with("F0 must be"), "{bad}: {e}");
        }
        assert!(F0::new(f32::NAN).unwrap_err().to_string().contains("NaN"));
        for p in F0Preset::ALL {
            assert_eq!(F0::parse(p.name()).unwrap(), p.f0());
        }
    }

    #[test]
    fn f0_serde_rejects_out_of_range() {
        let ok: Result<F0, _> = F0::try_from(0.3);
        assert!(ok.is_ok());
        assert!(F0::try_from(2.0).is_err());
    }

    #[test]
    fn material_validation() {
        assert!(Material::default().validate().is_ok());
        let bad = Material { shininess: f32::NAN, ..Material::default() };
        assert!(bad.validate().unwrap_err().to_string().contains("shininess"));
        let bad = Material { base_color: Vec3::new(0.5, 1.5, 0.0), ..Material::default() };
        assert!(bad.validate().is_err());
    }

    #[test]
    fn light_validation() {
        assert!(DirectionalLight::new(Vec3::ZERO, Vec3::ONE).is_err());
        assert!(DirectionalLight::new(Vec3::new(f32::NAN, 1.0, 0.0), Vec3::ONE).is_err());
        let l = DirectionalLight::new(Vec3::new(0.0, 3.0, 0.0), Vec3::ONE).unwrap();
        assert_eq!(l.direction, Vec3::Y);
        assert!((DirectionalLight::DEFAULT_DIRECTION.length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn phong_terms() {
        let m = Material {
            base_color: Vec3::new(0.5, 0.25, 1.0),
            shininess: 10.0,
            specular: 0.5,
            ambient: 0.1,
            ..Material::default()
        };
        let light = DirectionalLight { direction: Vec3::Y, color: Vec3::ONE };
        // Light, view and normal aligned: ambient + full diffuse + full highlight.
        let p = SurfacePoint { n: Vec3::Y, v: Vec3::Y };
        let l = phong(&m, &light, &p);
        let want = 0.1 * m.base_color + m.base_color + Vec3::splat(0.5);
        assert!((l - want).abs().max_element() < 1e-6);
        // Light from behind: ambient only.
        let p = SurfacePoint { n: Vec3::NEG_Y, v: Vec3::NEG_Y };
        assert!((phong(&m, &light, &p) - 0.1 * m.base_color).abs().max_element() < 1e-6);
        // Light at 60° from the normal, viewer off the mirror direction: diffuse halves.
        let light = DirectionalLight { direction: Vec3::new(3f32.sqrt() / 2.0, 0.5, 0.0), color: Vec3::ONE };
        let p = SurfacePoint { n: Vec3::Y, v: Vec3::new(3f32.sqrt() / 2.0, 0.5, 0.0) };
        let l = phong(&m, &light, &p);
        // R_L = (−√3/2, 1/2, 0); R_L·V = −3/4 + 1/4 < 0, so no highlight.
        let want = 0.1 * m.base_color + 0.5 * m.base_color;
        assert!((l - want).abs().max_element() < 1e-6);
    }

    #[test]
    fn blend_switch() {
        let on = Material::default();
        let off = Material { env_mapping: false, ..on };
        let (lm, ld) = (Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 1.0, 0.0));
        assert_eq!(blend(&on, 0.25, lm, ld), Vec3::new(0.25, 0.75, 0.0));
        assert_eq!(blend(&off, 0.25, lm, ld), ld);
        assert_eq!(blend(&on, 1.0, lm, ld), lm);
    }
}
