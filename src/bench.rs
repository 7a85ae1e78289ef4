//! `envmap bench`: steady-state frame times, reported as median and p95.
//!
//! Each measured frame is complete: for the GPU, prepare, encode, submit and wait until
//! the GPU has finished (readback only with `--readback`); for the CPU, the whole render.

use crate::args::{Backend, SceneArgs};
use anyhow::Result;
use envmap_core::{Scene, cpu};
use std::time::{Duration, Instant};

/// Summary statistics of a set of frame times.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stats {
    /// The median.
    pub median: Duration,
    /// The 95th percentile (nearest rank).
    pub p95: Duration,
    /// The fastest frame.
    pub min: Duration,
    /// The mean.
    pub mean: Duration,
}

impl Stats {
    /// Summarise `times`, which must not be empty.
    pub fn of(times: &[Duration]) -> Stats {
        let mut t = times.to_vec();
        t.sort();
        let n = t.len();
        let median = if n % 2 == 1 { t[n / 2] } else { (t[n / 2 - 1] + t[n / 2]) / 2 };
        // Nearest-rank percentile: the smallest value with at least 95 % at or below it.
        let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
        let mean = t.iter().sum::<Duration>() / n as u32;
        Stats { median, p95: t[rank - 1], min: t[0], mean }
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// Time `frames` calls of `frame` after `warmup` unmeasured ones.
fn measure(frames: u32, warmup: u32, mut frame: impl FnMut() -> Result<()>) -> Result<Stats> {
    for _ in 0..warmup {
        frame()?;
    }
    let mut times = Vec::with_capacity(frames as usize);
    for _ in 0..frames {
        let start = Instant::now();
        frame()?;
        times.push(start.elapsed());
    }
    Ok(Stats::of(&times))
}

/// What to measure, from the command line.
pub struct How {
    /// Frames (or prefilter runs) measured.
    pub frames: u32,
    /// Unmeasured runs first.
    pub warmup: u32,
    /// Copy each frame back (GPU).
    pub readback: bool,
    /// Layered frames allowed (as the viewer does) or not
    /// ([`envmap_render::Renderer::set_layers`]); `None`: the renderer's default.
    pub layers: Option<bool>,
    /// Optional steps of the frame plan left out (GPU).
    pub without: Option<envmap_render::Steps>,
    /// Time the first frame after each toggle ([`toggles`]).
    pub toggles: bool,
    /// Warm the variants up before the toggles.
    pub warm_up: bool,
}

/// Run the frame benchmark and print the result.
pub fn run(args: &SceneArgs, how: &How) -> Result<()> {
    let &How { frames, warmup, readback, layers, without, toggles: time_toggles, warm_up } = how;
    let env = crate::load_env(args)?;
    let model = args.load_model()?;
    let (scene, camera, settings) = (args.scene(), args.camera(model.as_ref()), args.settings());
    let size = (settings.width, settings.height);
    let cubes = crate::probes::load_cubes(&scene, &args.load)?;
    let (what, stats) = match args.backend {
        Backend::Cpu => {
            let needs = envmap_core::Needs::cpu_render(&scene);
            let env = envmap_core::PreparedEnvironment::with(env, needs);
            let probes: Vec<_> =
                cubes.into_iter().map(|c| envmap_core::PreparedEnvironment::with(c, needs)).collect();
            let probes: Vec<_> = probes.iter().collect();
            let s = measure(frames, warmup, || {
                cpu::render_linear_probed(&scene, &camera, (&env, &probes), &settings, None)?;
                Ok(())
            })?;
            (format!("cpu reference renderer, {} threads", rayon::current_num_threads()), s)
        }
        Backend::Gpu => {
            let mut gpu = crate::open_gpu(&settings)?;
            // The toggles turn diffuse IBL on: its spherical harmonics are prepared with the
            // environment, as in the viewer.
            let needs = Scene { diffuse_ibl: time_toggles || scene.diffuse_ibl, ..scene.clone() };
            crate::upload_env(&mut gpu, env, &needs)?;
            let probes: Vec<_> = cubes.into_iter().map(|c| gpu.prepare_for(c, &scene)).collect();
            let probes: Vec<_> = probes.iter().collect();
            gpu.renderer.set_probes(&gpu.gpu.device, &gpu.gpu.queue, &probes)?;
            gpu.set_model(model.as_ref())?;
            if let Some(on) = layers {
                gpu.renderer.set_layers(on);
            }
            if let Some(without) = without {
                let steps = envmap_render::Step::ALL.into_iter().filter(|s| without.contains(*s));
                let kept = steps.fold(gpu.renderer.steps(), envmap_render::Steps::without);
                gpu.renderer.set_steps(kept);
            }
            let samples = gpu.renderer.config().sample_count;
            let timed = gpu.time_passes();
            let mut passes = PassLog::default();
            let mut frame = 0;
            let s = measure(frames, warmup, || {
                gpu.render_frame(&scene, &camera, size, readback)?;
                frame += 1;
                if frame > warmup {
                    passes.add(gpu.pass_times());
                }
                Ok(())
            })?;
            let rb = if readback { "readback included" } else { "readback not included" };
            let what = format!("gpu on {}, {samples}x MSAA, submit and wait, {rb}", gpu.gpu.describe());
            print_passes(timed, &passes, &gpu.frame_plan(), size);
            if time_toggles {
                toggles(&mut gpu, &scene, &camera, size, readback, warm_up)?;
            }
            (what, s)
        }
    };
    println!(
        "backend: {what}; {}x{}; {frames} frames after {warmup} warm-up",
        settings.width, settings.height
    );
    println!(
        "frame time: median {:.2} ms, p95 {:.2} ms, min {:.2} ms, mean {:.2} ms; {:.1} fps at the median",
        ms(stats.median),
        ms(stats.p95),
        ms(stats.min),
        ms(stats.mean),
        1.0 / stats.median.as_secs_f64()
    );
    Ok(())
}

/// The scenes one toggle of the viewer away from `scene`, named.
fn toggled(scene: &Scene) -> Vec<(String, Scene)> {
    use envmap_core::tonemap::ToneMapper;
    let mut out = Vec::new();
    for t in ToneMapper::ALL.into_iter().filter(|t| *t != scene.tonemap) {
        out.push((format!("tone mapper {t:?}"), Scene { tonemap: t, ..scene.clone() }));
    }
    out.push((
        format!("diffuse IBL {}", !scene.diffuse_ibl),
        Scene { diffuse_ibl: !scene.diffuse_ibl, ..scene.clone() },
    ));
    let mut s = scene.clone();
    s.material.roughness = if scene.material.roughness > 0.0 { 0.0 } else { 0.3 };
    out.push((format!("roughness {}", s.material.roughness), s));
    let mut s = scene.clone();
    s.material.transmission.weight = if scene.material.transmission.is_on() { 0.0 } else { 1.0 };
    out.push((format!("transmission {}", s.material.transmission.weight), s));
    out
}

/// Time the first frame after each toggle of [`toggled`], from `scene`, against the median
/// of the five frames after it; with `warm`, warm the pipeline variants up first.
fn toggles(
    gpu: &mut envmap_render::Headless,
    scene: &Scene,
    camera: &envmap_core::OrbitCamera,
    size: (u32, u32),
    readback: bool,
    warm: bool,
) -> Result<()> {
    // The chain a rough surface reads is made once it first shows (a cost of its own, not
    // a pipeline's): make it now, so that the toggle to roughness times the pipeline only.
    gpu.renderer.prefilter_again(&gpu.gpu.device, &gpu.gpu.queue, None);
    if warm {
        let start = Instant::now();
        let made = gpu.warm_up(scene)?;
        println!("warm-up: {made} pipeline variants made and drawn in {:.1} ms", ms(start.elapsed()));
    }
    println!("first frame after each toggle, against the median of the 5 after it:");
    for (name, toggled) in toggled(scene) {
        let start = Instant::now();
        gpu.render_frame(&toggled, camera, size, readback)?;
        let first = start.elapsed();
        let after = measure(5, 0, || {
            gpu.render_frame(&toggled, camera, size, readback)?;
            Ok(())
        })?;
        println!(
            "  {name:<28} first {:7.1} ms, then {:6.1} ms ({:.2}x)",
            ms(first),
            ms(after.median),
            first.as_secs_f64() / after.median.as_secs_f64()
        );
        // Back to the scene before the next toggle, as a user would go.
        gpu.render_frame(scene, camera, size, readback)?;
    }
    Ok(())
}

/// The GPU times of the measured runs, each pass's apart, in the order first seen.
#[derive(Default)]
struct PassLog(Vec<(&'static str, Vec<Duration>)>);

impl PassLog {
    fn add(&mut self, times: &[envmap_render::PassTime]) {
        for p in times {
            let t = Duration::from_secs_f64(p.ms / 1e3);
            match self.0.iter_mut().find(|(l, _)| *l == p.label) {
                Some((_, v)) => v.push(t),
                None => self.0.push((p.label, vec![t])),
            }
        }
    }
}

/// The median GPU time of each pass, from timestamp queries, and how the frame was drawn.
fn print_passes(timed: bool, passes: &PassLog, plan: &envmap_render::FramePlan, size: (u32, u32)) {
    let how = match plan.kind {
        envmap_render::FrameKind::Single => "one pass".to_string(),
        envmap_render::FrameKind::SkyOnly => "one pass at one sample (no object on screen)".to_string(),
        envmap_render::FrameKind::Layered { rect } => format!(
            "layered: the object's {}x{} rectangle multisampled, the {}x{} sky at one sample",
            rect[2], rect[3], size.0, size.1
        ),
    };
    let steps: Vec<&str> = envmap_render::Step::ALL
        .into_iter()
        .filter(|s| plan.ran(*s))
        .map(envmap_render::Step::name)
        .collect();
    let steps = if steps.is_empty() { "none (the plain frame)".to_string() } else { steps.join(", ") };
    println!("frame drawn as {how}; optional steps taken: {steps}");
    print_pass_medians(timed, passes);
}

/// The median of each pass's GPU times, and their sum.
fn print_pass_medians(timed: bool, passes: &PassLog) {
    if !timed {
        println!("GPU time per pass: this adapter has no timestamp queries");
        return;
    }
    println!("GPU time per pass (timestamp queries, median over the measured runs):");
    let mut sum = 0.0;
    for (label, times) in &passes.0 {
        let median = ms(Stats::of(times).median);
        sum += median;
        println!("  {label:<36} {median:>8.2} ms");
    }
    println!("  {:<36} {sum:>8.2} ms", "sum of the medians");
}

/// Time the GGX prefilter of the environment (every level of the chain) on the chosen
/// backend, and print the result.
pub fn run_prefilter(args: &SceneArgs, how: &How) -> Result<()> {
    let (frames, warmup) = (how.frames, how.warmup);
    let env = &crate::load_env(args)?;
    let levels = envmap_core::ibl::prefilter_levels(env.size());
    let base = envmap_core::ibl::prefilter_base(env.size());
    let (what, stats) = match args.backend {
        Backend::Cpu => {
            let chain = envmap_core::mips::MipChain::build(env.clone());
            let s = measure(frames, warmup, || {
                std::hint::black_box(envmap_core::ibl::prefilter(&chain));
                Ok(())
            })?;
            (format!("cpu, {} threads", rayon::current_num_threads()), s)
        }
        Backend::Gpu => {
            let mut gpu = crate::open_gpu(&args.settings())?;
            crate::upload_env(&mut gpu, env.clone(), &args.scene())?;
            let (device, queue) = (&gpu.gpu.device, &gpu.gpu.queue);
            let mut timer = envmap_render::PassTimer::new(device, queue, levels + 1);
            let mut times = Vec::new();
            let mut passes = PassLog::default();
            let mut record = |timer: &envmap_render::PassTimer| -> Result<()> {
                passes.add(&timer.read(device)?);
                Ok(())
            };
            for i in 0..warmup.saturating_add(frames) {
                if let Some(t) = timer.as_mut() {
                    t.begin_frame();
                }
                let Some(ms) = gpu.renderer.prefilter_again(device, queue, timer.as_mut()) else {
                    anyhow::bail!(
                        "this GPU cannot render to the environment's format; the CPU prefilters it"
                    );
                };
                if i >= warmup {
                    times.push(Duration::from_secs_f64(ms / 1e3));
                    if let Some(t) = timer.as_mut() {
                        record(t)?;
                        // The chain the prefilter reads, made again the way an upload makes it.
                        t.begin_frame();
                        if gpu.renderer.mips_again(device, queue, t) {
                            record(t)?;
                        }
                    }
                }
            }
            gpu.gpu.check()?;
            print_pass_medians(timer.is_some(), &passes);
            (format!("gpu on {}, render passes, submit and wait", gpu.gpu.describe()), Stats::of(&times))
        }
    };
    println!(
        "prefilter: {what}; {} {}² source to {levels} levels from {base}², {} samples a texel; \
         {frames} runs after {warmup} warm-up",
        env.label(),
        env.size(),
        envmap_core::ibl::PREFILTER_SAMPLES
    );
    println!(
        "prefilter time: median {:.1} ms, p95 {:.1} ms, min {:.1} ms",
        ms(stats.median),
        ms(stats.p95),
        ms(stats.min)
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats() {
        let t: Vec<Duration> = (1..=20).map(Duration::from_millis).collect();
        let s = Stats::of(&t);
        assert_eq!(s.median, Duration::from_micros(10_500));
        assert_eq!(s.p95, Duration::from_millis(19));
        assert_eq!(s.min, Duration::from_millis(1));
        let s = Stats::of(&[Duration::from_millis(7)]);
        assert_eq!((s.median, s.p95), (Duration::from_millis(7), Duration::from_millis(7)));
    }
}
