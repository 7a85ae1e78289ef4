//! How light passes through a material: its transmission weight, index of refraction,
//! thin or solid volume, absorption and dispersion ([`Transmission`]). The paths light
//! takes through the object are [`crate::refract`]'s.

use crate::optics::{fresnel_exact, fresnel_schlick};
use crate::params::{ParamError, check_range};
use glam::Vec3;
use serde::{Deserialize, Serialize};

/// Refractive indices accepted: from air (the object vanishes) to beyond any gem
/// (diamond is 2.42, rutile 2.9).
pub const IOR_RANGE: std::ops::RangeInclusive<f32> = 1.0..=4.0;

/// How light passes through the object. The default is opaque (weight 0).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Transmission {
    /// The fraction of the light that is not reflected which enters the object instead
    /// of being shaded by Phong (glTF `transmissionFactor`); 0 is opaque.
    pub weight: f32,
    /// Index of refraction (glTF `KHR_materials_ior`), in [`IOR_RANGE`].
    pub ior: f32,
    /// Fresnel from the exact dielectric equations (the default) instead of Schlick's
    /// approximation. Schlick's leaves a bright rim on an object of index 1, where the
    /// exact equations reflect nothing, and the two cost the same; opaque materials keep
    /// Schlick's, the product's model.
    pub exact_fresnel: bool,
    /// A thin shell (a bubble, a window) instead of a solid.
    pub thin_walled: bool,
    /// In world units: the wall of a thin-walled object, and the path length through a
    /// solid mesh (glTF `thicknessFactor`, read as is: a model is drawn at its own scale).
    /// The solid sphere and cube need none.
    pub thickness: f32,
    /// The colour white light turns after [`Transmission::attenuation_distance`] inside
    /// (linear RGB, each in (0, 1]).
    pub attenuation_color: Vec3,
    /// The distance, in world units, at which light inside has the attenuation colour;
    /// `None`: no absorption.
    pub attenuation_distance: Option<f32>,
    /// `KHR_materials_dispersion`'s dispersion, 20 / the Abbe number; 0 is none.
    pub dispersion: f32,
}

impl Default for Transmission {
    fn default() -> Self {
        Transmission {
            weight: 0.0,
            ior: 1.5,
            exact_fresnel: true,
            thin_walled: false,
            thickness: 0.1,
            attenuation_color: Vec3::ONE,
            attenuation_distance: None,
            dispersion: 0.0,
        }
    }
}

impl Transmission {
    /// Whether any light enters the object.
    pub fn is_on(&self) -> bool {
        self.weight > 0.0
    }

    /// Check every field: finite, within range.
    pub fn validate(&self) -> Result<(), ParamError> {
        check_range("transmission", "a number in [0, 1]", self.weight, 0.0, 1.0)?;
        check_range("IOR", "a number in [1, 4]", self.ior, *IOR_RANGE.start(), *IOR_RANGE.end())?;
        check_range("thickness", "a number in [0, 1000]", self.thickness, 0.0, 1000.0)?;
        let c = self.attenuation_color;
        if !(c.is_finite() && c.min_element() > 0.0 && c.max_element() <= 1.0) {
            return Err(ParamError::new("attenuation colour", "three numbers in (0, 1]", c));
        }
        if let Some(d) = self.attenuation_distance {
            check_range("attenuation distance", "a number in (0, 1e6]", d, f32::MIN_POSITIVE, 1e6)?;
        }
        check_range("dispersion", "a number in [0, 100]", self.dispersion, 0.0, 100.0)?;
        Ok(())
    }

    /// The index of each colour channel (red, green, blue). With dispersion `D`, the
    /// Abbe number is `V = 20 / D`, so `n_F − n_C = (n − 1) / V`: red (the C line) gets
    /// `n − h`, blue (F) `n + h`, with `h = (n − 1) · D / 40` (as the glTF sample viewer
    /// reads `KHR_materials_dispersion`).
    pub fn channel_iors(&self) -> [f32; 3] {
        let h = (self.ior - 1.0) * self.dispersion / 40.0;
        // Red can't go below air.
        [(self.ior - h).max(1.0), self.ior, self.ior + h]
    }

    /// Absorption per world unit of each channel, `σ = −ln(colour) / distance` (zero
    /// without absorption).
    pub fn sigma(&self) -> Vec3 {
        match self.attenuation_distance {
            Some(d) => {
                -Vec3::new(
                    self.attenuation_color.x.ln(),
                    self.attenuation_color.y.ln(),
                    self.attenuation_color.z.ln(),
                ) / d
            }
            None => Vec3::ZERO,
        }
    }

    /// Fresnel reflectance where a ray meets an interface at `cos_i` (the cosine of the
    /// angle of incidence) going from index `n1` to `n2`: exact or Schlick, as chosen.
    pub fn fresnel(&self, cos_i: f32, n1: f32, n2: f32) -> f32 {
        if self.exact_fresnel { fresnel_exact(cos_i, n1, n2) } else { fresnel_schlick(cos_i, n1, n2) }
    }
}
