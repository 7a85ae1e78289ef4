//! Base colour textures: the image a material names, decoded under the loader's limits,
//! with its sampler's wrap modes.

use super::*;

pub(super) fn read_texture(
    path: &Path,
    buffers: &[Option<Vec<u8>>],
    files: &Files<'_>,
    tex: &gltf::Texture,
    limits: &ModelLimits,
) -> Result<ModelTexture, ModelError> {
    let image = tex.source();
    let (bytes, name): (std::borrow::Cow<[u8]>, String) = match image.source() {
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
                std::borrow::Cow::Borrowed(&buffer[view.offset()..end]),
                format!("{} (image {})", path.display(), image.index()),
            )
        }
        gltf::image::Source::Uri { uri, .. } => {
            let bytes = read_uri(path, files, uri, limits.max_bytes)?;
            (std::borrow::Cow::Owned(bytes), uri.to_string())
        }
    };
    let decoded = decode_image_bytes(&name, &bytes, &limits.images).map_err(|e| err(path, e.to_string()))?;
    let image = match decoded {
        Decoded::Ldr(i) => i,
        Decoded::Hdr(i) => image::DynamicImage::ImageRgba32F(i).into_rgba8(),
    };
    let wrap = |w: gltf::texture::WrappingMode| match w {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
    };
    let sampler = tex.sampler();
    Ok(ModelTexture { image, wrap: [wrap(sampler.wrap_s()), wrap(sampler.wrap_t())] })
}
