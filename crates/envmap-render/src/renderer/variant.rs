//! What a pipeline is specialised for: the shaders' pipeline constants, the faces culled
//! and the depth test ([`Variant`]), and the variants a scene is one change away from
//! ([`neighbours`], what the warm-up makes).
//!
//! Which features are pipeline constants and which are branches on a uniform follows one
//! rule (docs/design.md): a feature fixed for a whole draw that adds texture lookups or a
//! block of arithmetic is a constant, since a software rasterizer runs fragments in SIMD
//! lanes under masks and pays for both sides of a branch (measured: the unused SH branch
//! alone cost lavapipe 14 ms of a 58 ms frame at 1280x720); a choice that varies within
//! one pipeline's draws (a glTF primitive's own material, the shape's exact inner hits)
//! or costs a few instructions is a uniform branch.

use super::plan::Cull;
use envmap_core::{Material, Scene, SceneObject, Shape};
use glam::Vec3;

/// What a pipeline is specialised for: the shaders' pipeline constants, and for objects
/// the faces culled.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Variant {
    /// `GLOSSY`: the prefiltered chain and split-sum Fresnel (object only).
    pub glossy: bool,
    /// `DIFFUSE_IBL` (object only).
    pub diffuse_ibl: bool,
    /// `TONEMAP`: [`envmap_core::tonemap::ToneMapper::index`].
    pub tonemap: u32,
    /// `TRANSMISSION` (object only).
    pub transmission: bool,
    /// `LOCAL_PROBE`: box-projected lookups.
    pub local: bool,
    /// `DYNAMIC`: depth-corrected lookups in a dynamic cube (object only).
    pub dynamic: bool,
    /// `EXACT`: reflected rays meet the scene's other objects first (object only).
    pub exact: bool,
    /// `PROBES`: reflections blend the scene's probes (object only).
    pub probes: bool,
    /// `PROBE_DEPTH`: some of them are searched by depth (object only): a constant, since
    /// the search's loop behind a uniform branch doubled lavapipe's one-probe frame even
    /// where no probe took it.
    pub probe_depth: bool,
    /// `CAPTURE`: drawn into a dynamic cube, linear radiance with one over the distance
    /// in alpha, neither exposed nor tone-mapped.
    pub capture: bool,
    /// `SKY_TAPS`: the sky's footprint taps (sky only; off with the frame plan's
    /// MagnifiedSky step).
    pub sky_taps: bool,
    /// The faces left out (object only).
    pub cull: Cull,
    /// Depth-tested, in a pass with a depth buffer. An object drawn alone with its hidden
    /// faces culled covers each pixel once, and the sky lies under it anyway: without the
    /// test the default frame took 0.7 ms less at 1x and 2.5 ms less at 4x (layered) on
    /// lavapipe, and without the depth buffer (whose clear costs even when nothing
    /// tests it) about 2 ms less at 4x in one pass (at 1x, within the noise). The sky's
    /// pipeline for a pass without one has no depth state.
    pub depth_test: bool,
}

impl Variant {
    /// The sky of `scene`.
    pub fn sky(scene: &Scene) -> Variant {
        Variant {
            glossy: false,
            diffuse_ibl: false,
            tonemap: scene.tonemap.index(),
            transmission: false,
            local: scene.probe.local,
            dynamic: false,
            exact: false,
            probes: false,
            probe_depth: false,
            capture: false,
            sky_taps: true,
            cull: Cull::Nothing,
            depth_test: true,
        }
    }

    /// The main object of `scene`; `model_transmissive`: the model on show has a
    /// primitive with its own transmission.
    pub fn object(scene: &Scene, model_transmissive: bool) -> Variant {
        let model_clear = model_transmissive
            && scene.material.env_mapping
            && scene.object.is_some_and(|o| o.shape == Shape::Model);
        Variant {
            glossy: scene.glossy(),
            diffuse_ibl: scene.diffuse_from_sh(),
            transmission: scene.transmissive() || model_clear,
            // A dynamic cube is read depth-corrected; what it does not hold, through the
            // probe.
            dynamic: scene.dynamic_on(),
            exact: scene.exact_reflections() && scene.material.env_mapping,
            probes: !scene.probes.is_empty() && scene.material.env_mapping,
            probe_depth: searched_by_depth(scene) && scene.material.env_mapping,
            ..Variant::sky(scene)
        }
    }

    /// One of the other objects, made of `m`.
    pub fn prop(scene: &Scene, m: &Material) -> Variant {
        Variant {
            glossy: m.env_mapping && m.roughness > 0.0,
            diffuse_ibl: scene.diffuse_ibl,
            transmission: m.env_mapping && m.transmission.is_on(),
            exact: scene.exact_reflections() && m.env_mapping,
            probes: !scene.probes.is_empty() && m.env_mapping,
            probe_depth: searched_by_depth(scene) && m.env_mapping,
            ..Variant::sky(scene)
        }
    }

    /// The same, drawn into a dynamic capture.
    pub fn captured(self) -> Variant {
        Variant { capture: true, ..self }
    }

    /// The same, leaving out what `object` hides from `eye` (near plane at `near`) when
    /// `cull`.
    pub fn culled(self, cull: bool, object: &SceneObject, eye: Vec3, near: f32) -> Variant {
        Variant { cull: if cull { Cull::seen_from(object, eye, near) } else { Cull::Nothing }, ..self }
    }

    /// The pipeline constants, for a target that needs the shader's sRGB encoding or not.
    pub fn constants(self, object: bool, encode_srgb: bool) -> Vec<(&'static str, f64)> {
        use envmap_core::probe;
        let flag = |b: bool| b as u32 as f64;
        let mut c = vec![
            ("TONEMAP", self.tonemap as f64),
            ("LOCAL_PROBE", flag(self.local)),
            ("ENCODE_SRGB", flag(encode_srgb)),
            ("CAPTURE", flag(self.capture)),
        ];
        if !object {
            c.push(("SKY_TAPS", flag(self.sky_taps)));
        }
        if object {
            c.push(("GLOSSY", flag(self.glossy)));
            c.push(("DIFFUSE_IBL", flag(self.diffuse_ibl)));
            c.push(("TRANSMISSION", flag(self.transmission)));
            c.push(("DYNAMIC", flag(self.dynamic)));
            c.push(("EXACT", flag(self.exact)));
            c.push(("PROBES", flag(self.probes)));
            c.push(("PROBE_DEPTH", flag(self.probe_depth)));
            c.push(("LEVEL_POWER", envmap_core::ibl::LEVEL_POWER as f64));
            c.push(("EXACT_DEPTH", envmap_core::interreflect::DEPTH as f64));
            c.push(("DEPTH_SEARCH_STEPS", probe::DEPTH_SEARCH_STEPS as f64));
            c.push(("DEPTH_REFINE_STEPS", probe::DEPTH_REFINE_STEPS as f64));
            c.push(("DEPTH_SEARCH_NEAR", probe::DEPTH_SEARCH_NEAR as f64));
            c.push(("DEPTH_SEARCH_FAR", probe::DEPTH_SEARCH_FAR as f64));
            c.push(("DEPTH_EDGE", probe::DEPTH_EDGE as f64));
            c.push(("REFRACT_BOUNCES", envmap_core::refract::BOUNCES as f64));
            c.push(("REFRACT_MAX_BOUNCES", envmap_core::refract::MAX_BOUNCES as f64));
            c.push(("REFRACT_RESIDUAL", envmap_core::refract::RESIDUAL as f64));
        }
        c
    }
}

/// Whether any of `scene`'s probes is searched by depth ([`envmap_core::Parallax::Depth`]).
fn searched_by_depth(scene: &Scene) -> bool {
    scene.probes.iter().any(|p| p.parallax == envmap_core::Parallax::Depth)
}

/// The variants one change away from `scene`'s (its own among them): sky and object
/// under every tone mapper and with the local probe turned the other way, and the object
/// with glossy, diffuse IBL and transmission each turned the other way; with
/// `model_front_only` (the model has single-sided primitives), each object variant with
/// back faces culled too. `cull` and `no_depth`: whether the frame plan culls and leaves
/// the depth test out.
pub fn neighbours(
    scene: &Scene,
    model_transmissive: bool,
    model_front_only: bool,
    (cull, no_depth): (bool, bool),
) -> (Vec<Variant>, Vec<Variant>) {
    let tonemaps = |v: Variant| {
        envmap_core::tonemap::ToneMapper::ALL.into_iter().map(move |t| Variant { tonemap: t.index(), ..v })
    };
    // A built-in shape is most often seen from outside; from inside is a camera move away.
    let outside = match scene.object.map(|o| o.shape) {
        Some(Shape::Model) | None => Cull::Nothing,
        Some(_) if cull => Cull::Back,
        Some(_) => Cull::Nothing,
    };
    let alone = scene.props.is_empty();
    let object = Variant {
        cull: outside,
        depth_test: !(no_depth && alone && outside != Cull::Nothing),
        ..Variant::object(scene, model_transmissive)
    };
    let mut objects: Vec<Variant> = tonemaps(object).collect();
    if outside == Cull::Back {
        objects.push(Variant { cull: Cull::Front, ..object });
    }
    objects.push(Variant { glossy: !object.glossy, ..object });
    objects.push(Variant { diffuse_ibl: !object.diffuse_ibl, ..object });
    objects.push(Variant { transmission: !object.transmission, ..object });
    objects.push(Variant { local: !object.local, ..object });
    if !scene.props.is_empty() {
        // With other objects, dynamic reflections are a toggle away too, either method.
        objects.push(Variant { dynamic: !object.dynamic, ..object });
        objects.push(Variant { exact: !object.exact, dynamic: false, ..object });
    }
    if model_front_only && scene.object.is_some_and(|o| o.shape == Shape::Model) {
        let front_only: Vec<Variant> = objects.iter().map(|&v| Variant { cull: Cull::Back, ..v }).collect();
        objects.extend(front_only);
    }
    // The sky in the object's pass has a depth buffer when something there is tested.
    let depth = !alone || (scene.object.is_some() && object.depth_test);
    let sky = Variant { depth_test: depth, ..Variant::sky(scene) };
    let mut skies: Vec<Variant> = tonemaps(sky).collect();
    skies.push(Variant { local: !sky.local, ..sky });
    // A resize or a zoom turns the MagnifiedSky step on or off.
    skies.push(Variant { sky_taps: !sky.sky_taps, ..sky });
    (skies, objects)
}
