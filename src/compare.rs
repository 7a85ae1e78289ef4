//! `envmap compare`: environment mapping beside the ray-traced truth, with its error.
//!
//! The scene is drawn each way environment mapping can read it (`trace::lookup_variants`):
//! the cube map read as a distant environment; box-projected from the local probe, in
//! builtin:room; the main object's dynamic cube map, where there are other objects; and
//! ray traced (`envmap_core::trace`: the room as geometry, or the environment at infinity,
//! with every object and reflections between them). Under each approximation goes its
//! ꟻLIP error picture against the traced one, and the mean error over the whole picture
//! and over the main object is printed and written on the sheet. No other environment-mapping tool shows its own
//! error; this is where a user sees what the approximation costs in their scene.
//!
//! Every picture has the same samples a pixel: the tracer's `--rays` × `--rays`, and the
//! lookups drawn that many times larger and averaged, so that each lookup's level of
//! detail is its sample's footprint, as the tracer's unfiltered rays are.

use crate::args::{Backend, SceneArgs};
use crate::figures::Pen;
use anyhow::{Context, Result};
use envmap_core::flip::flip;
use envmap_core::trace::{self, TraceSettings};
use envmap_core::{Needs, PreparedEnvironment, cpu};
use image::{Rgba, RgbaImage};
use std::path::Path;

/// Memory `compare` takes a pixel of its pictures, measured with a margin (for two
/// approximations; a third adds a picture and its error picture).
const BYTES_A_PIXEL: u64 = 140;

/// Run `envmap compare`.
pub fn run(args: &SceneArgs, out: &Path, force: bool) -> Result<()> {
    envmap_core::output::check_png_path(out, force)?;
    if args.reference != crate::args::Reference::Envmap {
        anyhow::bail!("compare draws the ray-traced truth itself: leave out --reference");
    }
    let (w, h) = args.size;
    // Measured peak: 852 MB for 3840x2160 (about 100 bytes a pixel: three pictures, the
    // tracer's and the CPU's linear buffers, ꟻLIP's working images, the sheet).
    let needs = w as u64 * h as u64 * BYTES_A_PIXEL;
    let budget = args.load.memory_budget.unwrap_or(envmap_core::load::DEFAULT_MEMORY_BUDGET);
    if needs > budget {
        let side = ((budget / BYTES_A_PIXEL) as f64 * w as f64 / h as f64).sqrt() as u32;
        anyhow::bail!(
            "compare at {w}x{h} needs about {} of memory, over the memory budget of {}; use --size {}x{} or less, \
             or raise it with --memory-budget",
            envmap_core::load::format_bytes(needs),
            envmap_core::load::format_bytes(budget),
            side,
            (side as u64 * h as u64 / w as u64) as u32
        );
    }
    let model = args.load_model()?;
    if model.is_some() && args.backend == Backend::Cpu {
        anyhow::bail!(
            "the CPU renderer does not draw glTF models: compare a model with --backend gpu (the default)"
        );
    }
    let scene = args.scene();
    let camera = args.camera(model.as_ref());
    let env = crate::load_env(args)?;
    // The probes' cubes, in the scene's order (each variant reads those of its own probes).
    let cubes = crate::probes::load_cubes(&scene, &args.load)?;
    // The tracer's own copy: the renderers take theirs.
    let traced_env = env.clone();
    let world = args.surroundings(&traced_env, &scene);
    trace::check_scene_with(&scene, world, model.as_ref())?;
    let variants = trace::lookup_variants(&scene, world);
    // What the pictures' count leaves out: the environment (the renderer's copy, the
    // tracer's and what is derived from it: mips, the prefiltered chain) and the dynamic
    // cube map (one variant's at a time; the renderer keeps it while it draws).
    let gpu = args.backend == Backend::Gpu;
    let dynamic = variants.iter().map(|(_, s)| s.dynamic_bytes(gpu)).max().unwrap_or(0);
    let environment = 3 * traced_env.byte_len() as u64;
    let total = needs + environment + dynamic;
    if total > budget {
        let fmt = envmap_core::load::format_bytes;
        anyhow::bail!(
            "compare at {w}x{h} needs about {} (its pictures {}, the environment's three copies {}{}), over the \
             memory budget of {}: a smaller --size{}{}, or raise it with --memory-budget",
            fmt(total),
            fmt(needs),
            fmt(environment),
            if dynamic > 0 {
                format!(", the dynamic cube map of {}² faces {}", scene.dynamic.size, fmt(dynamic))
            } else {
                String::new()
            },
            fmt(budget),
            if environment > needs { " or --face-size" } else { "" },
            if dynamic > 0 { " or --dynamic-size" } else { "" },
        );
    }

    // The approximations take the truth's N x N samples a pixel, each at the level of
    // detail of its own footprint; at one filtered sample a pixel, even an exact lookup (a
    // mirror alone in a distant sky) measured 0.025 against the traced picture, all of it
    // the filter's, and that floor hid the approximations' own error.
    let pictures;
    let settings = envmap_core::cpu::RenderSettings { samples: 1, ..args.settings() };
    let spare = budget.saturating_sub(total);
    let (n, limit) = match args.backend {
        Backend::Gpu => {
            let mut gpu = crate::open_gpu(&settings)?;
            let side = gpu.gpu.device.limits().max_texture_dimension_2d;
            let (n, limit) = samples_a_side(args.rays, (w, h), side, spare);
            let gpu = &mut gpu;
            let prepare = || -> Result<_> {
                crate::upload_env(gpu, env, &variants[0].1)?;
                gpu.set_model(model.as_ref())?;
                let probes: Vec<_> = cubes.iter().map(|c| gpu.prepare_for(c.clone(), &scene)).collect();
                Ok((gpu, probes))
            };
            pictures = draw_lookups(&variants, prepare, |(gpu, probes), s| {
                // Each way of reading the scene has its own probes (or none).
                let own = probes_of(&scene, s, probes)?;
                gpu.renderer.set_probes(&gpu.gpu.device, &gpu.gpu.queue, &own)?;
                Ok(envmap_core::color::downsample_srgb8(&gpu.render(s, &camera, (w * n, h * n))?, n))
            })?;
            (n, limit)
        }
        Backend::Cpu => {
            let side = envmap_core::cpu::MAX_IMAGE_SIDE;
            let (n, limit) = samples_a_side(args.rays, (w, h), side, spare);
            let needs = variants.iter().fold(Needs::NOTHING, |n, (_, s)| n.union(Needs::cpu_render(s)));
            let prepare = || {
                let probes: Vec<_> =
                    cubes.iter().map(|c| PreparedEnvironment::with(c.clone(), needs)).collect();
                Ok((PreparedEnvironment::with(env, needs), probes))
            };
            pictures = draw_lookups(&variants, prepare, |(prepared, probes), s| {
                let own = probes_of(&scene, s, probes)?;
                Ok(cpu::render_supersampled_probed(s, &camera, (prepared, &own), &settings, n)?)
            })?;
            (n, limit)
        }
    };
    if let Some(limit) = limit {
        eprintln!(
            "the lookups drawn at {n}x{n} samples a pixel, fewer than the truth's {r}x{r}: \
             {w}x{h} at {r}x{r} is over {limit}",
            r = args.rays
        );
    }
    let start = std::time::Instant::now();
    let traced = TraceSettings { width: w, height: h, samples_per_side: args.rays };
    let rows = std::sync::atomic::AtomicUsize::new(0);
    let linear = crate::progress::with_progress("ray tracing the truth", Some(h as u64), &rows, || {
        trace::render_linear_counted(&scene, &camera, world, &traced, model.as_ref(), Some(&rows))
    })?;
    let truth = cpu::srgb8_image(w, h, linear);
    eprintln!(
        "ray traced {}x{} at {} rays a pixel in {:.0} ms (the lookups at {} samples a pixel)",
        w,
        h,
        args.rays * args.rays,
        start.elapsed().as_secs_f64() * 1e3,
        n * n
    );

    // Over the main object, or where it reflects nothing (a room's walls) over the
    // objects that do.
    let reflective = scene.object.is_none() || !scene.material.env_mapping;
    let mask = if reflective {
        trace::reflective_pixels_with(&scene, &camera, w, h, model.as_ref())
    } else {
        trace::object_pixels_with(&scene, &camera, w, h, model.as_ref())
    };
    let mut captions = Vec::new();
    let mut errors = Vec::new();
    for ((name, _), picture) in variants.iter().zip(&pictures) {
        let f = flip(&truth, picture);
        let line =
            f.summary_over(name, &mask, if reflective { "the reflective objects" } else { "the object" });
        println!("{line}");
        captions.push(line);
        errors.push(f.picture);
    }
    let names: Vec<&str> = variants.iter().map(|(n, _)| *n).collect();
    let how = format!("{}, {n}x{n} samples a pixel", args.backend_name());
    let sheet = sheet(args.env(), &names, &pictures, &truth, &errors, &captions, &how)?;
    envmap_core::output::write_png(&sheet, out, force)
        .with_context(|| format!("writing {}", out.display()))?;
    eprintln!("wrote {} ({}x{})", out.display(), sheet.width(), sheet.height());
    Ok(())
}

/// The cube maps `variant`'s probes read, of those loaded for `scene`'s (in its order).
fn probes_of<'a, E>(
    scene: &envmap_core::Scene,
    variant: &envmap_core::Scene,
    loaded: &'a [E],
) -> Result<Vec<&'a E>> {
    let sources = envmap_core::probes::sources(&scene.probes, &variant.probes)
        .context("a probe's cube is not loaded")?;
    Ok(sources.into_iter().map(|i| &loaded[i]).collect())
}

/// Each variant's picture by `draw`, after `prepare` (the environment, the pipelines),
/// with progress: on a software rasteriser these take seconds.
fn draw_lookups<P>(
    variants: &[(&str, envmap_core::Scene)],
    prepare: impl FnOnce() -> Result<P> + Send,
    draw: impl Fn(&mut P, &envmap_core::Scene) -> Result<RgbaImage> + Sync,
) -> Result<Vec<RgbaImage>> {
    let drawn = std::sync::atomic::AtomicUsize::new(0);
    crate::progress::with_progress("drawing the lookups", Some(variants.len() as u64), &drawn, || {
        let mut state = prepare()?;
        let mut pictures = Vec::new();
        for (_, s) in variants {
            pictures.push(draw(&mut state, s)?);
            drawn.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        Ok(pictures)
    })
}

/// Memory a sample of the lookups' pictures takes while they are drawn `n × n` a pixel
/// (the CPU's linear RGB and the GPU's target, read-back and decoded copy), with a margin.
const BYTES_A_SAMPLE: u64 = 40;

/// The most samples a pixel side, up to `rays`, whose enlarged picture fits the largest
/// side the renderer draws and `spare` bytes of memory; with what held it below `rays`.
fn samples_a_side(rays: u32, (w, h): (u32, u32), side: u32, spare: u64) -> (u32, Option<&'static str>) {
    let rays = rays.max(1);
    let by_side = (side / w.max(h).max(1)).max(1);
    let samples = spare / (w as u64 * h as u64 * BYTES_A_SAMPLE).max(1);
    let by_memory = ((samples as f64).sqrt() as u32).max(1);
    if rays <= by_side.min(by_memory) {
        (rays, None)
    } else if by_side <= by_memory {
        (by_side, Some("the largest picture the renderer draws"))
    } else {
        (by_memory, Some("the memory budget (--memory-budget)"))
    }
}

/// Top row: each approximation, then the ray-traced truth; bottom row: each
/// approximation's ꟻLIP picture against the traced one, then the key; captions under each.
fn sheet(
    env: &str,
    names: &[&str],
    pictures: &[RgbaImage],
    truth: &RgbaImage,
    errors: &[RgbaImage],
    captions: &[String],
    backend: &str,
) -> Result<RgbaImage> {
    const GAP: u32 = 10;
    const CAPTION_H: u32 = 40;
    let pen = Pen::new()?;
    let (w, h) = truth.dimensions();
    // Captions are drawn at a size that fits the tile.
    let px = (w as f32 / 28.0).clamp(9.0, 16.0);
    let title_h = 34;
    let n = names.len() as u32;
    let width = (n + 1) * w + (n + 2) * GAP;
    let height = title_h + 2 * (h + CAPTION_H) + 3 * GAP;
    let mut sheet = RgbaImage::from_pixel(width, height, Rgba([250, 250, 248, 255]));
    let title =
        format!("{env}: environment mapping ({backend}) against the ray-traced truth, FLIP error below");
    pen.draw(&mut sheet, GAP as f32, 24.0, &title, 16.0, [20, 20, 20]);
    let cell = |col: u32, row: u32| (GAP + col * (w + GAP), title_h + GAP + row * (h + CAPTION_H + GAP));
    let mut tiles: Vec<(&RgbaImage, String, u32, u32)> = Vec::new();
    for (i, name) in names.iter().enumerate() {
        tiles.push((&pictures[i], format!("{name} lookup"), i as u32, 0));
        tiles.push((&errors[i], captions[i].clone(), i as u32, 1));
    }
    tiles.push((truth, "ray traced (the truth)".into(), n, 0));
    for (img, caption, col, row) in tiles {
        let (x, y) = cell(col, row);
        image::imageops::overlay(&mut sheet, img, x as i64, y as i64);
        for (i, line) in pen.wrap(&caption, px, w as f32).iter().take(2).enumerate() {
            pen.draw(
                &mut sheet,
                x as f32,
                (y + h) as f32 + px + 4.0 + i as f32 * (px + 3.0),
                line,
                px,
                [20, 20, 20],
            );
        }
    }
    // The key: the magma scale from no error to the largest.
    let (x, y) = cell(n, 1);
    let lut = envmap_core::flip::magma();
    let bar_h = (h / 8).max(8);
    for bx in 0..w {
        let [r, g, b] = lut[(bx as usize * 255 / w.max(2) as usize).min(255)];
        for by in 0..bar_h {
            sheet.put_pixel(x + bx, y + h / 3 + by, Rgba([r, g, b, 255]));
        }
    }
    let key_y = (y + h / 3 + bar_h) as f32 + px + 4.0;
    pen.draw(&mut sheet, x as f32, key_y, "FLIP 0 (none)", px, [20, 20, 20]);
    let right = "1 (most)";
    pen.draw(&mut sheet, (x + w) as f32 - pen.width(right, px), key_y, right, px, [20, 20, 20]);
    pen.draw(&mut sheet, x as f32, (y + h / 3) as f32 - 8.0, "error picture key", px, [20, 20, 20]);
    Ok(sheet)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_lookups_take_the_truths_samples_where_they_fit() {
        let gib = 1 << 30;
        assert_eq!(samples_a_side(4, (1280, 720), 8192, gib), (4, None));
        // 3840 x 4 = 15 360 is past an 8192 texture; the memory would allow 2x2 too.
        assert_eq!(samples_a_side(4, (3840, 2160), 8192, 2 * gib).0, 2);
        assert!(samples_a_side(4, (3840, 2160), 8192, 2 * gib).1.unwrap().contains("largest"));
        // 1920 x 1080 x 16 samples x 40 bytes is 1.3 GB: 3x3 fits 1 GiB.
        let (n, why) = samples_a_side(4, (1920, 1080), 16384, gib);
        assert_eq!(n, 3);
        assert!(why.unwrap().contains("memory"));
        // Never below one, even with no memory to spare.
        assert_eq!(samples_a_side(4, (1280, 720), 8192, 0).0, 1);
        assert_eq!(samples_a_side(1, (1280, 720), 8192, gib), (1, None));
    }
}
