//! `envmap figures`: the figures of the method's write-up, regenerated in one command.
//!
//! The write-up shows the skybox seen from the camera, a sphere and a cube with
//! environment mapping, the Fresnel sweep over its three F0 presets, and an object
//! without and with environment mapping; its CPU implementation took 13 to 20 s a
//! frame. Each figure here is rendered by the chosen backend and timed (the median of
//! several frames after a warm-up), and a contact sheet puts them side by side with
//! their captions and times. Captions are drawn with the Ubuntu Light face egui ships
//! (`epaint_default_fonts`, Ubuntu Font Licence), rasterised by `ab_glyph`.

use crate::args::{Backend, LoadArgs};
use anyhow::Result;
use clap::Args;
use envmap_core::{F0, Needs, OrbitCamera, PreparedEnvironment, Scene, SceneObject, Shape, cpu};
use image::{Rgba, RgbaImage};
use std::path::PathBuf;
use std::time::Instant;

/// `envmap figures`'s flags.
#[derive(Args, Debug, Clone)]
pub struct FiguresArgs {
    /// Folder to write the figures and the contact sheet into (made if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Environment (as `render --env` takes it).
    #[arg(long, default_value = "builtin:sky", value_name = "ENV")]
    pub env: String,
    /// Size of each figure.
    #[arg(long, default_value = "640x480", value_parser = crate::parse::parse_size, value_name = "WxH")]
    pub size: (u32, u32),
    /// Which renderer draws them.
    #[arg(long, value_enum, default_value_t = Backend::Gpu)]
    pub backend: Backend,
    /// Frames timed for each figure (after one warm-up); the median is reported.
    #[arg(long, default_value_t = 5, value_parser = clap::value_parser!(u32).range(1..=1000))]
    pub frames: u32,
    /// Overwrite figures that exist.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// One figure: its file, its caption, its scene and where the camera stands.
struct Figure {
    file: &'static str,
    caption: &'static str,
    scene: Scene,
    camera: OrbitCamera,
}

fn figures() -> Vec<Figure> {
    let with = |shape: Shape, f0: F0, env_mapping: bool| {
        let mut s = Scene { object: Some(SceneObject::new(shape)), ..Scene::default() };
        s.material.f0 = f0;
        s.material.env_mapping = env_mapping;
        s
    };
    let camera = OrbitCamera::default();
    // Seen from higher up and around, a mirror shows more of the sky than of the ground.
    let above = OrbitCamera { yaw_deg: 40.0, pitch_deg: 35.0, ..camera };
    vec![
        Figure {
            file: "1-skybox.png",
            caption: "The skybox: one ray a pixel through the far plane",
            scene: Scene { object: None, ..Scene::default() },
            camera,
        },
        Figure {
            file: "2-sphere.png",
            caption: "A sphere with environment mapping (F0 = 1), from above",
            scene: with(Shape::Sphere, F0::METAL, true),
            camera: above,
        },
        Figure {
            file: "3-cube.png",
            caption: "A tilted mirror cube (F0 = 1): each face mirrors another part",
            scene: tilted_cube(),
            camera: OrbitCamera { yaw_deg: 40.0, pitch_deg: 25.0, ..camera },
        },
        Figure {
            file: "4-f0-0.04.png",
            caption: "F0 = 0.04, dielectric: Fresnel lights the rim",
            scene: with(Shape::Sphere, F0::DIELECTRIC, true),
            camera,
        },
        Figure {
            file: "5-f0-0.1.png",
            caption: "F0 = 0.1, moderately reflective",
            scene: with(Shape::Sphere, F0::MODERATE, true),
            camera,
        },
        Figure {
            file: "6-f0-1.png",
            caption: "F0 = 1, metal: the environment alone",
            scene: with(Shape::Sphere, F0::METAL, true),
            camera,
        },
        Figure {
            file: "7-cube-phong.png",
            caption: "Without environment mapping: Phong alone",
            scene: with(Shape::Cube, F0::MODERATE, false),
            camera,
        },
        Figure {
            file: "8-cube-envmap.png",
            caption: "With environment mapping (F0 = 0.1)",
            scene: with(Shape::Cube, F0::MODERATE, true),
            camera,
        },
    ]
}

/// A mirror cube turned so that its faces meet the surroundings at different angles:
/// upright, each of them mirrors the ground it stands on, and the cube reads as a floating
/// blue square (its top, mirroring the sky).
fn tilted_cube() -> Scene {
    let mut o = SceneObject::new(Shape::Cube);
    let d = f32::to_radians;
    o.transform.rotation = glam::Quat::from_euler(glam::EulerRot::YXZ, d(30.0), d(35.0), d(20.0));
    let mut s = Scene { object: Some(o), ..Scene::default() };
    s.material.f0 = F0::METAL;
    s
}

/// The contact sheet's file name.
pub const SHEET: &str = "contact-sheet.png";

/// Run `envmap figures`.
pub fn run(args: &FiguresArgs) -> Result<()> {
    let dir = &args.out;
    if dir.exists() && !dir.is_dir() {
        anyhow::bail!("{}: exists and is not a folder", dir.display());
    }
    let figures = figures();
    let paths: Vec<PathBuf> = figures.iter().map(|f| dir.join(f.file)).chain([dir.join(SHEET)]).collect();
    for p in &paths {
        if p.exists() && !args.force {
            anyhow::bail!("{}: already exists; use --force to overwrite it", p.display());
        }
    }
    let settings = cpu::RenderSettings { width: args.size.0, height: args.size.1, samples: 4 };
    settings.validate().map_err(|e| anyhow::anyhow!("--size: {e}"))?;
    check_memory(args, figures.len() as u64)?;
    let env = crate::load_spec(&args.env, &args.load.load_options())?;
    let mut renderer = Renderer::open(args.backend, &settings, env, &figures[0].scene)?;
    let mut shots = Vec::new();
    for f in &figures {
        renderer.draw(&f.scene, &f.camera, &settings)?; // warm-up: pipelines, caches
        let mut times = Vec::new();
        let mut img = None;
        for _ in 0..args.frames {
            let start = Instant::now();
            img = Some(renderer.draw(&f.scene, &f.camera, &settings)?);
            times.push(start.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let median = times[times.len() / 2];
        eprintln!("{:<18} {median:>8.1} ms  {}", f.file, f.caption);
        shots.push((img.expect("at least one frame"), median));
    }

    let title = format!(
        "Environment mapping, reproduced by envmap on {}; the original CPU implementation took 13 to 20 s a frame",
        renderer.describe()
    );
    let captions: Vec<(&str, f64)> =
        figures.iter().zip(&shots).map(|(f, (_, ms))| (f.caption, *ms)).collect();
    let sheet = contact_sheet(&title, &shots.iter().map(|(i, _)| i).collect::<Vec<_>>(), &captions)?;
    // Every figure and the sheet staged, then moved into place: a failure leaves none.
    crate::convert::in_new_folder(dir, |folder| {
        let images = shots.iter().map(|(img, _)| img).chain([&sheet]);
        let staged: Result<Vec<_>, _> = images
            .zip(&paths)
            .map(|(img, path)| {
                envmap_core::output::stage_png(img, &crate::convert::in_folder(folder, path), args.force)
            })
            .collect();
        Ok(envmap_core::output::commit_all(staged?)?)
    })?;
    eprintln!("wrote {} figures and {} in {}", figures.len(), SHEET, dir.display());
    Ok(())
}

/// The backend the figures are drawn with.
enum Renderer {
    Gpu(Box<envmap_render::Headless>),
    Cpu(PreparedEnvironment),
}

impl Renderer {
    fn open(
        backend: Backend,
        settings: &cpu::RenderSettings,
        env: envmap_core::CubeMap,
        scene: &Scene,
    ) -> Result<Self> {
        Ok(match backend {
            Backend::Gpu => {
                let mut gpu = crate::open_gpu(settings)?;
                crate::upload_env(&mut gpu, env, scene)?;
                Renderer::Gpu(Box::new(gpu))
            }
            Backend::Cpu => Renderer::Cpu(PreparedEnvironment::with(env, Needs::cpu_render(scene))),
        })
    }

    fn draw(
        &mut self,
        scene: &Scene,
        camera: &OrbitCamera,
        settings: &cpu::RenderSettings,
    ) -> Result<RgbaImage> {
        Ok(match self {
            Renderer::Gpu(gpu) => gpu.render(scene, camera, (settings.width, settings.height))?,
            Renderer::Cpu(env) => cpu::render(scene, camera, env, settings, None)?,
        })
    }

    fn describe(&self) -> String {
        match self {
            Renderer::Gpu(gpu) => gpu.gpu.in_words(),
            Renderer::Cpu(_) => {
                format!("the CPU reference renderer ({} threads)", rayon::current_num_threads())
            }
        }
    }
}

/// Text drawn with one font at one size.
pub(crate) struct Pen {
    font: ab_glyph::FontRef<'static>,
}

impl Pen {
    pub(crate) fn new() -> Result<Pen> {
        let font = ab_glyph::FontRef::try_from_slice(epaint_default_fonts::UBUNTU_LIGHT)
            .map_err(|e| anyhow::anyhow!("the caption font: {e}"))?;
        Ok(Pen { font })
    }

    /// Width of `text` at `px` pixels.
    pub(crate) fn width(&self, text: &str, px: f32) -> f32 {
        use ab_glyph::{Font, ScaleFont};
        let f = self.font.as_scaled(px);
        text.chars().map(|c| f.h_advance(f.glyph_id(c))).sum()
    }

    /// Draw `text` with its baseline at `(x, y)`, blending `color` by glyph coverage.
    pub(crate) fn draw(&self, img: &mut RgbaImage, x: f32, y: f32, text: &str, px: f32, color: [u8; 3]) {
        use ab_glyph::{Font, ScaleFont};
        let f = self.font.as_scaled(px);
        let mut pen_x = x;
        let mut previous = None;
        for c in text.chars() {
            let id = f.glyph_id(c);
            if let Some(p) = previous {
                pen_x += f.kern(p, id);
            }
            let glyph = id.with_scale_and_position(px, ab_glyph::point(pen_x, y));
            pen_x += f.h_advance(id);
            previous = Some(id);
            let Some(outline) = self.font.outline_glyph(glyph) else { continue };
            let b = outline.px_bounds();
            outline.draw(|gx, gy, coverage| {
                let (px_, py_) = (b.min.x as i64 + gx as i64, b.min.y as i64 + gy as i64);
                if px_ < 0 || py_ < 0 || px_ >= img.width() as i64 || py_ >= img.height() as i64 {
                    return;
                }
                let p = img.get_pixel_mut(px_ as u32, py_ as u32);
                for (dst, src) in p.0.iter_mut().zip(color) {
                    let v = *dst as f32 * (1.0 - coverage) + src as f32 * coverage;
                    *dst = v.round().clamp(0.0, 255.0) as u8;
                }
            });
        }
    }

    /// Break `text` into lines no wider than `width` at `px`.
    pub(crate) fn wrap(&self, text: &str, px: f32, width: f32) -> Vec<String> {
        let mut lines = Vec::new();
        let mut line = String::new();
        for word in text.split_whitespace() {
            let candidate = if line.is_empty() { word.to_string() } else { format!("{line} {word}") };
            if self.width(&candidate, px) > width && !line.is_empty() {
                lines.push(std::mem::replace(&mut line, word.to_string()));
            } else {
                line = candidate;
            }
        }
        if !line.is_empty() {
            lines.push(line);
        }
        lines
    }
}

/// Refuse figures whose pictures, kept until the contact sheet is made, and one frame's
/// working memory would pass the memory budget, before any is drawn.
fn check_memory(args: &FiguresArgs, count: u64) -> Result<()> {
    let (w, h) = args.size;
    let px = w as u64 * h as u64;
    // Each figure's RGBA8 picture, kept for the sheet, and one frame's own at 4 samples
    // (the GPU's, the larger, whichever draws them).
    let need = count * px * 4 + px * crate::picture_bytes_per_pixel(true, 4);
    let budget = args.load.budget();
    if need > budget {
        let fmt = envmap_core::load::format_bytes;
        anyhow::bail!(
            "{count} figures of {w}x{h} take about {} to make, over the memory budget of {}: a smaller \
             --size, or a larger --memory-budget",
            fmt(need),
            fmt(budget)
        );
    }
    Ok(())
}

/// The largest a figure's tile on the contact sheet is: 320 wide, up to 480 tall (a
/// portrait figure is narrowed instead), so that no figure's shape can make the sheet
/// large (1x1000 figures made a sheet of 1340x640198).
fn tile_size((w, h): (u32, u32)) -> (u32, u32) {
    const TILE_W: u64 = 320;
    const TILE_MAX_H: u64 = 480;
    let (w, h) = (w.max(1) as u64, h.max(1) as u64);
    let tall = TILE_W * h / w;
    if tall <= TILE_MAX_H {
        (TILE_W as u32, tall.max(1) as u32)
    } else {
        ((TILE_MAX_H * w / h).max(1) as u32, TILE_MAX_H as u32)
    }
}

/// Figures in a grid of four columns, each with its caption and time beneath, under a
/// title.
fn contact_sheet(title: &str, images: &[&RgbaImage], captions: &[(&str, f64)]) -> Result<RgbaImage> {
    const COLUMNS: u32 = 4;
    const TILE_W: u32 = 320;
    const GAP: u32 = 12;
    const CAPTION_H: u32 = 62;
    let pen = Pen::new()?;
    let (tile_w, tile_h) = tile_size(images.first().map_or((4, 3), |i| i.dimensions()));
    let rows = (images.len() as u32).div_ceil(COLUMNS);
    let width = COLUMNS * TILE_W + (COLUMNS + 1) * GAP;
    let title_lines = pen.wrap(title, 20.0, (width - 2 * GAP) as f32);
    let title_h = 12 + 26 * title_lines.len() as u32;
    let height = title_h + rows * (tile_h + CAPTION_H + GAP) + GAP;
    let mut sheet = RgbaImage::from_pixel(width, height, Rgba([250, 250, 248, 255]));
    for (i, line) in title_lines.iter().enumerate() {
        pen.draw(&mut sheet, GAP as f32, 28.0 + 26.0 * i as f32, line, 20.0, [20, 20, 20]);
    }
    for (i, (img, (caption, ms))) in images.iter().zip(captions).enumerate() {
        let (col, row) = (i as u32 % COLUMNS, i as u32 / COLUMNS);
        let x = GAP + col * (TILE_W + GAP);
        let y = title_h + GAP + row * (tile_h + CAPTION_H + GAP);
        let tile = image::imageops::resize(*img, tile_w, tile_h, image::imageops::FilterType::Triangle);
        image::imageops::overlay(&mut sheet, &tile, x as i64, y as i64);
        let mut line_y = (y + tile_h + 20) as f32;
        for line in pen.wrap(caption, 15.0, TILE_W as f32).iter().take(2) {
            pen.draw(&mut sheet, x as f32, line_y, line, 15.0, [20, 20, 20]);
            line_y += 19.0;
        }
        let time = format!("{ms:.1} ms a frame ({:.0}x faster than 13 s)", 13_000.0 / ms.max(1e-3));
        pen.draw(&mut sheet, x as f32, (y + tile_h + CAPTION_H - 4) as f32, &time, 14.0, [90, 90, 90]);
    }
    Ok(sheet)
}

#[cfg(test)]
mod tests {
    use super::tile_size;

    #[test]
    fn every_figure_shape_makes_a_small_tile() {
        assert_eq!(tile_size((640, 480)), (320, 240));
        assert_eq!(tile_size((1280, 720)), (320, 180));
        assert_eq!(tile_size((1, 16384)), (1, 480));
        assert_eq!(tile_size((1, 1000)), (1, 480));
        assert_eq!(tile_size((16384, 1)), (320, 1));
        assert_eq!(tile_size((300, 900)), (160, 480));
    }
}
