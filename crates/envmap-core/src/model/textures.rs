//! Base colour textures: the image a material names, its header read and its size
//! counted against the memory budget before it is decoded, and its sampler's wrap modes.

use super::*;

pub(super) fn read_texture(
    path: &Path,
    buffers: &[Option<Cow<[u8]>>],
    files: &Files<'_>,
    tex: &gltf::Texture,
    limits: &ModelLimits,
    spent: &mut Spent<'_>,
) -> Result<ModelTexture, ModelError> {
    let image = tex.source();
    let (bytes, name): (Cow<[u8]>, String) = match image.source() {
        gltf::image::Source::View { view, .. } => {
            let buffer = buffers
                .get(view.buffer().index())
                .and_then(Option::as_ref)
                .ok_or_else(|| err(path, "image view names no loaded buffer"))?;
            let end = view.offset().checked_add(view.length()).filter(|&e| e <= buffer.len());
            let end = end.ok_or_else(|| {
                err(path, format!("image {} runs past the end of its buffer", image.index()))
            })?;
            (
                Cow::Borrowed(&buffer[view.offset()..end]),
                format!("{} (image {})", path.display(), image.index()),
            )
        }
        gltf::image::Source::Uri { uri, .. } => {
            let bytes = read_uri(path, files, uri, Take::Whole(limits.memory_budget))?;
            (Cow::Owned(bytes), uri.to_string())
        }
    };
    let opts = LoadOptions {
        max_dimension: limits.max_texture_dimension,
        memory_budget: limits.memory_budget,
        ..LoadOptions::default()
    };
    let header = read_header_bytes(&name, &bytes, &opts).map_err(|e| err(path, e.to_string()))?;
    // The decode's peak, and what stays (RGBA8) once it is done.
    let (w, h) = header.dimensions();
    spent.reserve(path, header.decode_bytes(), &format!("image {}", image.index()))?;
    let (decoded, _) = header.decode(&opts).map_err(|e| err(path, e.to_string()))?;
    spent.bytes = spent.bytes.saturating_sub(header.decode_bytes()) + w as u64 * h as u64 * 4;
    let image = match decoded {
        Decoded::Ldr(i) => i,
        Decoded::Hdr(i) => image::DynamicImage::ImageRgba32F(i).into_rgba8(),
    };
    Ok(ModelTexture { image: Arc::new(image), wrap: wrap_of(tex) })
}

/// A texture's wrap modes in u and v.
pub(super) fn wrap_of(tex: &gltf::Texture) -> [Wrap; 2] {
    let wrap = |w: gltf::texture::WrappingMode| match w {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    let sampler = tex.sampler();
    [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())]
}
