//! Decoding images (PNG, JPEG, Radiance HDR, OpenEXR) under the memory budget, into
//! 8-bit sRGB codes or linear floats.
//!
//! Decoding is two steps so that nothing big is allocated before it is known to fit: a
//! [`Header`] reads the dimensions and pixel format (a few bytes of the file), the caller
//! checks the sizes and the budget, and only then [`Header::decode`] reads the pixels.
//! Files are opened by [`open_regular`], which refuses anything but a regular file.

use super::*;
use image::{ColorType, ImageDecoder};
use std::io::{BufReader, Cursor};

/// A decoded image: 8-bit sRGB, or linear float.
#[derive(Debug, Clone)]
pub enum Decoded {
    /// 8-bit sRGB RGBA.
    Ldr(image::RgbaImage),
    /// Linear RGBA.
    Hdr(image::Rgba32FImage),
}

impl Decoded {
    /// `(width, height)`.
    pub fn dimensions(&self) -> (u32, u32) {
        match self {
            Decoded::Ldr(i) => i.dimensions(),
            Decoded::Hdr(i) => i.dimensions(),
        }
    }

    /// Linear RGB at `(x, y)`.
    #[inline]
    pub(super) fn linear(&self, x: u32, y: u32) -> Vec3 {
        match self {
            Decoded::Ldr(i) => {
                let p = i.get_pixel(x, y).0;
                let lut = srgb8_lut();
                Vec3::new(lut[p[0] as usize], lut[p[1] as usize], lut[p[2] as usize])
            }
            Decoded::Hdr(i) => {
                let p = i.get_pixel(x, y).0;
                Vec3::new(p[0], p[1], p[2])
            }
        }
    }
}

/// An image whose header has been read: its size and kind are known, its pixels are not
/// decoded yet. It keeps no decoder open (so headers can be read for six faces, checked,
/// and then decoded on several threads): [`Header::decode`] opens the source again and
/// refuses it if it has changed meanwhile.
#[derive(Debug, Clone)]
pub struct Header<'a> {
    source: Source<'a>,
    path: PathBuf,
    width: u32,
    height: u32,
    hdr: bool,
    decoder_bytes: u64,
}

#[derive(Debug, Clone)]
enum Source<'a> {
    File,
    Bytes(&'a [u8]),
}

impl<'a> Header<'a> {
    /// `(width, height)`.
    pub fn dimensions(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Whether it decodes to linear floats (Radiance HDR, OpenEXR).
    pub fn is_hdr(&self) -> bool {
        self.hdr
    }

    /// The file it came from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Bytes a decode takes at its peak: the decoder's own buffer plus ours (RGBA8 or
    /// RGBA32F), which both exist while one is converted into the other.
    pub fn decode_bytes(&self) -> u64 {
        let ours = self.width as u64 * self.height as u64 * if self.hdr { 16 } else { 4 };
        self.decoder_bytes.saturating_add(ours)
    }

    /// Decode the pixels; texels out of range are replaced ([`sanitized`]), and counted in the
    /// second value.
    pub fn decode(&self, opts: &LoadOptions) -> Result<(Decoded, u64), EnvError> {
        if self.decode_bytes() > opts.memory_budget {
            return Err(over_budget(&self.path, self.decode_bytes(), opts, None));
        }
        let img = guarded(&self.path, || {
            let decoder = match self.source {
                Source::File => DecoderOf::File(open_decoder(&self.path, opts)?),
                Source::Bytes(b) => DecoderOf::Bytes(bytes_decoder(b, &self.path, opts)?),
            };
            match decoder {
                DecoderOf::File(d) => self.read_pixels(d, opts),
                DecoderOf::Bytes(d) => self.read_pixels(d, opts),
            }
        })?;
        Ok(match img {
            DynamicImage::ImageRgb32F(_) | DynamicImage::ImageRgba32F(_) => {
                let mut img = img.into_rgba32f();
                let replaced = sanitize_texels(&mut img);
                (Decoded::Hdr(img), replaced)
            }
            DynamicImage::ImageRgba8(i) => (Decoded::Ldr(i), 0),
            other => (Decoded::Ldr(other.into_rgba8()), 0),
        })
    }

    fn read_pixels(&self, decoder: impl ImageDecoder, opts: &LoadOptions) -> Result<DynamicImage, EnvError> {
        let hdr = matches!(decoder.color_type(), ColorType::Rgb32F | ColorType::Rgba32F);
        if decoder.dimensions() != (self.width, self.height) || hdr != self.hdr {
            return Err(EnvError::Decode {
                path: self.path.clone(),
                message: "the file changed while it was being read".into(),
            });
        }
        DynamicImage::from_decoder(decoder).map_err(|e| image_error(&self.path, e, opts))
    }
}

enum DecoderOf<F, B> {
    File(F),
    Bytes(B),
}

/// Open a file for reading if it is a regular file: a FIFO would block, and a device
/// such as `/dev/zero` never ends. The check is made on the opened handle (`fstat`), so
/// the file checked is the file read.
pub fn open_regular(path: &Path) -> Result<std::fs::File, std::io::Error> {
    let mut options = std::fs::OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        // Opening a FIFO for reading blocks until a writer comes; non-blocking returns at
        // once. The flag changes nothing for a regular file.
        options.custom_flags(libc::O_NONBLOCK);
    }
    let file = options.open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            if meta.is_dir() {
                "is a folder, not a file"
            } else {
                "is not a regular file (a device or a pipe)"
            },
        ));
    }
    Ok(file)
}

/// Read an image file's header.
pub fn read_header(path: &Path, opts: &LoadOptions) -> Result<Header<'static>, EnvError> {
    guarded(path, || Ok(header_of(&open_decoder(path, opts)?, Source::File, path)))
}

/// Read the header of an image held in memory (a dropped or picked file in the browser);
/// `name` stands for its path in messages and picks nothing else: the format is sniffed.
pub fn read_header_bytes<'a>(
    name: &str,
    bytes: &'a [u8],
    opts: &LoadOptions,
) -> Result<Header<'a>, EnvError> {
    let path = Path::new(name);
    guarded(path, || Ok(header_of(&bytes_decoder(bytes, path, opts)?, Source::Bytes(bytes), path)))
}

thread_local! {
    static DECODING: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
}

/// Whether this thread is inside a decoder, whose panics [`guarded`] turns into errors:
/// a process-wide panic hook that ends the process (the CLI's) lets these through.
pub fn in_decoder() -> bool {
    DECODING.with(|d| d.get())
}

/// The message a panic carries (`panic!` gives a `&str` or a `String`), if any.
pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> Option<String> {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
}

/// Run a decoder, turning a panic inside it (fuzzing found one in zune-jpeg's AVX2 IDCT)
/// into an error naming the file. (In the browser a panic aborts; there is no unwinding
/// to catch.)
pub(crate) fn guarded<T>(path: &Path, work: impl FnOnce() -> Result<T, EnvError>) -> Result<T, EnvError> {
    let outer = DECODING.with(|d| d.replace(true));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(work));
    DECODING.with(|d| d.set(outer));
    result.unwrap_or_else(|payload| {
        let why = panic_message(payload.as_ref()).unwrap_or_default();
        Err(EnvError::Decode {
            path: path.to_path_buf(),
            message: format!(
                "the decoder failed on this file ({}); it is damaged or unusual",
                one_line(&why)
            ),
        })
    })
}

/// Decode one image file under the limits in `opts` (texels out of range replaced).
pub fn decode_image(path: &Path, opts: &LoadOptions) -> Result<Decoded, EnvError> {
    Ok(read_header(path, opts)?.decode(opts)?.0)
}

/// Decode an image held in memory (see [`read_header_bytes`]).
pub fn decode_image_bytes(name: &str, bytes: &[u8], opts: &LoadOptions) -> Result<Decoded, EnvError> {
    Ok(read_header_bytes(name, bytes, opts)?.decode(opts)?.0)
}

fn header_of<'a>(decoder: &impl ImageDecoder, source: Source<'a>, path: &Path) -> Header<'a> {
    let (width, height) = decoder.dimensions();
    let hdr = matches!(decoder.color_type(), ColorType::Rgb32F | ColorType::Rgba32F);
    Header { source, path: path.to_path_buf(), width, height, hdr, decoder_bytes: decoder.total_bytes() }
}

fn open_decoder(path: &Path, opts: &LoadOptions) -> Result<impl ImageDecoder + use<>, EnvError> {
    let file = open_regular(path).map_err(|e| match e.kind() {
        std::io::ErrorKind::NotFound => EnvError::NotFound(path.to_path_buf()),
        _ => EnvError::Io { path: path.to_path_buf(), source: e },
    })?;
    decoder_of(ImageReader::new(BufReader::new(file)), path, opts)
}

fn bytes_decoder<'a>(
    bytes: &'a [u8],
    path: &Path,
    opts: &LoadOptions,
) -> Result<impl ImageDecoder + use<'a>, EnvError> {
    decoder_of(ImageReader::new(Cursor::new(bytes)), path, opts)
}

fn decoder_of<'a, R: std::io::BufRead + std::io::Seek + 'a>(
    reader: ImageReader<R>,
    path: &Path,
    opts: &LoadOptions,
) -> Result<impl ImageDecoder + use<'a, R>, EnvError> {
    let io = |source| EnvError::Io { path: path.to_path_buf(), source };
    let mut reader = reader.with_guessed_format().map_err(io)?;
    if reader.format() == Some(image::ImageFormat::OpenExr) {
        let mut inner = reader.into_inner();
        let start = inner.stream_position().map_err(io)?;
        check_exr_blocks(&mut inner, path, opts)?;
        inner.seek(std::io::SeekFrom::Start(start)).map_err(io)?;
        reader = ImageReader::with_format(inner, image::ImageFormat::OpenExr);
    }
    let mut limits = Limits::default();
    limits.max_image_width = Some(opts.max_dimension);
    limits.max_image_height = Some(opts.max_dimension);
    limits.max_alloc = Some(opts.memory_budget);
    reader.limits(limits);
    reader.into_decoder().map_err(|e| image_error(path, e, opts))
}

/// Refuse an OpenEXR file whose blocks could be larger than a quarter of the budget. The
/// exr crate allocates a block's buffer from the header's largest block size before it
/// reads the block, whatever the file holds: fuzzing found a 3 KB file that made it take
/// 1 GB. A real environment's blocks are small (4096 wide, 32 lines, 4 floats: 2 MiB).
fn check_exr_blocks(read: &mut impl std::io::Read, path: &Path, opts: &LoadOptions) -> Result<(), EnvError> {
    let meta = exr::meta::MetaData::read_from_buffered(read, false).map_err(|e| EnvError::Decode {
        path: path.to_path_buf(),
        message: one_line(&format!("OpenEXR header: {e}")),
    })?;
    let limit = opts.memory_budget / 4;
    for header in &meta.headers {
        if header.deep {
            return Err(EnvError::Decode {
                path: path.to_path_buf(),
                message: "deep OpenEXR data is not an image envmap can use".into(),
            });
        }
        let block = header.max_block_byte_size() as u64;
        if block > limit {
            return Err(EnvError::TooLarge {
                path: path.to_path_buf(),
                message: format!(
                    "its blocks may hold {} each, over a quarter of the memory budget of {}",
                    format_bytes(block),
                    format_bytes(opts.memory_budget)
                ),
            });
        }
    }
    Ok(())
}

fn image_error(path: &Path, e: ImageError, opts: &LoadOptions) -> EnvError {
    match e {
        ImageError::Limits(l) => EnvError::TooLarge {
            path: path.to_path_buf(),
            message: format!(
                "{} (limits: {}x{} pixels, memory budget {})",
                one_line(&l.to_string()),
                opts.max_dimension,
                opts.max_dimension,
                format_bytes(opts.memory_budget)
            ),
        },
        ImageError::IoError(source) => EnvError::Io { path: path.to_path_buf(), source },
        other => EnvError::Decode { path: path.to_path_buf(), message: one_line(&other.to_string()) },
    }
}

/// The largest texel value kept: the largest half float, what the GPU's cube holds. A
/// larger one became infinity there and stayed finite on the CPU, and the two disagreed.
pub const MAX_TEXEL: f32 = 65504.0;

/// How the loaders say what [`sanitized`] changed.
pub(crate) const OUT_OF_RANGE: &str = "out of range replaced (NaN, infinite and negative values by 0; \
     values over 65504, the largest half float, by 65504)";

/// The value a loaded texel channel `v` is replaced by, where it is one to replace: NaN,
/// ±∞ and negative values by 0, so that no filter, prefilter or SH sum downstream is
/// poisoned (a corrupt texel goes dark rather than lighting, or darkening, the scene);
/// values over [`MAX_TEXEL`] by it. One rule for every loader, so both renderers see
/// the same cube.
pub fn sanitized(v: f32) -> Option<f32> {
    if !v.is_finite() || v < 0.0 {
        Some(0.0)
    } else if v > MAX_TEXEL {
        Some(MAX_TEXEL)
    } else {
        None
    }
}

/// [`sanitized`] over an image; returns how many texels changed.
pub(super) fn sanitize_texels(img: &mut image::Rgba32FImage) -> u64 {
    let mut replaced = 0;
    for px in img.pixels_mut() {
        let mut bad = false;
        for c in px.0.iter_mut() {
            if let Some(v) = sanitized(*c) {
                bad = true;
                *c = v;
            }
        }
        replaced += bad as u64;
    }
    replaced
}

/// Decoder messages can span lines and repeat their cause ("failed to fill whole buffer:
/// failed to fill whole buffer"); ours are one line, each part once.
pub(super) fn one_line(message: &str) -> String {
    let line = message.split_whitespace().collect::<Vec<_>>().join(" ");
    let mut parts: Vec<&str> = Vec::new();
    for part in line.split(": ") {
        if parts.last() != Some(&part) {
            parts.push(part);
        }
    }
    parts.join(": ")
}
