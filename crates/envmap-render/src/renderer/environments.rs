//! The environment on show, the few shown before (kept to come back to without a new
//! upload), and the passes that build their mip and GGX-prefiltered chains.

use crate::RenderError;
use crate::environment::{GpuEnvironment, MipGenerator};
use crate::prefilter::Prefilterer;
use crate::timing::PassTimer;
use envmap_core::Scene;
use envmap_core::ibl::PreparedEnvironment;

/// How many environments besides the current one stay on the GPU.
pub const CACHED_ENVIRONMENTS: usize = 3;

/// The current environment and its neighbours.
pub struct Environments {
    current: Option<GpuEnvironment>,
    // Environments shown before, newest last.
    cache: Vec<GpuEnvironment>,
    // Counts the changes bind groups must follow (a new environment, or a new part).
    generation: u64,
    /// The mip chains' passes.
    pub mips: MipGenerator,
    /// The GGX prefilter's passes.
    pub prefilterer: Prefilterer,
}

impl Environments {
    /// No environment yet.
    pub fn new(device: &wgpu::Device) -> Result<Environments, RenderError> {
        Ok(Environments {
            current: None,
            cache: Vec::new(),
            generation: 0,
            mips: MipGenerator::new(device)?,
            prefilterer: Prefilterer::new(device)?,
        })
    }

    /// The environment on the GPU, if one was set.
    pub fn current(&self) -> Option<&GpuEnvironment> {
        self.current.as_ref()
    }

    /// The environment with its generation, and the passes that filter cube maps: what a
    /// dynamic capture needs, borrowed together.
    pub fn with_filters(&mut self) -> Option<(&GpuEnvironment, u64, &mut MipGenerator, &mut Prefilterer)> {
        let Environments { current, generation, mips, prefilterer, .. } = self;
        Some((current.as_ref()?, *generation, mips, prefilterer))
    }

    /// The generation bind groups made now are for.
    pub fn generation(&self) -> u64 {
        self.generation
    }

    /// Show `env`, replacing the old one only on success (see
    /// [`super::Renderer::set_environment`]).
    pub fn set(
        &mut self,
        adapter: &wgpu::Adapter,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        env: &PreparedEnvironment,
    ) -> Result<&GpuEnvironment, RenderError> {
        if let Some(current) = self.current.as_mut().filter(|e| e.key == env.key()) {
            let had = (current.irradiance.is_some(), current.prefiltered.is_some());
            current.take_parts(device, queue, env);
            if had != (current.irradiance.is_some(), current.prefiltered.is_some()) {
                self.generation += 1;
            }
            return Ok(self.current.as_ref().expect("checked above"));
        }
        let mut gpu = match self.cache.iter().position(|e| e.key == env.key()) {
            // Shown before: its textures and prefilter are still here.
            Some(i) => self.cache.remove(i),
            None => crate::gpu::catching(device, env.label(), || {
                GpuEnvironment::upload(adapter, device, queue, &mut self.mips, env)
            })?,
        };
        gpu.take_parts(device, queue, env);
        if let Some(old) = self.current.take() {
            self.cache.push(old);
            if self.cache.len() > CACHED_ENVIRONMENTS {
                self.cache.remove(0);
            }
        }
        self.generation += 1;
        Ok(self.current.insert(gpu))
    }

    /// The environment, with what `scene` reads of it made: a rough surface shown for the
    /// first time gets its chain now, on the GPU.
    pub fn ready_for(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        scene: &Scene,
    ) -> Result<&GpuEnvironment, RenderError> {
        let env = self.current.as_mut().ok_or(RenderError::NoEnvironment)?;
        if scene.reads_prefiltered_env() && env.prefiltered.is_none() {
            if !env.can_prefilter_on_gpu() {
                return Err(RenderError::NotPreparedPart("the GGX-prefiltered chain"));
            }
            env.prefilter_on_gpu(device, queue, &mut self.prefilterer);
            self.generation += 1;
        }
        if scene.diffuse_from_sh() && env.irradiance.is_none() {
            return Err(RenderError::NotPreparedPart("the spherical harmonics"));
        }
        Ok(env)
    }

    /// Run the GGX prefilter of the current environment again and wait for it (see
    /// [`super::Renderer::prefilter_again`]).
    pub fn prefilter_again(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        timer: Option<&mut PassTimer>,
    ) -> Option<f64> {
        let env = self.current.as_mut().filter(|e| e.can_prefilter_on_gpu())?;
        if env.prefiltered.is_none() {
            env.prefilter_on_gpu(device, queue, &mut self.prefilterer);
            self.generation += 1;
            let _ = device.poll(wgpu::PollType::wait_indefinitely());
        }
        let p = env.prefiltered.as_ref()?;
        let start = web_time::Instant::now();
        let (base, levels) = (p.texture.width(), p.levels);
        self.prefilterer.run(device, queue, &env.view, &p.texture, env.size, base, levels, timer);
        // A benchmark may wait: this is the one place that does.
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        Some(start.elapsed().as_secs_f64() * 1e3)
    }

    /// Build the current environment's mip chain again on the GPU, timed by `timer`, and
    /// wait for it; false where its mips came from the CPU.
    pub fn mips_again(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, timer: &mut PassTimer) -> bool {
        let Some(env) = self.current.as_ref().filter(|e| e.mips_on_gpu) else {
            return false;
        };
        self.mips.generate(device, queue, &env.texture, env.size, Some(timer));
        let _ = device.poll(wgpu::PollType::wait_indefinitely());
        true
    }
}

impl super::Renderer {
    /// Run the GGX prefilter of the current environment again, wait for it, and return its
    /// wall time in milliseconds (for `envmap bench --prefilter`), each level timed by
    /// `timer` when given; `None` without an environment or where the GPU cannot render
    /// to its format (the CPU prefiltered it).
    pub fn prefilter_again(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        timer: Option<&mut PassTimer>,
    ) -> Option<f64> {
        self.envs.prefilter_again(device, queue, timer)
    }

    /// Build the current environment's mip chain again on the GPU, timed by `timer`, and
    /// wait for it; false where its mips came from the CPU (the format is not renderable).
    pub fn mips_again(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, timer: &mut PassTimer) -> bool {
        self.envs.mips_again(device, queue, timer)
    }
}
