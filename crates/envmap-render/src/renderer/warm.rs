//! The warm-up: pipelines one change away from the scene on show, made and drawn once
//! into a tiny target ahead of time, so that the first toggle costs no more than any
//! other frame. Making a pipeline is not enough: lavapipe, like other drivers, compiles
//! part of a shader for the draw state at the first draw, so each is drawn with the
//! target format, sample count and depth state of the real frames.

use super::layer::Compositor;
use super::picture::Picture;
use super::pipelines::{Key, PipelineCache, Program, Target};
use super::plan::Resolve;
use super::resources::Resources;
use super::targets::{begin, begin_plain, one_sample_texture};
use super::variant::{Variant, neighbours};
use crate::RenderError;
use envmap_core::Scene;

/// The warm-up's target size: one pass, never layered, at 16 px.
pub const SIZE: (u32, u32) = (16, 16);
/// What its passes are called (in GPU tools and the browser bench's passes).
const WARM_UP: &str = "envmap: warm-up";

/// One pipeline (or, for a caller's pass, the pair) to make and draw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Job {
    /// The sky, in the objects' pass or at one sample.
    Sky(Key),
    /// An object, in the frame's pass or into a layer.
    Object(Key),
    /// The sky in a caller's pass, and for layered frames the layer over it.
    Direct {
        /// The sky's pipeline.
        sky: Key,
        /// The layer over it.
        over: Option<Key>,
    },
}

impl Job {
    /// Whether a pipeline of the job has not been made yet.
    pub fn is_new(&self, pipelines: &PipelineCache) -> bool {
        let new = |k: Key| pipelines.find(k).is_none();
        match *self {
            Job::Sky(k) | Job::Object(k) => new(k),
            Job::Direct { sky, over } => new(sky) || over.is_some_and(new),
        }
    }
}

/// What the renderer is set up to draw, as far as the warm-up cares.
#[derive(Clone, Copy, Debug)]
pub struct Setup {
    /// Multisampled, so frames may be layered.
    pub layered: bool,
    /// Layers have pipelines of their own (a format other than the target's).
    pub own_layer: bool,
    /// Where layers are resolved.
    pub resolve: Option<Resolve>,
    /// The format of callers' passes, where frames are drawn into them.
    pub direct: Option<wgpu::TextureFormat>,
    /// The model on show: it has its own transmission; it has single-sided primitives.
    pub model: (bool, bool),
    /// The frame plan culls, and leaves the depth test out.
    pub steps: (bool, bool),
}

/// Every job one change away from `scene`, new or not.
pub fn jobs(scene: &Scene, setup: Setup) -> Vec<Job> {
    let (skies, objects) = neighbours(scene, setup.model.0, setup.model.1, setup.steps);
    let key = |program, variant, target| Key { program, variant, target };
    let one_sample = |v: Variant| Variant { depth_test: true, ..v };
    let mut jobs: Vec<Job> = skies.iter().map(|&v| Job::Sky(key(Program::Sky, v, Target::Pass))).collect();
    if setup.layered {
        jobs.extend(skies.iter().map(|&v| Job::Sky(key(Program::Sky, one_sample(v), Target::OneSample))));
    }
    jobs.extend(objects.iter().map(|&v| Job::Object(key(Program::Object, v, Target::Pass))));
    // A layer holds the main object alone.
    if setup.layered && setup.own_layer {
        jobs.extend(objects.iter().map(|&v| Job::Object(key(Program::Object, v, Target::Layer))));
    }
    if let Some(format) = setup.direct {
        let target = Target::Direct(format);
        let over = setup
            .resolve
            .filter(|_| setup.layered)
            .map(|r| Program::Over { samples: r.frame_sized(), decode: r == Resolve::ShaderDecoding });
        for &v in &skies {
            let v = one_sample(v);
            jobs.push(Job::Direct {
                sky: key(Program::Sky, v, target),
                over: over.map(|p| key(p, v, target)),
            });
        }
    }
    jobs
}

/// A frame that needs nothing not yet prepared (no chain, no SH), with the sphere on
/// screen, so that the object's pass exists: what the warm-up prepares its picture with.
pub fn base_scene(scene: &Scene) -> Scene {
    let mut base = scene.clone();
    base.props.clear();
    base.dynamic.on = false;
    base.material.roughness = 0.0;
    base.diffuse_ibl = false;
    base.skybox = true;
    if base.object.is_none() {
        base.object = Scene::default().object;
    }
    base
}

/// What the warm-up draws with.
pub struct Context<'a> {
    /// The meshes and the sky's triangle.
    pub resources: &'a Resources,
    /// Where the job's pipelines are made.
    pub pipelines: &'a mut PipelineCache,
    /// Layers, where frames can be layered.
    pub compositor: Option<&'a Compositor>,
    /// The frame's target format.
    pub format: wgpu::TextureFormat,
}

/// Make `job`'s pipelines and draw them once into `encoder`, with `picture` prepared for
/// [`base_scene`] at [`SIZE`].
pub fn draw(
    job: Job,
    picture: &mut Picture,
    (device, queue): (&wgpu::Device, &wgpu::Queue),
    encoder: &mut wgpu::CommandEncoder,
    ctx: Context<'_>,
) -> Result<(), RenderError> {
    let Context { resources, pipelines, compositor, format } = ctx;
    let usage = wgpu::TextureUsages::RENDER_ATTACHMENT;
    let target =
        one_sample_texture(device, "pipeline warm-up", SIZE, format, usage).create_view(&Default::default());
    let (Some((_, sky_group, object_group)), Some(targets)) = (&picture.bind_groups, &picture.targets) else {
        return Err(RenderError::NotPrepared);
    };
    match job {
        Job::Sky(key) => {
            let id = pipelines.id(device, key);
            let mut pass = if key.target == Target::Pass {
                begin(WARM_UP, encoder, targets, key.variant.depth_test, &target, picture.clear, None)
            } else {
                begin_plain(encoder, &target, picture.clear, None)
            };
            super::sky::draw(&mut pass, resources, pipelines.get(id), sky_group, None);
        }
        Job::Object(key) => {
            let id = pipelines.id(device, key);
            // Every draw with this one variant.
            picture.pipelines.object = Some(id);
            picture.pipelines.front_only = None;
            let object_group = object_group.clone();
            if key.target == Target::Layer {
                let compositor = compositor.ok_or(RenderError::NotPrepared)?;
                let layer = compositor.layer(device, SIZE);
                let rect = [0, 0, SIZE.0, SIZE.1];
                let mut pass = compositor.begin(encoder, &layer, (key.variant.depth_test, rect), None);
                super::object::draw(&mut pass, picture, resources, pipelines, &object_group);
            } else {
                let targets = picture.targets.as_ref().ok_or(RenderError::NotPrepared)?;
                let depth = key.variant.depth_test;
                let mut pass = begin(WARM_UP, encoder, targets, depth, &target, picture.clear, None);
                super::object::draw(&mut pass, picture, resources, pipelines, &object_group);
            }
        }
        Job::Direct { sky, over } => {
            let Target::Direct(direct) = sky.target else { return Err(RenderError::NotPrepared) };
            let (sky, over) = (pipelines.id(device, sky), over.map(|k| pipelines.id(device, k)));
            let target = one_sample_texture(device, "pipeline warm-up", SIZE, direct, usage)
                .create_view(&Default::default());
            let layer = match (over, compositor) {
                (Some(_), Some(c)) => Some((c, c.layer(device, SIZE))),
                _ => None,
            };
            let mut pass = begin_plain(encoder, &target, picture.clear, None);
            super::sky::draw(&mut pass, resources, pipelines.get(sky), sky_group, None);
            if let (Some(over), Some((compositor, layer))) = (over, &layer) {
                let plan = super::plan::LayerPlan {
                    rect: [0, 0, SIZE.0, SIZE.1],
                    size: SIZE,
                    resolve: compositor.resolve,
                    grown_hull: false,
                };
                compositor.map(queue, layer, &plan, SIZE);
                pass.set_pipeline(pipelines.get(over));
                pass.set_bind_group(1, layer.group(), &[]);
                resources.draw_fullscreen(&mut pass);
            }
        }
    }
    Ok(())
}
