//! The `envmap` command: the viewer, headless rendering to PNG, and benchmarks.
//!
//! `envmap` opens the viewer; `envmap render ...` writes a PNG headless; `envmap bench
//! ...` measures frame times; `envmap convert` changes an environment's layout and
//! `envmap bake` writes the prefiltered maps engines load; `envmap compare` sets
//! environment mapping beside the ray-traced truth, with its error.
//! Exit codes: 0 on success, 2 on a usage error, 1 on any other error, always with a
//! one-line message on stderr.

mod args;
mod bench;
mod compare;
mod convert;
mod figures;
mod parse;
mod probes;
mod progress;
mod suggest;

use anyhow::{Context, Result};
use args::{Backend, SceneArgs, ViewerArgs};
use clap::{Parser, Subcommand};
use envmap_core::{CubeMap, Needs, PreparedEnvironment, Scene, cpu};
use std::path::PathBuf;
use std::sync::atomic::AtomicUsize;
use std::time::Instant;

#[derive(Parser, Debug)]
#[command(
    name = "envmap",
    version,
    about = "Environment mapping: a skybox and reflective objects from a cube map",
    long_about = "Environment mapping: a skybox and reflective objects from a cube map.\n\n\
                  With no subcommand, envmap opens the interactive viewer.",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    viewer: ViewerArgs,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Render one frame to a PNG file.
    Render {
        #[command(flatten)]
        scene: SceneArgs,
        #[command(flatten)]
        output: PngOut,
    },
    /// Measure steady-state frame times.
    Bench {
        #[command(flatten)]
        scene: SceneArgs,
        /// Frames to measure.
        #[arg(long, default_value_t = 30, value_parser = clap::value_parser!(u32).range(1..=100000))]
        frames: u32,
        /// Frames rendered first and not measured.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u32).range(0..=100000))]
        warmup: u32,
        /// Include copying each frame back to the CPU (GPU backend).
        #[arg(long)]
        readback: bool,
        /// Measure the GGX prefilter of the environment (all levels) instead of frames.
        #[arg(long)]
        prefilter: bool,
        /// Draw as the viewer does: with --msaa 4, a small object's rectangle multisampled
        /// and the sky at one sample, even where that layer is not the frame's size (GL),
        /// and so not exactly one pass's picture. Where it is, frames are layered anyway.
        #[arg(long, conflicts_with = "one_pass")]
        layers: bool,
        /// Draw every frame with an object in one multisampled pass, never layered.
        #[arg(long)]
        one_pass: bool,
        /// Leave these optional steps of the frame plan out (comma-separated: sky-alone,
        /// layers, cull, no-depth, sky-ring, sphere-hull, grown-hull, magnified-sky,
        /// device-lod), or `all` of them: each frame then drawn the plain way (GPU backend).
        #[arg(long, value_parser = parse::parse_steps, value_name = "STEP,...")]
        without: Option<envmap_render::Steps>,
        /// Then time the first frame after each toggle the viewer offers (tone mapper,
        /// diffuse IBL, roughness, transmission) against the frames after it: the hitch of
        /// a pipeline variant's first use (GPU backend).
        #[arg(long)]
        toggles: bool,
        /// Warm up the pipeline variants one toggle away before the toggles, as the viewer
        /// does at start.
        #[arg(long, requires = "toggles")]
        warm_up: bool,
    },
    /// Convert an environment between layouts: six faces, crosses, strips, a 2:1
    /// panorama, KTX2.
    Convert(convert::ConvertArgs),
    /// Bake an environment for engines' image-based lighting: a GGX-prefiltered
    /// specular KTX2, a diffuse irradiance KTX2 and the SH9 coefficients as JSON.
    Bake(convert::BakeArgs),
    /// Bake a scene's reflection probes: each captured from the scene (ray traced), one
    /// KTX2 a probe, and the scene file again beside them naming them.
    BakeProbes(probes::BakeProbesArgs),
    /// Reflection probes: `suggest` places them by measured error.
    #[command(subcommand)]
    Probes(suggest::ProbesCommand),
    /// Regenerate the figures of the method's write-up, timed, with a contact sheet.
    Figures(figures::FiguresArgs),
    /// Environment mapping against the ray-traced truth: the distant lookup, the
    /// box-projected one (in builtin:room) and the dynamic cube map (with other objects)
    /// beside the traced picture, each with its FLIP error picture and mean error
    /// (builtin:room is traced as geometry, any other environment as infinitely far).
    /// Each picture takes --rays × --rays samples a pixel (the lookups on a regular grid,
    /// each at its own level of detail, in place of --msaa), so that the error is the
    /// lookups' and not one filtered sample's against many.
    Compare {
        #[command(flatten)]
        scene: SceneArgs,
        #[command(flatten)]
        output: PngOut,
    },
}

/// Where `render` and `compare` write their picture.
#[derive(clap::Args, Debug)]
struct PngOut {
    /// Output PNG file.
    #[arg(long, value_name = "FILE.png")]
    out: PathBuf,
    /// Overwrite the output file if it exists.
    #[arg(long)]
    force: bool,
}

fn main() {
    let cli = Cli::parse();
    if cli.command.is_some() {
        write_past_a_size_limit_as_an_error();
        exit_on_panic();
        stop_cleanly_on_ctrl_c();
    }
    if let Err(e) = run(cli) {
        eprintln!("error: {}", each_cause_once(&e));
        std::process::exit(1);
    }
}

/// An error and its causes, `: `-separated as `{:#}` writes them, but each cause once: an
/// error whose message already ends with its source's ("/dev/zero: is not a regular
/// file") printed it twice.
fn each_cause_once(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let c = cause.to_string();
        if out.ends_with(&c) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&c);
    }
    out
}

/// A panic on any thread ends `render` and `bench` at once: exit 1 with the message, never
/// a hang waiting for a thread that died, nor a half-written result. (The viewer keeps
/// its own handling: a load that panics is reported and what was on screen stays.)
fn exit_on_panic() {
    std::panic::set_hook(Box::new(|info| {
        if envmap_core::load::in_decoder() {
            // An image decoder's panic: the loader turns it into an error naming the file.
            return;
        }
        let message =
            envmap_core::load::panic_message(info.payload()).unwrap_or_else(|| "(no message)".into());
        let at = info.location().map_or_else(String::new, |l| format!(" at {}:{}", l.file(), l.line()));
        let thread = std::thread::current().name().unwrap_or("unnamed").to_string();
        eprintln!(
            "error: internal error on thread {thread}{at}: {message} (this is a bug in envmap; please report it)"
        );
        std::process::exit(1);
    }));
}

/// Ctrl-C (or SIGTERM) ends a command at once, cleanly: files being moved into place are
/// finished, every staged temporary file and folder is removed, and it exits 130. What was there before stays as it was; nothing is half-written. (The
/// viewer keeps the usual handling.)
fn stop_cleanly_on_ctrl_c() {
    let handler = || {
        let removed = envmap_core::output::remove_pending();
        let s = if removed == 1 { "" } else { "s" };
        eprintln!(
            "\ninterrupted: stopped, {removed} unfinished file{s} removed; nothing was left half-written"
        );
        std::process::exit(130);
    };
    if let Err(e) = ctrlc::set_handler(handler) {
        eprintln!("note: Ctrl-C will end envmap without cleaning up ({e})");
    }
}

/// A file-size limit (`ulimit -f`) reached while writing kills a process with SIGXFSZ by
/// default, leaving its unfinished staging file behind. Ignored, the write fails instead
/// ("File too large"), and the error names the file and removes what was begun, as for a
/// full disk. Rust's runtime does the same for SIGPIPE.
fn write_past_a_size_limit_as_an_error() {
    #[cfg(unix)]
    // SAFETY: signal() is thread-safe, and SIG_IGN runs no code of ours in a handler; it
    // is called first thing, before any thread is started.
    #[allow(unsafe_code)]
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// In debug builds, `ENVMAP_TEST_PANIC=1` panics on the thread that opens the GPU, so
/// that the tests can check the handling above without a real bug to hand.
fn test_panic() {
    #[cfg(debug_assertions)]
    if std::env::var_os("ENVMAP_TEST_PANIC").is_some() {
        panic!("ENVMAP_TEST_PANIC is set");
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        None => envmap_viewer::run_native(cli.viewer.options()?).map_err(|e| anyhow::anyhow!("viewer: {e}")),
        Some(Command::Render { mut scene, output }) => {
            scene.read_scene_file()?;
            render(&scene, &output.out, output.force)
        }
        Some(Command::Bench {
            mut scene,
            frames,
            warmup,
            readback,
            prefilter,
            layers,
            one_pass,
            without,
            toggles,
            warm_up,
        }) => {
            scene.read_scene_file()?;
            let layers = (layers || one_pass).then_some(layers);
            let how = bench::How { frames, warmup, readback, layers, without, toggles, warm_up };
            if prefilter { bench::run_prefilter(&scene, &how) } else { bench::run(&scene, &how) }
        }
        Some(Command::Convert(args)) => convert::convert(&args),
        Some(Command::Bake(args)) => convert::bake(&args),
        Some(Command::BakeProbes(args)) => probes::bake_probes(&args),
        Some(Command::Probes(cmd)) => suggest::run(&cmd),
        Some(Command::Figures(args)) => figures::run(&args),
        Some(Command::Compare { mut scene, output }) => {
            scene.read_scene_file()?;
            compare::run(&scene, &output.out, output.force)
        }
    }
}

/// `render --backend cpu --reference raytrace`: the ray-traced ground truth.
fn render_traced(args: &SceneArgs, out: &std::path::Path, force: bool) -> Result<()> {
    use envmap_core::trace;
    if args.backend != Backend::Cpu {
        anyhow::bail!("--reference raytrace runs on the CPU: add --backend cpu");
    }
    let model = args.load_model()?;
    let (scene, camera) = (args.scene(), args.camera(model.as_ref()));
    let env = load_env(args)?;
    let world = args.surroundings(&env, &scene);
    let settings =
        trace::TraceSettings { width: args.size.0, height: args.size.1, samples_per_side: args.rays };
    let start = Instant::now();
    let rows = AtomicUsize::new(0);
    let linear = progress::with_progress("ray tracing", Some(settings.height as u64), &rows, || {
        trace::render_linear_counted(&scene, &camera, world, &settings, model.as_ref(), Some(&rows))
    })?;
    let img = cpu::srgb8_image(settings.width, settings.height, linear);
    let took = start.elapsed();
    envmap_core::output::write_png(&img, out, force)?;
    eprintln!(
        "wrote {} ({}x{}, ray traced, {} rays a pixel, in {:.0} ms)",
        out.display(),
        settings.width,
        settings.height,
        args.rays * args.rays,
        took.as_secs_f64() * 1e3
    );
    Ok(())
}

/// Load the environment the options name, with a progress indication.
pub fn load_env(args: &SceneArgs) -> Result<CubeMap> {
    load_spec(args.env(), &args.load_options())
}

/// Load what an `--env` argument names, with a progress indication, saying what loaded
/// (and the loader's notes) on stderr.
pub fn load_spec(spec: &str, opts: &envmap_core::LoadOptions) -> Result<CubeMap> {
    let start = Instant::now();
    let loaded = progress::with_spinner(&format!("loading {spec}"), || envmap_core::load::load(spec, opts))
        .with_context(|| "cannot load the environment".to_string())?;
    for note in &loaded.notes {
        eprintln!("note: {note}");
    }
    let env = loaded.cube;
    eprintln!(
        "environment {}: 6 faces of {}x{} ({}) in {:.0} ms",
        env.label(),
        env.size(),
        env.size(),
        if env.is_hdr() { "HDR, linear float" } else { "LDR, sRGB 8-bit" },
        start.elapsed().as_secs_f64() * 1e3
    );
    Ok(env)
}

/// Open the GPU renderer for headless use, saying which adapter it runs on.
pub fn open_gpu(settings: &cpu::RenderSettings) -> Result<envmap_render::Headless> {
    let gpu = envmap_render::Headless::new(settings.samples)?;
    eprintln!("GPU: {}", gpu.gpu.describe());
    Ok(gpu)
}

/// Prepare `env` with what `gpu` needs from the CPU to draw `scene` (usually nothing:
/// the GPU makes its own mips and prefilter), and upload it.
pub fn upload_env(gpu: &mut envmap_render::Headless, env: CubeMap, scene: &Scene) -> Result<()> {
    let prepared = gpu.prepare_for(env, scene);
    gpu.set_environment(&prepared)?;
    Ok(())
}

/// Say how long the GGX prefilter took, if the scene needed one (the time is known once
/// the GPU has finished a frame that used it).
pub fn report_prefilter(gpu: &envmap_render::Headless) {
    if let Some(e) = gpu.renderer.environment()
        && let Some(p) = &e.prefiltered
    {
        let took = p.ms().map_or_else(|| "(time not reported)".to_string(), |ms| format!("in {ms:.0} ms"));
        let on = if p.on_gpu { "GPU" } else { "CPU" };
        eprintln!("prefiltered {} levels from {}² on the {on} {took}", p.levels, e.size);
    }
}

pub(crate) use envmap_render::headless::picture_bytes_per_pixel;

/// Refuse a picture whose working memory would pass the memory budget, before any of it
/// is taken: the size and the budget named, and the ways on.
fn check_picture_memory(args: &SceneArgs, (w, h): (u32, u32), samples: u32) -> Result<()> {
    let envmap = args.reference == args::Reference::Envmap;
    let gpu = args.backend == Backend::Gpu && envmap;
    let scene = args.scene();
    // The tracer captures nothing: its reflections are traced.
    let dynamic = if envmap { scene.dynamic_bytes(gpu) } else { 0 };
    let need = w as u64 * h as u64 * picture_bytes_per_pixel(gpu, samples) + dynamic;
    let budget = args.load.budget();
    if need > budget {
        let fmt = envmap_core::load::format_bytes;
        anyhow::bail!(
            "a {w}x{h} picture{}{} takes about {} to make, over the memory budget of {}: \
             a smaller --size{}, or a larger --memory-budget",
            if samples > 1 && args.backend == Backend::Gpu {
                format!(" at {samples}x MSAA")
            } else {
                String::new()
            },
            if dynamic > 0 {
                format!(" with a dynamic cube map of {}² faces ({})", scene.dynamic.size, fmt(dynamic))
            } else {
                String::new()
            },
            fmt(need),
            fmt(budget),
            if dynamic > 0 { " or --dynamic-size" } else { "" }
        );
    }
    Ok(())
}

/// Refuse a picture larger than the GPU can draw or read back, naming its limit (the
/// device said only "Validation Error").
fn check_gpu_size(gpu: &envmap_render::Headless, (w, h): (u32, u32)) -> Result<()> {
    let limits = gpu.gpu.device.limits();
    let max = limits.max_texture_dimension_2d;
    let way_on = "a smaller --size, or --backend cpu";
    if w > max || h > max {
        anyhow::bail!(
            "a {w}x{h} picture is over this GPU's largest, {max} pixels a side ({}): {way_on}",
            gpu.gpu.describe()
        );
    }
    // The read-back buffer: rows of RGBA8 padded to 256 bytes.
    let readback = (w as u64 * 4).div_ceil(256) * 256 * h as u64;
    if readback > limits.max_buffer_size {
        let fmt = envmap_core::load::format_bytes;
        anyhow::bail!(
            "a {w}x{h} picture is read back through a buffer of {}, over this GPU's largest, {} ({}): \
             {way_on}",
            fmt(readback),
            fmt(limits.max_buffer_size),
            gpu.gpu.describe()
        );
    }
    Ok(())
}

fn render(args: &SceneArgs, out: &std::path::Path, force: bool) -> Result<()> {
    envmap_core::output::check_png_path(out, force)?;
    let settings = args.settings();
    check_picture_memory(args, (settings.width, settings.height), settings.samples)?;
    if args.reference == args::Reference::Raytrace {
        return render_traced(args, out, force);
    }
    // The GPU device and its pipelines start on a thread of their own while the
    // environment and the model load: on lavapipe each takes about 100 ms of a core.
    let (loaded, gpu) = std::thread::scope(|s| {
        let gpu = matches!(args.backend, Backend::Gpu).then(|| {
            std::thread::Builder::new().name("gpu-open".into()).spawn_scoped(s, || {
                test_panic();
                open_gpu(&settings)
            })
        });
        let loaded = load_env(args).and_then(|env| Ok((env, args.load_model()?)));
        let gpu = gpu.map(|spawned| match spawned {
            Ok(h) => h.join().unwrap_or_else(|_| Err(anyhow::anyhow!("the GPU thread panicked"))),
            Err(e) => Err(anyhow::anyhow!("cannot start the GPU thread: {e}")),
        });
        (loaded, gpu)
    });
    let (env, model) = loaded?;
    let (scene, camera) = (args.scene(), args.camera(model.as_ref()));
    let cubes = probes::load_cubes(&scene, &args.load)?;
    let start = Instant::now();
    let img = match gpu {
        None => {
            let needs = Needs::cpu_render(&scene);
            let env = PreparedEnvironment::with(env, needs);
            let probes: Vec<_> = cubes.into_iter().map(|c| PreparedEnvironment::with(c, needs)).collect();
            let probes: Vec<&PreparedEnvironment> = probes.iter().collect();
            let rows = AtomicUsize::new(0);
            let linear = progress::with_progress("rendering", Some(settings.height as u64), &rows, || {
                cpu::render_linear_probed(&scene, &camera, (&env, &probes), &settings, Some(&rows))
            })?;
            cpu::srgb8_image(settings.width, settings.height, linear)
        }
        Some(gpu) => {
            let mut gpu = gpu?;
            check_gpu_size(&gpu, (settings.width, settings.height))?;
            // Preparing the environment, compiling the pipelines and a scene's dynamic
            // capture take seconds on a software rasteriser: a spinner says what is going on.
            let img = progress::with_spinner("rendering on the GPU", || -> Result<_> {
                upload_env(&mut gpu, env, &scene)?;
                let probes: Vec<_> = cubes.into_iter().map(|c| gpu.prepare_for(c, &scene)).collect();
                let probes: Vec<&PreparedEnvironment> = probes.iter().collect();
                gpu.renderer.set_probes(&gpu.gpu.device, &gpu.gpu.queue, &probes)?;
                gpu.set_model(model.as_ref())?;
                Ok(gpu.render(&scene, &camera, (settings.width, settings.height))?)
            })?;
            report_prefilter(&gpu);
            img
        }
    };
    let took = start.elapsed();
    envmap_core::output::write_png(&img, out, force)?;
    eprintln!(
        "wrote {} ({}x{}, {} backend, rendered in {:.0} ms)",
        out.display(),
        settings.width,
        settings.height,
        args.backend_name(),
        took.as_secs_f64() * 1e3
    );
    Ok(())
}
