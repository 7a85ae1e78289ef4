//! Reflection probes on the GPU: each probe's cube map and prefiltered chain, and the
//! bind group (group 2 of every object pipeline) that `shaders/probes.wgsl` reads them
//! through, with the probes in the rule's order ([`envmap_core::probes`]).
//!
//! A scene without probes binds an empty set (a 1-texel cube in every slot) and its
//! pipelines are built with `PROBES` off, so it pays nothing for them.

use super::Renderer;
use crate::RenderError;
use crate::environment::{GpuEnvironment, cube_texture};
use crate::passes::{texture_entry, uniform_entry};
use crate::uniforms::ProbeSetUniforms;
use envmap_core::Scene;
use envmap_core::ibl::PreparedEnvironment;
use envmap_core::probes::{MAX_PROBES, ProbeSet};

/// Group 2's layout: the probe set, then each probe's cube and chain.
pub fn layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let mut entries = vec![uniform_entry(0, wgpu::ShaderStages::FRAGMENT, false, None)];
    for b in 1..=(2 * MAX_PROBES as u32) {
        entries.push(texture_entry(b, wgpu::TextureViewDimension::Cube));
    }
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("probes"),
        entries: &entries,
    })
}

/// What group 2 binds: the uniforms and the views, one cube and chain a slot.
pub struct ProbeGroup {
    /// The probe set's uniforms.
    pub uniforms: wgpu::Buffer,
    /// The bind group.
    pub group: wgpu::BindGroup,
    /// Stands in for slots no probe fills.
    empty: wgpu::TextureView,
}

impl ProbeGroup {
    /// No probes: every slot the empty cube, the count 0.
    pub fn empty(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> ProbeGroup {
        let uniforms =
            super::targets::uniform_buffer(device, "probe set", std::mem::size_of::<ProbeSetUniforms>());
        let usage = wgpu::TextureUsages::TEXTURE_BINDING;
        let (_, empty) = cube_texture(device, "no probe", (1, 1), wgpu::TextureFormat::Rgba8Unorm, usage);
        let group = Self::bind(device, layout, &uniforms, &[], &empty);
        ProbeGroup { uniforms, group, empty }
    }

    fn bind(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        uniforms: &wgpu::Buffer,
        views: &[(&wgpu::TextureView, &wgpu::TextureView)],
        empty: &wgpu::TextureView,
    ) -> wgpu::BindGroup {
        let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }];
        for slot in 0..MAX_PROBES {
            let (cube, chain) = views.get(slot).copied().unwrap_or((empty, empty));
            for (k, view) in [cube, chain].into_iter().enumerate() {
                let binding = 1 + 2 * slot as u32 + k as u32;
                entries.push(wgpu::BindGroupEntry {
                    binding,
                    resource: wgpu::BindingResource::TextureView(view),
                });
            }
        }
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("probes"),
            layout,
            entries: &entries,
        })
    }
}

/// The probes' cube maps on the GPU, in the scene's order, and the order group 2 was
/// last bound in.
pub struct GpuProbes {
    envs: Vec<GpuEnvironment>,
    // Each cube's label, where its alpha keeps no distances (a depth probe needs them).
    flat: Vec<Option<String>>,
    bound: Option<Vec<usize>>,
    // Draw which probes light each pixel, and their weights, instead of the shading.
    overlay: bool,
}

impl Renderer {
    /// Upload the cube map of each of a scene's probes (`envs`, in the scene's order),
    /// replacing those set before; a probe's prefiltered chain is made on the GPU when a
    /// rough surface first reads it, as the environment's is. Frames of a scene with
    /// probes need them; an empty list takes them away.
    pub fn set_probes(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        envs: &[&PreparedEnvironment],
    ) -> Result<(), RenderError> {
        if envs.len() > MAX_PROBES {
            return Err(RenderError::Probes(format!("{} cube maps, at most {MAX_PROBES}", envs.len())));
        }
        let mut gpu = Vec::with_capacity(envs.len());
        let flat = envs.iter().map(|e| (!e.cube().has_alpha()).then(|| e.label().to_string())).collect();
        for env in envs {
            let mut g = crate::gpu::catching(device, env.label(), || {
                GpuEnvironment::upload(&self.adapter, device, queue, &mut self.envs.mips, env)
            })?;
            g.take_parts(device, queue, env);
            gpu.push(g);
        }
        self.probes = (!gpu.is_empty()).then_some(GpuProbes { envs: gpu, flat, bound: None, overlay: false });
        if self.probes.is_none() {
            self.resources.probes = ProbeGroup::empty(device, &self.resources.probe_layout);
        }
        Ok(())
    }

    /// Draw the reflective objects as the weights of the probes that light them (each
    /// probe's colour, in the rule's order red, green, blue, yellow, times its weight; the
    /// sky's share grey) instead of shading them, or not; false without probes.
    pub fn set_probe_overlay(&mut self, on: bool) -> bool {
        match &mut self.probes {
            Some(p) => {
                p.overlay = on;
                true
            }
            None => false,
        }
    }

    /// Write `scene`'s probes into group 2 for this frame, binding the cubes anew where
    /// the rule's order changed; an error where the scene has probes and their cubes are
    /// not given, a probe searched by depth has a cube without distances, or a rough
    /// object reads a chain a probe lacks.
    pub(super) fn probes_for(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<(), RenderError> {
        if scene.probes.is_empty() {
            return Ok(());
        }
        let given = self.probes.as_ref().map_or(0, |p| p.envs.len());
        let gpu = self.probes.as_mut().filter(|_| given == scene.probes.len()).ok_or_else(|| {
            RenderError::Probes(format!(
                "the scene has {} probes and {given} cube maps are given (bake them with envmap bake-probes)",
                scene.probes.len()
            ))
        })?;
        for (i, p) in scene.probes.iter().enumerate() {
            if let (envmap_core::Parallax::Depth, Some(label)) = (p.parallax, &gpu.flat[i]) {
                let e = envmap_core::probes::depth_missing(label);
                return Err(RenderError::Probes(format!("probe {}: {e}", i + 1)));
            }
        }
        if scene.reads_prefiltered_env() {
            for e in gpu.envs.iter_mut().filter(|e| e.prefiltered.is_none() && e.can_prefilter_on_gpu()) {
                e.prefilter_on_gpu(device, queue, &mut self.envs.prefilterer);
                // The group binds the chain's view in the cube's stead until now.
                gpu.bound = None;
            }
        }
        let set = ProbeSet::new(&scene.probes);
        let levels: Vec<u32> =
            set.source.iter().map(|&i| gpu.envs[i].prefiltered.as_ref().map_or(1, |p| p.levels)).collect();
        if scene.reads_prefiltered_env() && levels.contains(&1) {
            return Err(RenderError::NotPreparedPart("a probe's GGX-prefiltered chain"));
        }
        let mut u = ProbeSetUniforms::of(&set, &levels);
        u.count[1] = gpu.overlay as u32;
        queue.write_buffer(&self.resources.probes.uniforms, 0, bytemuck::bytes_of(&u));
        if gpu.bound.as_ref() != Some(&set.source) {
            let views: Vec<_> = set
                .source
                .iter()
                .map(|&i| {
                    let e = &gpu.envs[i];
                    (&e.view, e.prefiltered.as_ref().map_or(&e.view, |p| &p.view))
                })
                .collect();
            let p = &self.resources.probes;
            let group = ProbeGroup::bind(device, &self.resources.probe_layout, &p.uniforms, &views, &p.empty);
            self.resources.probes.group = group;
            gpu.bound = Some(set.source.clone());
        }
        Ok(())
    }
}
