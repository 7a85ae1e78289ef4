//! The frame plan: how one frame is drawn, decided from the scene, the camera, the size
//! and what the renderer can do, before anything touches the GPU.
//!
//! The plain way to draw a frame is [`FramePlan::reference`]: one pass at the configured
//! sample count, the sky first, then every object depth-tested with all its faces. Each
//! way the renderer departs from it is a named, optional [`Step`], taken only where it
//! gives the same picture, and recorded in the plan ([`FramePlan::ran`]), so that a test
//! can say which ran and compare the frame against the reference. Every step was
//! measured on a software rasterizer (lavapipe, SwiftShader), where each sample and each
//! lookup costs; docs/design.md gives each one's measured gain.
//!
//! [`plan`] is a pure function: a test builds a plan for any view without a device.

use super::screen::{self, Cover};
use envmap_core::{OrbitCamera, Scene, SceneObject, Shape};
use glam::{Mat4, Vec3};

/// A way of drawing a frame that departs from the [reference](FramePlan::reference) and
/// gives the same picture (up to rounding, each step's test says how far).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Step {
    /// With multisampling, a frame with no object on screen is drawn at one sample: the
    /// sky's fragment runs once a pixel either way.
    SkyAlone,
    /// With multisampling, a small object is drawn in a multisampled layer of its own and
    /// laid over a sky drawn at one sample ([`FrameKind::Layered`]).
    Layers,
    /// A built-in shape's hidden faces are culled ([`Cull`]), the scene's other objects'
    /// too.
    Cull,
    /// An object drawn alone with its hidden faces culled covers each pixel once: no depth
    /// test, and no depth buffer.
    NoDepth,
    /// The sky leaves out a polygon inside a large sphere's silhouette ([`screen::sky_ring`]).
    SkyRing,
    /// The built-in sphere alone, seen from outside, is drawn as its silhouette
    /// ([`screen::sphere_hull`]) instead of its mesh's small front triangles.
    SphereHull,
    /// Drawn into a caller's pass, a sphere's layer is laid over the sky within its
    /// silhouette grown by a sample's reach ([`screen::grown_hull`]), not its whole
    /// rectangle.
    GrownHull,
    /// With [`Step::DeviceLod`], where every sky pixel's footprint is magnified
    /// (`envmap_core::footprint::sky_takes_one_tap`), the sky is drawn without the
    /// footprint's measure and taps: one tap is all they would take, and the device's own
    /// biased lookup is that tap.
    MagnifiedSky,
    /// On a software rasterizer, a lookup of one tap is the device's own, its level from
    /// its own measure of the footprint with the bias, and an object's round footprint
    /// takes one tap, not 2 × 2: lavapipe pays a lookup of per-pixel gradients several
    /// times over, and every lane's taps in all of a group's lanes.
    DeviceLod,
}

impl Step {
    /// Every step, in the order the module docs give them.
    pub const ALL: [Step; 9] = [
        Step::SkyAlone,
        Step::Layers,
        Step::Cull,
        Step::NoDepth,
        Step::SkyRing,
        Step::SphereHull,
        Step::GrownHull,
        Step::MagnifiedSky,
        Step::DeviceLod,
    ];

    fn bit(self) -> u16 {
        1 << self as u8
    }

    /// The step's name on the command line (`envmap bench --without`).
    pub fn name(self) -> &'static str {
        match self {
            Step::SkyAlone => "sky-alone",
            Step::Layers => "layers",
            Step::Cull => "cull",
            Step::NoDepth => "no-depth",
            Step::SkyRing => "sky-ring",
            Step::SphereHull => "sphere-hull",
            Step::GrownHull => "grown-hull",
            Step::MagnifiedSky => "magnified-sky",
            Step::DeviceLod => "device-lod",
        }
    }

    /// The step [`Step::name`] names.
    pub fn parse(name: &str) -> Option<Step> {
        Step::ALL.into_iter().find(|s| s.name() == name.trim())
    }
}

/// A set of [`Step`]s.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub struct Steps(u16);

impl Steps {
    /// No step: every frame drawn by the reference plan.
    pub const NONE: Steps = Steps(0);

    /// Every step.
    pub fn all() -> Steps {
        Step::ALL.into_iter().fold(Steps::NONE, Steps::with)
    }

    /// These steps and `step`.
    pub fn with(self, step: Step) -> Steps {
        Steps(self.0 | step.bit())
    }

    /// These steps but `step`.
    pub fn without(self, step: Step) -> Steps {
        Steps(self.0 & !step.bit())
    }

    /// These steps, with `step` on or off.
    pub fn set(self, step: Step, on: bool) -> Steps {
        if on { self.with(step) } else { self.without(step) }
    }

    /// Whether `step` is in the set.
    pub fn contains(self, step: Step) -> bool {
        self.0 & step.bit() != 0
    }
}

/// How a frame is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// One pass at the configured sample count: the sky, then the objects over it.
    Single,
    /// Multisampling configured, but nothing to antialias: one pass at one sample
    /// ([`Step::SkyAlone`]).
    SkyOnly,
    /// The object's rectangle multisampled and laid over a sky drawn at one sample
    /// ([`Step::Layers`]).
    Layered {
        /// The rectangle in pixels: left, top, width, height.
        rect: [u32; 4],
    },
}

/// The faces an object's pipeline leaves out.
///
/// A closed convex built-in shape seen from outside shows only its front faces, and from
/// inside only its back faces (which the shader flips), so the rasterizer may skip the
/// others. With none culled, a sphere's hidden half went through the depth test sample
/// by sample: on lavapipe at 4x the default layered frame's object pass took 27.4 ms
/// with it and 15.8 ms without (the picture the same but for 1 pixel in 921 600).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Cull {
    /// Every face is drawn: models (their insides may show; their primitives that are not
    /// double-sided are drawn with `Back` instead), and an eye near a built-in shape's
    /// surface, where the near plane may cut it open and show its other side.
    Nothing,
    /// The eye is outside (or the model's material single-sided): back faces are hidden.
    Back,
    /// The eye is inside (for the plane: below it): front faces are hidden.
    Front,
}

impl Cull {
    /// What `object` may leave out, seen from `eye` through a near plane at `near`.
    pub fn seen_from(object: &SceneObject, eye: Vec3, near: f32) -> Cull {
        let t = &object.transform;
        let p = t.matrix().inverse().transform_point3(eye);
        // Signed distance outside the shape in its own unit space (the plane: above it,
        // where its front faces look).
        let outside = match object.shape {
            Shape::Sphere => p.length() - 1.0,
            Shape::Cube => p.abs().max_element() - 1.0,
            Shape::Plane => p.y,
            Shape::Model => return Cull::Nothing,
        };
        // The sphere's mesh lies inside the unit sphere by up to 0.25 % of its radius
        // (64 x 32 quads): an eye between the two could see either side. And where the
        // near plane cuts the surface, the faces behind the cut show (the CPU reference's
        // rays meet them too): the surface must lie beyond the near plane everywhere in
        // the frustum, which holds when it is 4 near distances away (a corner ray at up
        // to 75° from the view axis). `outside` times the smallest scale is at most the
        // distance in world units.
        const MARGIN: f32 = 0.01;
        let clear_of_near_plane = outside.abs() * t.scale.min_element() > 4.0 * near;
        if outside.abs() <= MARGIN || !clear_of_near_plane {
            Cull::Nothing
        } else if outside > 0.0 {
            Cull::Back
        } else {
            Cull::Front
        }
    }

    /// The wgpu face left out.
    pub fn mode(self) -> Option<wgpu::Face> {
        match self {
            Cull::Nothing => None,
            Cull::Back => Some(wgpu::Face::Back),
            Cull::Front => Some(wgpu::Face::Front),
        }
    }
}

/// Where a layered frame's samples are averaged, and so what its layer covers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Resolve {
    /// By the object's pass. The layer is the object's rectangle alone, drawn through
    /// the frame's projection moved onto it ([`screen::onto_rect`]); a resolve of the
    /// whole frame would cost what the layer saves. That projection rounds vertices
    /// otherwise than the frame's, so samples lying on an edge may fall to its other side.
    Pass,
    /// In the composite's shader, from the samples as the texture reads them (the
    /// target's own format, sRGB decoded). The layer is the frame's size and drawn with
    /// the frame's own projection, scissored to the object's rectangle, so it holds
    /// exactly the samples one multisampled pass draws there.
    Shader,
    /// The same, from samples the object's shader sRGB-encoded into a plain target.
    ShaderDecoding,
}

impl Resolve {
    /// Whether the layer is the frame's size, drawn with the frame's projection.
    pub fn frame_sized(self) -> bool {
        self != Resolve::Pass
    }
}

/// What the renderer can do, as far as a plan cares.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Caps {
    /// The configured sample count (1: no multisampling).
    pub samples: u32,
    /// Where a layered frame's samples are averaged (with multisampling only).
    pub resolve: Option<Resolve>,
    /// Frames may be drawn into a caller's pass ([`super::Renderer::draw_into_format`]).
    pub direct: bool,
    /// The adapter is a software rasterizer ([`Step::DeviceLod`]).
    pub software: bool,
}

/// The loaded model, as far as a plan cares.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ModelInfo {
    /// Its bounds in its own space.
    pub bounds: Option<(Vec3, Vec3)>,
}

/// What a plan is made from.
#[derive(Clone, Copy)]
pub struct PlanInput<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// The camera.
    pub camera: &'a OrbitCamera,
    /// The picture's size in pixels.
    pub size: (u32, u32),
    /// The face size of the cube map the sky reads.
    pub env_size: u32,
    /// The model on show.
    pub model: ModelInfo,
    /// The built-in sphere's mesh vertices, for its silhouette (empty: not uploaded).
    pub sphere: &'a [Vec3],
}

/// The main object's part of a plan.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ObjectPlan {
    /// Its shape.
    pub shape: Shape,
    /// The faces its pipeline leaves out.
    pub cull: Cull,
    /// It is depth-tested.
    pub depth_test: bool,
    /// The built-in sphere drawn as its silhouette ([`Step::SphereHull`]).
    pub hull: bool,
}

/// A layered frame's layer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LayerPlan {
    /// The object's rectangle: left, top, width, height.
    pub rect: [u32; 4],
    /// The layer's size: the frame's, or the rectangle's where the pass resolves it.
    pub size: (u32, u32),
    /// Where its samples are averaged.
    pub resolve: Resolve,
    /// Drawn into a caller's pass, it is laid over the sky within the sphere's grown
    /// silhouette ([`Step::GrownHull`]).
    pub grown_hull: bool,
}

/// How one frame is drawn: what [`super::Picture::plan`] reports of the last one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FramePlan {
    /// The frame's kind.
    pub kind: FrameKind,
    /// Samples a pixel of the pass the objects are drawn in.
    pub samples: u32,
    /// The sky is drawn (the scene's skybox is on).
    pub sky: bool,
    /// Samples a pixel of the pass the sky is drawn in.
    pub sky_samples: u32,
    /// The sky leaves out the inside of the sphere ([`Step::SkyRing`]).
    pub ring: bool,
    /// The sky is drawn without the footprint's taps ([`Step::MagnifiedSky`]).
    pub plain_sky: bool,
    /// A lookup of one tap is the device's own ([`Step::DeviceLod`]).
    pub device_lod: bool,
    /// The main object, where it is drawn.
    pub object: Option<ObjectPlan>,
    /// The scene has other objects, and their hidden faces are culled ([`Step::Cull`]).
    pub cull_props: bool,
    /// The objects' pass has a depth buffer.
    pub depth: bool,
    /// A layered frame's layer.
    pub layer: Option<LayerPlan>,
}

impl FramePlan {
    /// The plain frame: one pass at `samples` with nothing left out, every object
    /// depth-tested with all its faces. Every step is tested against it.
    pub fn reference(scene: &Scene, samples: u32) -> FramePlan {
        FramePlan {
            kind: FrameKind::Single,
            samples,
            sky: scene.skybox,
            sky_samples: samples,
            ring: false,
            plain_sky: false,
            device_lod: false,
            object: scene.object.map(|o| ObjectPlan {
                shape: o.shape,
                cull: Cull::Nothing,
                depth_test: true,
                hull: false,
            }),
            cull_props: false,
            depth: true,
            layer: None,
        }
    }

    /// Whether this frame took `step`.
    pub fn ran(&self, step: Step) -> bool {
        match step {
            Step::SkyAlone => self.kind == FrameKind::SkyOnly,
            Step::Layers => matches!(self.kind, FrameKind::Layered { .. }),
            Step::Cull => self.cull_props || self.object.is_some_and(|o| o.cull != Cull::Nothing),
            Step::NoDepth => self.object.is_some_and(|o| !o.depth_test) && !self.depth,
            Step::SkyRing => self.ring,
            Step::SphereHull => self.object.is_some_and(|o| o.hull),
            Step::GrownHull => self.layer.is_some_and(|l| l.grown_hull),
            Step::MagnifiedSky => self.plain_sky,
            Step::DeviceLod => self.device_lod,
        }
    }

    /// The steps this frame took.
    pub fn steps(&self) -> Steps {
        Step::ALL.into_iter().filter(|s| self.ran(*s)).fold(Steps::NONE, Steps::with)
    }
}

/// The screen-space geometry a plan's steps draw with, in NDC or as mesh indices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Geometry {
    /// The sky's triangles around the sphere ([`Step::SkyRing`]).
    pub ring: Vec<[f32; 2]>,
    /// The sphere's silhouette, as indices into its mesh's vertices ([`Step::SphereHull`]).
    pub hull: Vec<u32>,
    /// Its silhouette grown by a sample's reach ([`Step::GrownHull`]).
    pub grown_hull: Vec<[f32; 2]>,
    /// With a layer of the rectangle alone: the clip-space map onto it.
    pub onto_layer: Option<Mat4>,
}

/// A layered frame pays off while the object's rectangle stays below this share of the
/// picture (a full-frame layer costs the single pass plus the composite).
const LAYER_MAX_SHARE: f32 = 0.6;

/// The plan of the frame `input` describes, taking the `steps` allowed where they give
/// the same picture, and the geometry those steps draw with.
pub fn plan(input: &PlanInput<'_>, caps: &Caps, steps: Steps) -> (FramePlan, Geometry) {
    let PlanInput { scene, camera, size, .. } = *input;
    let mut plan = FramePlan::reference(scene, caps.samples);
    plan.device_lod = steps.contains(Step::DeviceLod) && caps.software;
    // Without the device's own lookup a single tap is the exact-level one, which needs
    // the footprint's measure anyway: the one-tap sky saves nothing there.
    plan.plain_sky = steps.contains(Step::MagnifiedSky)
        && plan.device_lod
        && scene.skybox
        && envmap_core::footprint::sky_takes_one_tap(scene, camera, size, input.env_size);
    let mut geometry = Geometry::default();
    let multisampled = caps.samples > 1;
    let alone = scene.props.is_empty();
    plan.cull_props = steps.contains(Step::Cull) && !alone;
    let sky_alone = multisampled && steps.contains(Step::SkyAlone);
    let Some(o) = scene.object else {
        // Nothing to antialias only where no other object is drawn either.
        if sky_alone && alone {
            at_one_sample(&mut plan, FrameKind::SkyOnly);
        }
        plan.depth = !alone || !steps.contains(Step::NoDepth);
        return (plan, geometry);
    };
    let aspect = size.0 as f32 / size.1 as f32;
    let view_proj = camera.view_proj(aspect);
    // Where the object lies on screen, for a layer of its own (one object a layer).
    let layers = multisampled && steps.contains(Step::Layers) && alone && caps.resolve.is_some();
    let cover = if layers { cover(input, &o, view_proj) } else { Cover::Unbounded };
    match cover {
        Cover::Offscreen => {
            plan.object = None;
            if sky_alone {
                at_one_sample(&mut plan, FrameKind::SkyOnly);
            }
        }
        Cover::Unbounded => {}
        Cover::Rect(r) => {
            let resolve = caps.resolve.unwrap_or(Resolve::Pass);
            let rect = if resolve.frame_sized() {
                [r[0], r[1], r[2] - r[0], r[3] - r[1]]
            } else {
                screen::layer_rect(r, size)
            };
            let share = (rect[2] * rect[3]) as f32 / (size.0 * size.1) as f32;
            if share <= LAYER_MAX_SHARE && rect[2] * rect[3] > 0 {
                at_one_sample(&mut plan, FrameKind::Layered { rect });
                plan.samples = caps.samples;
                let layer_size = if resolve.frame_sized() { size } else { (rect[2], rect[3]) };
                plan.layer = Some(LayerPlan { rect, size: layer_size, resolve, grown_hull: false });
                if !resolve.frame_sized() {
                    geometry.onto_layer = Some(screen::onto_rect(rect, size));
                }
            }
        }
    }
    // What the object hides from the eye, as a fact of the geometry; culled only with the
    // step.
    let side = Cull::seen_from(&o, camera.eye(), camera.near);
    let cull = if steps.contains(Step::Cull) { side } else { Cull::Nothing };
    let depth_test = !(steps.contains(Step::NoDepth) && alone && cull != Cull::Nothing);
    // Other objects are depth-tested; the main one alone, only when it is not culled.
    plan.depth = !alone || !steps.contains(Step::NoDepth) || (plan.object.is_some() && depth_test);
    let Some(object) = plan.object.as_mut() else { return (plan, geometry) };
    object.cull = cull;
    object.depth_test = depth_test;
    let t = &o.transform;
    // The sky leaves out what the sphere on show covers: a sphere inside its mesh (which
    // lies within 0.25 % of the unit sphere), seen from outside, clear of the near plane
    // (Cull::Back says so) and nearer than the far plane.
    let (forward, _) = camera.basis();
    let reach = (t.translation - camera.eye()).dot(forward) + t.scale.max_element();
    let sphere_outside = o.shape == Shape::Sphere && side == Cull::Back;
    if steps.contains(Step::SkyRing) && sphere_outside && scene.skybox && reach < camera.far {
        let inner = 0.99 * t.scale.min_element();
        // Only where the 1 % left between the hole and the mesh is wider than a pixel's
        // samples reach (0.7 px): a sphere at least 80 px in radius. Nearer the rim a
        // pixel inside the hole could be partly uncovered, and show the background
        // through it.
        let ring = screen::sky_ring(view_proj, camera.eye(), t.translation, inner)
            .filter(|v| screen::hole_span_px(v, size) >= 160.0);
        if let Some(v) = ring {
            geometry.ring = v;
            plan.ring = true;
        }
    }
    // Seen from outside with nothing depth-tested, the sphere's mesh is drawn as its
    // silhouette: the same pixels and samples, shaded on the sphere either way.
    let hull = (steps.contains(Step::SphereHull) && sphere_outside && !plan.depth)
        .then(|| screen::sphere_hull(view_proj * t.matrix(), input.sphere))
        .flatten();
    if let Some((indices, corners)) = hull {
        geometry.hull = indices;
        object.hull = true;
        // Only a caller's pass lays the layer over it (draw_into).
        if let Some(layer) = plan.layer.as_mut().filter(|_| caps.direct && steps.contains(Step::GrownHull)) {
            geometry.grown_hull = screen::grown_hull(&corners, size, screen::OVER_MARGIN_PX);
            layer.grown_hull = true;
        }
    }
    (plan, geometry)
}

/// The sky drawn at one sample, for a frame of `kind`.
fn at_one_sample(plan: &mut FramePlan, kind: FrameKind) {
    plan.kind = kind;
    plan.sky_samples = 1;
    plan.samples = 1;
}

/// The pixels the main object `o` can cover.
fn cover(input: &PlanInput<'_>, o: &SceneObject, view_proj: Mat4) -> Cover {
    let local_to_world = o.transform.matrix();
    if o.shape == Shape::Sphere {
        // The sphere's own silhouette is much tighter than its box's (a layer of about
        // half the pixels for the default view).
        let aspect = input.size.0 as f32 / input.size.1 as f32;
        let centre = local_to_world.transform_point3(Vec3::ZERO);
        let m = glam::Mat3::from_mat4(local_to_world);
        let radius = m.x_axis.length().max(m.y_axis.length()).max(m.z_axis.length());
        return screen::sphere_cover(
            input.camera.view(),
            input.camera.projection(aspect),
            centre,
            radius,
            input.size,
        );
    }
    // Built-in shapes lie in [-1, 1]³ of their own space.
    let bounds = match o.shape.builtin() {
        Some(_) => Some((Vec3::NEG_ONE, Vec3::ONE)),
        None => input.model.bounds,
    };
    bounds.map_or(Cover::Unbounded, |b| screen::screen_cover(view_proj * local_to_world, b, input.size))
}

#[cfg(test)]
#[path = "plan_tests.rs"]
mod tests;
