//! A glTF material's factors and extensions as envmap reads them: sanitised factors,
//! the transmission of `KHR_materials_transmission`, `_ior`, `_volume` and `_dispersion`,
//! and textures with their samplers.

use super::{ModelTexture, wrap_of};
use glam::Vec3;
use std::sync::Arc;

/// A base colour factor with NaN and infinities replaced (by white's 1).
pub(super) fn sanitize_factor(f: [f32; 4]) -> [f32; 4] {
    f.map(|c| finite_or(c, 1.0).clamp(0.0, 1.0))
}

/// A material's transmission from the `KHR_materials_*` extensions, each value as the
/// extension defines its default and range (out-of-range values are clamped into it):
/// `transmissionFactor` (0), `ior` (1.5; below 1, including the spec's special 0, falls
/// back to 1.5), `thicknessFactor` (0: thin-walled),
/// `attenuationColor` (white), `attenuationDistance` (infinite), `dispersion` (0).
/// Without a transmission factor above 0 the material is opaque.
pub(super) fn transmission_of(m: &gltf::Material) -> Option<crate::material::Transmission> {
    let number = |ext: &str, key: &str| -> Option<f32> {
        let v = m.extension_value(ext)?.get(key)?.as_f64()? as f32;
        v.is_finite().then_some(v)
    };
    let weight = number("KHR_materials_transmission", "transmissionFactor").unwrap_or(0.0).clamp(0.0, 1.0);
    if weight <= 0.0 {
        return None;
    }
    let range = crate::material::IOR_RANGE;
    let ior = number("KHR_materials_ior", "ior").filter(|n| *n >= 1.0).unwrap_or(1.5).min(*range.end());
    let thickness = number("KHR_materials_volume", "thicknessFactor").unwrap_or(0.0).clamp(0.0, 1000.0);
    let color = m
        .extension_value("KHR_materials_volume")
        .and_then(|v| v.get("attenuationColor")?.as_array().cloned())
        .filter(|a| a.len() == 3)
        .map(|a| {
            Vec3::from_array(std::array::from_fn(|i| a[i].as_f64().unwrap_or(1.0) as f32))
                .clamp(Vec3::splat(1e-3), Vec3::ONE)
        })
        .unwrap_or(Vec3::ONE);
    let distance =
        number("KHR_materials_volume", "attenuationDistance").filter(|d| *d > 0.0).map(|d| d.min(1e6));
    Some(crate::material::Transmission {
        weight,
        ior,
        // The volume extension's thickness 0 is its way of saying thin-walled.
        thin_walled: thickness == 0.0,
        thickness,
        attenuation_color: color,
        attenuation_distance: distance.filter(|_| color != Vec3::ONE),
        dispersion: number("KHR_materials_dispersion", "dispersion").unwrap_or(0.0).clamp(0.0, 100.0),
        ..crate::material::Transmission::default()
    })
}

pub(super) fn finite_or(x: f32, or: f32) -> f32 {
    if x.is_finite() { x } else { or }
}

/// The texture slot for `tex`: `slot` itself if its wrap modes are `tex`'s, else a slot
/// that shares its pixels (an `Arc`) under `tex`'s wrap modes.
pub(super) fn with_sampler(textures: &mut Vec<ModelTexture>, slot: usize, tex: &gltf::Texture) -> usize {
    let wrap = wrap_of(tex);
    if textures[slot].wrap == wrap {
        return slot;
    }
    if let Some(i) =
        textures.iter().position(|t| t.wrap == wrap && Arc::ptr_eq(&t.image, &textures[slot].image))
    {
        return i;
    }
    let shared = ModelTexture { image: textures[slot].image.clone(), wrap };
    textures.push(shared);
    textures.len() - 1
}
