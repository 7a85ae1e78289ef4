//! Reading what the GPU drew back: buffers laid out as texture copies want, and the wait
//! for a mapped buffer (frames, and timestamps).

use crate::RenderError;

/// Bytes a row of 4-byte texels takes in a buffer copy: `width × 4` rounded up to 256.
pub fn padded_row_bytes(width: u32) -> u32 {
    padded_row_of(width, 4)
}

/// Bytes a row of `texel_bytes`-byte texels takes in a buffer copy, rounded up to 256.
pub fn padded_row_of(width: u32, texel_bytes: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * texel_bytes).div_ceil(align) * align
}

/// A buffer to map and read `size` of a texture of 4-byte texels back through, and its
/// padded row length.
pub fn readback_buffer(device: &wgpu::Device, size: (u32, u32)) -> (wgpu::Buffer, u32) {
    readback_buffer_of(device, size, 4)
}

/// [`readback_buffer`] for texels of `texel_bytes` bytes.
pub fn readback_buffer_of(device: &wgpu::Device, size: (u32, u32), texel_bytes: u32) -> (wgpu::Buffer, u32) {
    let padded_row = padded_row_of(size.0, texel_bytes);
    let buffer = device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("readback"),
        size: padded_row as u64 * size.1 as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    (buffer, padded_row)
}

/// Map `buffer`'s first `bytes` for reading, wait for the GPU, hand the bytes to `read`,
/// and unmap: the readback of frames and of timestamps. `what` names the data in errors.
pub fn read_back<T>(
    device: &wgpu::Device,
    buffer: &wgpu::Buffer,
    bytes: u64,
    what: &str,
    read: impl FnOnce(&[u8]) -> T,
) -> Result<T, RenderError> {
    let slice = buffer.slice(..bytes);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    device.poll(wgpu::PollType::wait_indefinitely()).map_err(|e| RenderError::Gpu(e.to_string()))?;
    rx.recv()
        .map_err(|_| RenderError::Readback(format!("the map callback for {what} never ran")))?
        .map_err(|e| RenderError::Readback(format!("{what}: {e}")))?;
    let out = {
        let data = slice.get_mapped_range().map_err(|e| RenderError::Readback(format!("{what}: {e}")))?;
        read(&data)
    };
    buffer.unmap();
    Ok(out)
}
