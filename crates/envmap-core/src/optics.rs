//! Optics: mirror reflection, Snell's law and the Fresnel terms, with no parameter of any
//! material in them. The shading model ([`crate::material`]), the paths through a clear
//! object ([`crate::refract`]) and the ray tracer all take them from here; their WGSL
//! twins are `shaders/material.wgsl` and `shaders/refract.wgsl`.

use glam::Vec3;

/// Mirror reflection `R = 2(N·V)N − V` of the unit vector `v` (surface to eye) about the
/// unit normal `n`. `R` points away from the surface, towards what the mirror shows.
#[inline]
pub fn reflect(n: Vec3, v: Vec3) -> Vec3 {
    2.0 * n.dot(v) * n - v
}

/// Schlick's Fresnel approximation `F0 + (1 − F0)(1 − cos θ)^5`, with
/// `cos θ = max(N·V, 0)` given as `n_dot_v`.
#[inline]
pub fn schlick(f0: f32, n_dot_v: f32) -> f32 {
    let c = n_dot_v.clamp(0.0, 1.0);
    let m = 1.0 - c;
    let m2 = m * m;
    f0 + (1.0 - f0) * m2 * m2 * m
}

/// Reflectance at normal incidence of an interface between indices `n1` and `n2`:
/// `((n1 − n2) / (n1 + n2))²` (0.04 for air and glass).
pub fn f0_from_ior(n1: f32, n2: f32) -> f32 {
    let r = (n1 - n2) / (n1 + n2);
    r * r
}

/// Snell's law: the refracted direction of unit direction `d` (travelling towards the
/// surface) through unit normal `n` (facing against `d`), with `eta = n1 / n2`; `None`
/// under total internal reflection.
pub fn refract(d: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    let cos_i = -n.dot(d);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(eta * d + (eta * cos_i - cos_t) * n)
}

/// The exact Fresnel reflectance of unpolarised light, from `n1` to `n2` at incidence
/// cosine `cos_i`: the mean of the s and p reflectances, 1 under total internal reflection.
pub fn fresnel_exact(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let eta = n1 / n2;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
    if sin2_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    let rs = (n1 * cos_i - n2 * cos_t) / (n1 * cos_i + n2 * cos_t);
    let rp = (n1 * cos_t - n2 * cos_i) / (n1 * cos_t + n2 * cos_i);
    0.5 * (rs * rs + rp * rp)
}

/// Schlick's approximation for an interface from `n1` to `n2`, taking the cosine on the
/// less dense side (the transmitted one when leaving glass), without which it is wrong
/// inside: 1 under total internal reflection.
pub fn fresnel_schlick(cos_i: f32, n1: f32, n2: f32) -> f32 {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let c = if n1 > n2 {
        let eta = n1 / n2;
        let sin2_t = eta * eta * (1.0 - cos_i * cos_i);
        if sin2_t >= 1.0 {
            return 1.0;
        }
        (1.0 - sin2_t).sqrt()
    } else {
        cos_i
    };
    schlick(f0_from_ior(n1, n2), c)
}
