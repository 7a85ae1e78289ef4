//! Decoding images (PNG, JPEG, Radiance HDR, OpenEXR) under the image crate's limits, into
//! 8-bit sRGB codes or linear floats.

use super::*;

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

/// Decode one image file under the limits in `opts`.
pub fn decode_image(path: &Path, opts: &LoadOptions) -> Result<Decoded, EnvError> {
    let io = |source| EnvError::Io { path: path.to_path_buf(), source };
    let reader = ImageReader::open(path).map_err(io)?;
    decode_reader(reader, path, opts)
}

/// Decode an image held in memory (a dropped or picked file in the browser); `name`
/// stands for its path in messages and picks nothing else: the format is sniffed.
pub fn decode_image_bytes(name: &str, bytes: &[u8], opts: &LoadOptions) -> Result<Decoded, EnvError> {
    decode_reader(ImageReader::new(std::io::Cursor::new(bytes)), Path::new(name), opts)
}

pub(super) fn decode_reader<R: std::io::BufRead + std::io::Seek>(
    reader: ImageReader<R>,
    path: &Path,
    opts: &LoadOptions,
) -> Result<Decoded, EnvError> {
    let io = |source| EnvError::Io { path: path.to_path_buf(), source };
    let mut reader = reader.with_guessed_format().map_err(io)?;
    let mut limits = Limits::default();
    limits.max_image_width = Some(opts.max_dimension);
    limits.max_image_height = Some(opts.max_dimension);
    limits.max_alloc = Some(opts.max_alloc);
    reader.limits(limits);
    let img = reader.decode().map_err(|e| match e {
        ImageError::Limits(l) => EnvError::TooLarge {
            path: path.to_path_buf(),
            message: format!(
                "{} (limits: {}x{} pixels, {} MiB)",
                one_line(&l.to_string()),
                opts.max_dimension,
                opts.max_dimension,
                opts.max_alloc >> 20
            ),
        },
        ImageError::IoError(source) => io(source),
        other => EnvError::Decode { path: path.to_path_buf(), message: one_line(&other.to_string()) },
    })?;
    Ok(match img {
        DynamicImage::ImageRgb32F(_) | DynamicImage::ImageRgba32F(_) => Decoded::Hdr(img.into_rgba32f()),
        other => Decoded::Ldr(other.into_rgba8()),
    })
}

/// Decoder messages can span lines; ours are one line each.
pub(super) fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}
