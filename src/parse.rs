//! The command line's value parsers: each turns one flag's text into its value, or
//! refuses it in one line with the range it must lie in.

use envmap_core::{DirectionalLight, F0, OrbitCamera};
use glam::Vec3;

pub fn parse_convention(s: &str) -> Result<envmap_core::Convention, String> {
    envmap_core::Convention::parse(s)
        .ok_or_else(|| format!("unknown convention {s:?}; expected envmap or threejs"))
}

pub fn parse_f0(s: &str) -> Result<F0, String> {
    F0::parse(s).map_err(|e| e.to_string())
}

pub fn parse_f32(s: &str) -> Result<f32, String> {
    let v: f32 = s.trim().parse().map_err(|_| format!("{s:?} is not a number"))?;
    if v.is_finite() { Ok(v) } else { Err(format!("{s:?} is not a finite number")) }
}

pub fn parse_finite(s: &str) -> Result<f32, String> {
    parse_f32(s)
}

/// `--env-rotation`: degrees, within the scene's own range (`Scene::validate`).
pub fn parse_env_rotation(s: &str) -> Result<f32, String> {
    in_range(s, -1e6, 1e6)
}

pub fn in_range(s: &str, lo: f32, hi: f32) -> Result<f32, String> {
    let v = parse_f32(s)?;
    if (lo..=hi).contains(&v) { Ok(v) } else { Err(format!("{v} is outside [{lo}, {hi}]")) }
}

pub fn parse_unit(s: &str) -> Result<f32, String> {
    in_range(s, 0.0, 1.0)
}

pub fn parse_preset(s: &str) -> Result<envmap_core::MaterialPreset, String> {
    envmap_core::MaterialPreset::parse(s)
        .ok_or_else(|| format!("{s:?} is not a material; use plastic, metal, glass, water or diamond"))
}

pub fn parse_ior(s: &str) -> Result<f32, String> {
    match envmap_core::MaterialPreset::parse(s).and_then(|p| p.ior()) {
        Some(n) => Ok(n),
        None => in_range(s, 1.0, 4.0),
    }
}

pub fn parse_thickness(s: &str) -> Result<f32, String> {
    in_range(s, 0.0, 1000.0)
}

pub fn parse_dispersion(s: &str) -> Result<f32, String> {
    in_range(s, 0.0, 100.0)
}

pub fn parse_attenuation(s: &str) -> Result<(Vec3, f32), String> {
    let (c, d) =
        s.split_once('@').ok_or_else(|| format!("{s:?}: expected R,G,B@DIST, such as 0.9,0.5,0.2@1"))?;
    let c = parse_vec3(c)?;
    // Below 1e-6 a channel's absorption, -ln(c) / distance, is past what a ray's
    // weight resolves: black already.
    if !(c.min_element() >= 1e-6 && c.max_element() <= 1.0) {
        return Err(format!("{s:?}: each colour channel must be from 1e-6 to 1"));
    }
    let d = parse_f32(d)?;
    if !(d.is_finite() && d > 0.0 && d <= 1e6) {
        return Err(format!("{s:?}: the distance must be a number in (0, 1e6]"));
    }
    Ok((c, d))
}

pub fn parse_exposure(s: &str) -> Result<f32, String> {
    let r = envmap_core::Scene::EXPOSURE_RANGE;
    in_range(s, *r.start(), *r.end())
}

pub fn parse_tonemap(s: &str) -> Result<envmap_core::tonemap::ToneMapper, String> {
    envmap_core::tonemap::ToneMapper::parse(s).ok_or_else(|| {
        format!("{s:?} is not a tone mapper; use {}", envmap_core::tonemap::ToneMapper::names())
    })
}

pub fn parse_shininess(s: &str) -> Result<f32, String> {
    in_range(s, 1.0, 10000.0)
}

pub fn parse_pitch(s: &str) -> Result<f32, String> {
    in_range(s, -OrbitCamera::MAX_PITCH, OrbitCamera::MAX_PITCH)
}

pub fn parse_fov(s: &str) -> Result<f32, String> {
    in_range(s, 1.0, 179.0)
}

pub fn parse_distance(s: &str) -> Result<f32, String> {
    let v = parse_f32(s)?;
    // The camera's own range (OrbitCamera::validate), below 1e4.
    if (1e-4..=1e4).contains(&v) { Ok(v) } else { Err(format!("{v} is not a distance from 0.0001 to 10000")) }
}

pub fn parse_msaa(s: &str) -> Result<u32, String> {
    match s.trim() {
        "1" => Ok(1),
        "4" => Ok(4),
        _ => Err(format!("{s:?}: use 1 or 4")),
    }
}

pub fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 3 {
        return Err(format!("{s:?} is not three comma-separated numbers"));
    }
    let mut v = [0.0; 3];
    for (slot, p) in v.iter_mut().zip(parts) {
        *slot = parse_f32(p)?;
    }
    Ok(Vec3::from_array(v))
}

pub fn parse_box(s: &str) -> Result<(Vec3, Vec3), String> {
    let parts: Vec<&str> = s.split(',').collect();
    if parts.len() != 6 {
        return Err(format!("{s:?} is not six comma-separated numbers (MINX,MINY,MINZ,MAXX,MAXY,MAXZ)"));
    }
    let v: Vec<f32> = parts.iter().map(|p| parse_f32(p)).collect::<Result<_, _>>()?;
    let (min, max) = (Vec3::new(v[0], v[1], v[2]), Vec3::new(v[3], v[4], v[5]));
    if !min.cmplt(max).all() {
        return Err(format!("{s:?}: each minimum must be below its maximum"));
    }
    Ok((min, max))
}

pub fn parse_color(s: &str) -> Result<Vec3, String> {
    if let Some(hex) = s.strip_prefix('#') {
        let bad = || format!("{s:?} is not a #RRGGBB colour");
        // Six ASCII hex digits: checking the bytes first keeps the slicing below on
        // character boundaries whatever was typed ('#a€bc' is six bytes, not six digits).
        if hex.len() != 6 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(bad());
        }
        let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
        return Ok(envmap_core::color::srgb8_to_linear([byte(0)?, byte(2)?, byte(4)?]));
    }
    let c = parse_vec3(s)?;
    if c.min_element() < 0.0 || c.max_element() > 1.0 {
        return Err(format!("{s:?}: each component must be in [0, 1]"));
    }
    Ok(c)
}

pub fn parse_light_dir(s: &str) -> Result<Vec3, String> {
    let d = parse_vec3(s)?;
    DirectionalLight::new(d, Vec3::ONE).map(|l| l.direction).map_err(|e| e.to_string())
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let bad = || format!("{s:?} is not a size like 1280x720");
    let (w, h) = s.trim().split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    let max = envmap_core::cpu::MAX_IMAGE_SIDE;
    if w == 0 || h == 0 || w > max || h > max {
        return Err(format!("{w}x{h}: each side must be between 1 and {max}"));
    }
    Ok((w, h))
}

/// A comma-separated list of frame-plan steps (`sky-ring,cull`), or `all`.
pub fn parse_steps(s: &str) -> Result<envmap_render::Steps, String> {
    use envmap_render::{Step, Steps};
    if s.trim() == "all" {
        return Ok(Steps::all());
    }
    let names: Vec<&str> = Step::ALL.iter().map(|s| s.name()).collect();
    s.split(',').try_fold(Steps::NONE, |set, name| match Step::parse(name) {
        Some(step) => Ok(set.with(step)),
        None => Err(format!(
            "`{}` is not a step of the frame plan: one of {}, or all",
            name.trim(),
            names.join(", ")
        )),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parsers() {
        assert_eq!(parse_size("640x480"), Ok((640, 480)));
        assert!(parse_size("0x10").is_err());
        assert!(parse_size("640").is_err());
        assert!(parse_f32("NaN").is_err());
        assert_eq!(parse_vec3("1, 2,3"), Ok(Vec3::new(1.0, 2.0, 3.0)));
        assert!(parse_color("1.5,0,0").is_err());
        let white = parse_color("#ffffff").unwrap();
        assert!((white - Vec3::ONE).abs().max_element() < 1e-6);
        assert!(parse_light_dir("0,0,0").is_err());
        assert!(parse_f0("2").is_err());
        let steps = parse_steps("sky-ring, cull").unwrap();
        assert!(steps.contains(envmap_render::Step::SkyRing) && steps.contains(envmap_render::Step::Cull));
        assert!(!steps.contains(envmap_render::Step::Layers));
        assert_eq!(parse_steps("all"), Ok(envmap_render::Steps::all()));
        assert!(parse_steps("ring").unwrap_err().contains("sky-ring"));
    }
}
