//! `envmap convert` (an environment from one layout into another) and `envmap bake` (the
//! prefiltered maps engines load for image-based lighting).
//!
//! Both write through [`envmap_core::output`]: every file is checked before any work,
//! written beside its destination and moved into place, and an existing file is
//! replaced only with `--force`.

use crate::args::LoadArgs;
use anyhow::{Context, Result, bail};
use clap::{Args, ValueEnum};
use envmap_core::cube::Face;
use envmap_core::ktx::{self, KtxFormat, KtxWrite};
use envmap_core::output::{check_new_file, commit_all, stage, write_atomic};
use envmap_core::{CubeMap, Layout};
use image::DynamicImage;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// A single-image layout to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum LayoutArg {
    /// 4:3 horizontal cross.
    Hcross,
    /// 3:4 vertical cross (−Z under −Y, turned 180°).
    Vcross,
    /// 6:1 strip, faces +X −X +Y −Y +Z −Z.
    Hstrip,
    /// 1:6 strip, faces top to bottom.
    Vstrip,
    /// 2:1 equirectangular panorama (its centre looks down −Z).
    Panorama,
}

impl LayoutArg {
    fn layout(self) -> Layout {
        match self {
            LayoutArg::Hcross => Layout::HorizontalCross,
            LayoutArg::Vcross => Layout::VerticalCross,
            LayoutArg::Hstrip => Layout::HorizontalStrip,
            LayoutArg::Vstrip => Layout::VerticalStrip,
            LayoutArg::Panorama => Layout::Equirect,
        }
    }
}

/// A KTX2 texel format to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// Half floats (HDR), 8 bytes a texel.
    Rgba16f,
    /// Shared-exponent floats (HDR, no alpha), 4 bytes a texel.
    Rgb9e5,
    /// 8-bit sRGB (LDR environments only).
    Rgba8Srgb,
}

impl FormatArg {
    fn ktx(self) -> KtxFormat {
        match self {
            FormatArg::Rgba16f => KtxFormat::Rgba16f,
            FormatArg::Rgb9e5 => KtxFormat::Rgb9e5,
            FormatArg::Rgba8Srgb => KtxFormat::Rgba8Srgb,
        }
    }
}

/// The file extension of a face written into a folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum FaceExt {
    /// 8-bit sRGB PNG (LDR environments only).
    Png,
    /// OpenEXR, linear floats.
    Exr,
    /// Radiance HDR, linear floats.
    Hdr,
}

/// `envmap convert`'s flags.
#[derive(Args, Debug, Clone)]
pub struct ConvertArgs {
    /// The environment to convert: a folder of six faces, one image (cross, strip or
    /// 2:1 panorama), a .ktx2 cube map, or builtin:sky / builtin:debug / builtin:room.
    #[arg(value_name = "IN")]
    pub input: String,
    /// What to write: a .ktx2 file, a .png/.exr/.hdr image in --layout, or a folder
    /// (any other name) of six faces px nx py ny pz nz.
    #[arg(long, value_name = "OUT")]
    pub out: PathBuf,
    /// Layout of a single-image output.
    #[arg(long, value_enum, default_value_t = LayoutArg::Hcross)]
    pub layout: LayoutArg,
    /// Width of a panorama output (default: 4 × the face size).
    #[arg(long, value_name = "PX", value_parser = parse_panorama_width)]
    pub width: Option<u32>,
    /// Face files of a folder output (default: png for LDR, exr for HDR).
    #[arg(long, value_enum)]
    pub face_ext: Option<FaceExt>,
    /// Texel format of a .ktx2 output (default: rgba8-srgb for LDR, rgba16f for HDR).
    #[arg(long, value_enum)]
    pub format: Option<FormatArg>,
    /// Zstandard-supercompress a .ktx2 output.
    #[arg(long)]
    pub zstd: bool,
    /// Write the whole mip chain into a .ktx2 output (each level a 2×2 box of the one
    /// above, as the GPU makes it), not just level 0.
    #[arg(long)]
    pub mips: bool,
    #[command(flatten)]
    pub out_args: OutArgs,
}

/// What `convert` and `bake` share: whose convention the files follow, overwriting, and
/// how the input loads.
#[derive(Args, Debug, Clone)]
pub struct OutArgs {
    /// Move the texels so that this tool's renderer shows what envmap shows: threejs
    /// turns the faces by 180° about +Y (three.js mirrors x where envmap mirrors z);
    /// envmap (the default, also Bevy, Unity, Babylon.js) keeps them.
    #[arg(long = "for", value_parser = crate::parse::parse_convention, value_name = "envmap|threejs")]
    pub for_tool: Option<envmap_core::Convention>,
    /// Overwrite output files that exist.
    #[arg(long)]
    pub force: bool,
    #[command(flatten)]
    pub load: LoadArgs,
}

/// `envmap bake`'s flags.
#[derive(Args, Debug, Clone)]
pub struct BakeArgs {
    /// The environment to bake (as `convert` takes it).
    #[arg(value_name = "ENV")]
    pub input: String,
    /// Folder to write specular.ktx2, diffuse.ktx2 and sh9.json into (made if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Texel format of both cube maps.
    #[arg(long, value_enum, default_value_t = FormatArg::Rgba16f)]
    pub format: FormatArg,
    /// Zstandard-supercompress both cube maps.
    #[arg(long)]
    pub zstd: bool,
    #[command(flatten)]
    pub out_args: OutArgs,
}

/// What an output path asks for.
enum Target {
    Ktx2,
    Image(image::ImageFormat),
    Folder,
}

fn target(out: &Path) -> Result<Target> {
    let ext = out.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
    Ok(match ext.as_deref() {
        Some("ktx2") => Target::Ktx2,
        Some("png") => Target::Image(image::ImageFormat::Png),
        Some("exr") => Target::Image(image::ImageFormat::OpenExr),
        Some("hdr") => Target::Image(image::ImageFormat::Hdr),
        Some(other)
            if !out.is_dir() && other.chars().all(|c| c.is_ascii_alphanumeric()) && other.len() <= 4 =>
        {
            bail!(
                "{}: cannot write .{other} files; write .ktx2, .png, .exr or .hdr, or name a folder for six faces",
                out.display()
            )
        }
        _ => Target::Folder,
    })
}

/// Encode `img` as `format` into a writer, in the pixel type that format takes.
fn encode_image(
    img: &DynamicImage,
    format: image::ImageFormat,
    w: &mut (impl std::io::Write + std::io::Seek),
) -> Result<(), String> {
    let converted;
    let img = match format {
        image::ImageFormat::Png => img,
        image::ImageFormat::Hdr => {
            converted = DynamicImage::ImageRgb32F(img.to_rgb32f());
            &converted
        }
        _ => {
            converted = DynamicImage::ImageRgba32F(img.to_rgba32f());
            &converted
        }
    };
    img.write_to(w, format).map_err(|e| envmap_core::output::image_write_error(&e))
}

fn check_ldr_png(cube: &CubeMap, what: &Path) -> Result<()> {
    if cube.is_hdr() {
        bail!(
            "{}: an HDR environment does not fit 8-bit PNG without losing its range; write .exr or .hdr",
            what.display()
        );
    }
    Ok(())
}

/// A float image in linear light from a cube face (8-bit faces decoded from sRGB).
fn face_linear(cube: &CubeMap, face: Face) -> DynamicImage {
    let n = cube.size();
    DynamicImage::ImageRgba32F(image::Rgba32FImage::from_fn(n, n, |x, y| {
        let c = cube.texel(face, x, y);
        image::Rgba([c.x, c.y, c.z, 1.0])
    }))
}

/// The names of a folder output's faces, in layer order.
pub const FACE_NAMES: [&str; 6] = ["px", "nx", "py", "ny", "pz", "nz"];

/// Run `envmap convert`.
pub fn convert(args: &ConvertArgs) -> Result<()> {
    let out = &args.out;
    let target = target(out)?;
    // Check every destination before loading anything.
    let face_ext = args.face_ext;
    let face_paths = |hdr: bool| -> Vec<PathBuf> {
        let ext = face_ext.unwrap_or(if hdr { FaceExt::Exr } else { FaceExt::Png });
        let ext = match ext {
            FaceExt::Png => "png",
            FaceExt::Exr => "exr",
            FaceExt::Hdr => "hdr",
        };
        FACE_NAMES.iter().map(|n| out.join(format!("{n}.{ext}"))).collect()
    };
    match target {
        Target::Folder => {
            if out.exists() && !out.is_dir() {
                bail!("{}: exists and is not a folder", out.display());
            }
        }
        _ => check_new_file(out, args.out_args.force)?,
    }
    let cube = args
        .out_args
        .for_tool
        .unwrap_or_default()
        .reorient(crate::load_spec(&args.input, &args.out_args.load.load_options())?);
    let start = Instant::now();
    let wrote = match target {
        Target::Ktx2 => {
            let format = args.format.map(FormatArg::ktx).unwrap_or(if cube.is_hdr() {
                KtxFormat::Rgba16f
            } else {
                KtxFormat::Rgba8Srgb
            });
            let levels = if args.mips {
                envmap_core::mips::MipChain::build(cube.clone()).levels().to_vec()
            } else {
                vec![cube.clone()]
            };
            let note = envmap_core::bake::convention_note(args.out_args.for_tool.unwrap_or_default());
            let opts = KtxWrite {
                format,
                zstd: args.zstd,
                metadata: vec![("envmap.convention".into(), note.into())],
            };
            let bytes = ktx::encode_cube(&levels, &opts).with_context(|| out.display().to_string())?;
            write_atomic(out, args.out_args.force, |w| {
                std::io::Write::write_all(w, &bytes).map_err(|e| envmap_core::output::write_error(&e))
            })?;
            format!(
                "{} ({} level{}, {}{}, {} bytes)",
                out.display(),
                levels.len(),
                if levels.len() == 1 { "" } else { "s" },
                format.name(),
                if args.zstd { ", zstd" } else { "" },
                bytes.len()
            )
        }
        Target::Image(format) => {
            let layout = args.layout.layout();
            if format == image::ImageFormat::Png {
                check_ldr_png(&cube, out)?;
            }
            // A float format holds radiance: an 8-bit cube's codes are decoded from sRGB
            // first (written as they are, they would read back as codes / 255).
            let float = format != image::ImageFormat::Png;
            let linear;
            let source = if float && !cube.is_hdr() {
                linear = cube.to_linear_f32();
                &linear
            } else {
                &cube
            };
            let width = args.width.unwrap_or(cube.size() * 4);
            // The picture, and the encoder's copy of it, checked before either is made.
            let (w, h) = layout.image_size(cube.size(), width);
            let need = w * h * if float { 16 } else { 4 } * 2;
            let budget = args.out_args.load.budget();
            if need > budget {
                let fmt = envmap_core::load::format_bytes;
                anyhow::bail!(
                    "{}: a {w}x{h} {layout} takes about {} to write, over the memory budget of {}: a \
                     smaller --face-size{}, or a larger --memory-budget",
                    out.display(),
                    fmt(need),
                    fmt(budget),
                    if layout == Layout::Equirect { " or --width" } else { "" }
                );
            }
            let img = match layout {
                Layout::Equirect => source.to_equirect(width),
                _ => source.to_layout_image(layout).expect("a layout of cells"),
            };
            write_atomic(out, args.out_args.force, |w| encode_image(&img, format, w))?;
            format!("{} ({layout}, {}x{})", out.display(), img.width(), img.height())
        }
        Target::Folder => {
            let paths = face_paths(cube.is_hdr());
            for p in &paths {
                // The folder is made below.
                check_new_file_in_folder(p, args.out_args.force)?;
            }
            let png = paths[0].extension().is_some_and(|e| e == "png");
            if png {
                check_ldr_png(&cube, out)?;
            }
            in_new_folder(out, |folder| {
                let mut staged = Vec::new();
                for (face, path) in Face::ALL.into_iter().zip(&paths) {
                    let path = &in_folder(folder, path);
                    let (img, format) = if png {
                        (DynamicImage::ImageRgba8(face_srgb(&cube, face)), image::ImageFormat::Png)
                    } else {
                        let f = if path.extension().is_some_and(|e| e == "hdr") {
                            image::ImageFormat::Hdr
                        } else {
                            image::ImageFormat::OpenExr
                        };
                        (face_linear(&cube, face), f)
                    };
                    staged.push(stage(path, args.out_args.force, |w| encode_image(&img, format, w))?);
                }
                // Six faces staged, then moved into place: a failure leaves none.
                Ok(commit_all(staged)?)
            })?;
            format!("{} (six faces {}..{})", out.display(), FACE_NAMES[0], FACE_NAMES[5])
        }
    };
    eprintln!("wrote {wrote} in {:.0} ms", start.elapsed().as_secs_f64() * 1e3);
    Ok(())
}

/// An 8-bit face, as stored.
fn face_srgb(cube: &CubeMap, face: Face) -> image::RgbaImage {
    let n = cube.size();
    let data = cube.face_srgb8(face).expect("checked LDR").to_vec();
    image::RgbaImage::from_raw(n, n, data).expect("face size")
}

/// Run `envmap bake`.
pub fn bake(args: &BakeArgs) -> Result<()> {
    let dir = &args.out;
    if dir.exists() && !dir.is_dir() {
        bail!("{}: exists and is not a folder", dir.display());
    }
    let files = ["specular.ktx2", "diffuse.ktx2", "sh9.json"].map(|n| dir.join(n));
    for f in &files {
        // A folder in a file's place is refused even with --force (two files were
        // written before it was found).
        check_new_file_in_folder(f, args.out_args.force)?;
    }
    if args.format == FormatArg::Rgba8Srgb {
        bail!("bake writes HDR maps: choose --format rgba16f or rgb9e5");
    }
    let convention = args.out_args.for_tool.unwrap_or_default();
    let cube = crate::load_spec(&args.input, &args.out_args.load.load_options())?;
    let source = cube.label().to_string();
    let start = Instant::now();
    let mut baked = crate::progress::with_spinner("prefiltering", || envmap_core::bake::bake(cube));
    // The harmonics are of world directions, which both conventions share; only the
    // cube files' texels move.
    baked.reorient(convention);
    let took = start.elapsed().as_secs_f64() * 1e3;
    let force = args.out_args.force;
    let (spec, diff) = in_new_folder(dir, |folder| {
        let bytes_of = |path: &Path, levels: &[CubeMap], metadata| -> Result<Vec<u8>> {
            let opts = KtxWrite { format: args.format.ktx(), zstd: args.zstd, metadata };
            ktx::encode_cube(levels, &opts).with_context(|| path.display().to_string())
        };
        let spec = bytes_of(&files[0], &baked.specular, baked.specular_metadata())?;
        let diff = bytes_of(&files[1], &baked.diffuse, baked.diffuse_metadata())?;
        let json = baked.sh9_json(&source);
        // All three staged, then moved into place: a failure leaves none of them.
        let mut staged = Vec::new();
        for (path, bytes) in files.iter().zip([&spec[..], &diff[..], json.as_bytes()]) {
            staged.push(stage(&in_folder(folder, path), force, |w| {
                std::io::Write::write_all(w, bytes).map_err(|e| envmap_core::output::write_error(&e))
            })?);
        }
        commit_all(staged)?;
        Ok((spec.len(), diff.len()))
    })?;
    let s0 = baked.specular[0].size();
    eprintln!(
        "baked in {took:.0} ms: {} ({} levels from {s0}x{s0}, roughness 0 to 1, {spec} bytes), {} ({}x{}, {diff} bytes), {}",
        files[0].display(),
        baked.specular.len(),
        files[1].display(),
        baked.diffuse[0].size(),
        baked.diffuse[0].size(),
        files[2].display()
    );
    Ok(())
}

/// `--width`: a panorama is 2:1, so its width is even (a 3x1 panorama was written that
/// envmap then refused to read), from 2 to 32768.
fn parse_panorama_width(s: &str) -> Result<u32, String> {
    let w: u32 = s.trim().parse().map_err(|_| format!("{s}: not a whole number of pixels"))?;
    if !(2..=32768).contains(&w) || !w.is_multiple_of(2) {
        return Err(format!("{w}: a panorama's width is an even number from 2 to 32768 (it is 2:1)"));
    }
    Ok(w)
}

/// [`check_new_file`] for a file of a folder output, whose folder may not exist yet
/// ([`in_new_folder`] makes it).
fn check_new_file_in_folder(path: &Path, force: bool) -> Result<(), envmap_core::output::OutputError> {
    check_new_file(path, force).or_else(|e| match e {
        envmap_core::output::OutputError::NoFolder { .. } => Ok(()),
        e => Err(e),
    })
}

/// `path`'s file in `folder`.
pub(crate) fn in_folder(folder: &Path, path: &Path) -> std::path::PathBuf {
    folder.join(path.file_name().unwrap_or_default())
}

/// Run `work`, which writes into the folder it is given and commits its files there: a
/// staged folder that then becomes `dir` where `dir` is missing ([`StagedFolder`]: a
/// failure or a kill leaves no folder under that name), else `dir` itself.
pub(crate) fn in_new_folder<T>(dir: &Path, work: impl FnOnce(&Path) -> Result<T>) -> Result<T> {
    if dir.exists() {
        return work(dir);
    }
    let make = || format!("{}: cannot make the folder", dir.display());
    if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).with_context(make)?;
    }
    let staged = envmap_core::output::StagedFolder::new(dir).with_context(make)?;
    let result = work(staged.path())?;
    staged.commit()?;
    Ok(result)
}
