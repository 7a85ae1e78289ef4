//! Build the seed corpora: `seeds DATA_DIR CORPUS_DIR [MORE_DIR...]` writes
//! `CORPUS_DIR/<target>/`.
//!
//! Seeds are small on purpose (a fuzzer runs thousands of inputs a second on them): the
//! debug cube made tiny in every layout and format (KTX2 included), six-face sets in the `env_faces`
//! framing, and the small real files of the test data (malformed images from decoder
//! suites, glTF validator inputs, sample models, KTX2 files, scene files).

use envmap_core::Layout;
use envmap_core::ktx::{KtxFormat, KtxWrite};
use image::{DynamicImage, ImageFormat};
use std::path::{Path, PathBuf};

fn encode(img: &DynamicImage, format: ImageFormat) -> Option<Vec<u8>> {
    let img = match format {
        ImageFormat::Jpeg => DynamicImage::ImageRgb8(img.to_rgb8()),
        ImageFormat::Hdr => DynamicImage::ImageRgb32F(img.to_rgb32f()),
        ImageFormat::OpenExr => DynamicImage::ImageRgba32F(img.to_rgba32f()),
        _ => img.clone(),
    };
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), format).ok()?;
    Some(out)
}

fn files_under(dir: &Path, out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let p = e.path();
        if p.is_dir() {
            files_under(&p, out);
        } else {
            out.push(p);
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let (Some(data), Some(corpus)) = (args.get(1), args.get(2)) else {
        eprintln!("usage: seeds DATA_DIR CORPUS_DIR [MORE_DIR...]");
        std::process::exit(2);
    };
    let corpus = Path::new(corpus);
    let write = |target: &str, name: &str, bytes: &[u8]| {
        let dir = corpus.join(target);
        std::fs::create_dir_all(&dir).expect("corpus folder");
        std::fs::write(dir.join(name), bytes).expect("seed");
    };
    let formats = [
        (ImageFormat::Png, "png"),
        (ImageFormat::Jpeg, "jpg"),
        (ImageFormat::Hdr, "hdr"),
        (ImageFormat::OpenExr, "exr"),
    ];
    let mut count = 0;
    for size in [2, 4, 8] {
        let cube = envmap_core::builtin::debug(size);
        for layout in Layout::ALL {
            let img = match layout.cells() {
                Some(_) => cube.to_layout_image(layout).expect("a layout with cells"),
                // A panorama of the debug cube's +Z face, stretched to 2:1.
                None => DynamicImage::ImageRgba8(image::imageops::resize(
                    &cube.face_image(envmap_core::Face::PosZ),
                    4 * size,
                    2 * size,
                    image::imageops::FilterType::Nearest,
                )),
            };
            for (format, ext) in formats {
                if let Some(bytes) = encode(&img, format) {
                    write("env_image", &format!("debug{size}-{layout:?}.{ext}"), &bytes);
                    count += 1;
                }
            }
        }
        // KTX2 cube maps (the same loader entry sniffs them by their magic), in every
        // format envmap writes, with and without Zstandard, with their mip chains.
        let chain = envmap_core::mips::MipChain::build(cube.clone());
        let hdr_chain = envmap_core::mips::MipChain::build(cube.to_linear_f32());
        for format in [KtxFormat::Rgba8Srgb, KtxFormat::Rgba16f, KtxFormat::Rgb9e5] {
            for zstd in [false, true] {
                let levels = if format.is_hdr() { hdr_chain.levels() } else { chain.levels() };
                let opts = KtxWrite { format, zstd, metadata: Vec::new() };
                let bytes = envmap_core::ktx::encode_cube(levels, &opts).expect("a valid chain");
                let name = format!("debug{size}-{}-{zstd}.ktx2", format.name());
                write("env_image", &name, &bytes);
                write("ktx2", &name, &bytes);
                count += 2;
            }
        }
        for (format, ext) in formats {
            let faces: Vec<Vec<u8>> = envmap_core::Face::ALL
                .iter()
                .filter_map(|f| encode(&DynamicImage::ImageRgba8(cube.face_image(*f)), format))
                .collect();
            if faces.len() == 6 && faces[..5].iter().all(|f| f.len() <= u16::MAX as usize) {
                let mut framed = Vec::new();
                for f in &faces {
                    framed.extend_from_slice(&(f.len() as u16).to_le_bytes());
                }
                for f in &faces {
                    framed.extend_from_slice(f);
                }
                write("env_faces", &format!("debug{size}.{ext}.faces"), &framed);
                count += 1;
            }
        }
    }
    // A level whose Zstandard frame asks for a 128 MiB window (and declares no content
    // size): the decoder's window must come out of the budget.
    {
        const FRAME: [u8; 18] = [
            0x28, 0xb5, 0x2f, 0xfd, 0x00, 0x88, 0x4d, 0x00, 0x00, 0x10, 0x00, 0x00, 0x01, 0x00, 0x7b, 0x2a,
            0xc0, 0x02,
        ];
        let cube = envmap_core::CubeMap::from_srgb8(4, vec![9u8; 6 * 4 * 4 * 4], "nine").expect("a cube");
        let opts = KtxWrite { format: KtxFormat::Rgba8Srgb, zstd: true, metadata: Vec::new() };
        let file = envmap_core::ktx::encode_cube(&[cube], &opts).expect("a valid chain");
        // The level index: after the 80-byte header, the one level's offset and length.
        let at = |b: &[u8], i: usize| u64::from_le_bytes(b[i..i + 8].try_into().expect("8 bytes")) as usize;
        let offset = at(&file, 80);
        let mut hostile = file[..offset].to_vec();
        hostile.extend_from_slice(&FRAME);
        hostile[88..96].copy_from_slice(&(FRAME.len() as u64).to_le_bytes());
        write("ktx2", "zstd-window-128mib.ktx2", &hostile);
        count += 1;
    }
    // Small real files.
    let mut real = Vec::new();
    files_under(Path::new(data), &mut real);
    // More folders of real files (the example scenes under assets/).
    for more in args.iter().skip(3) {
        files_under(Path::new(more), &mut real);
    }
    for p in real {
        let Ok(meta) = std::fs::metadata(&p) else { continue };
        if meta.len() > 256 << 10 {
            continue;
        }
        let ext = p.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
        let target = match ext.as_str() {
            "png" | "jpg" | "jpeg" | "hdr" | "exr" => "env_image",
            "gltf" => "gltf_json",
            "glb" => "glb",
            "ktx2" => "ktx2",
            "toml" => "scene_file",
            _ => continue,
        };
        let Ok(bytes) = std::fs::read(&p) else { continue };
        let rel = args[1..].iter().find_map(|root| p.strip_prefix(root).ok()).unwrap_or(&p);
        let name = rel.to_string_lossy().replace(['/', '\\', ' ', '#'], "_");
        write(target, &name, &bytes);
        count += 1;
    }
    eprintln!("{count} seeds in {}", corpus.display());
}
