//! GPU time per pass, from timestamp queries: what `envmap bench` reports beside wall time.
//!
//! A [`PassTimer`] hands each pass of a frame a pair of timestamp slots (start and end of
//! the pass, or around a copy on the encoder), resolves them after the frame and reads
//! them back as milliseconds, labelled. Timestamps are optional in WebGPU and need a
//! device feature natively, so everything here is `None` on devices without them: the
//! renderer then records exactly the passes it records without a timer.

use crate::RenderError;

/// The device features a [`PassTimer`] needs (timestamps on passes and on the encoder).
pub const FEATURES: wgpu::Features =
    wgpu::Features::TIMESTAMP_QUERY.union(wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS);

/// Timestamp slots for the passes of one frame, and the buffers they are read through.
pub struct PassTimer {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    readback: wgpu::Buffer,
    capacity: u32,
    labels: Vec<&'static str>,
    period_ns: f64,
}

/// One pass's GPU time.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTime {
    /// What the pass did ("sky", "object", "resolve", ...).
    pub label: &'static str,
    /// Its GPU time in milliseconds.
    pub ms: f64,
}

impl PassTimer {
    /// A timer for up to `passes` passes a frame, or `None` where the device was not
    /// opened with [`FEATURES`].
    pub fn new(device: &wgpu::Device, queue: &wgpu::Queue, passes: u32) -> Option<PassTimer> {
        if !device.features().contains(FEATURES) || passes == 0 {
            return None;
        }
        let capacity = (passes * 2).min(wgpu::QUERY_SET_MAX_QUERIES);
        let set = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("pass timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: capacity,
        });
        let bytes = capacity as u64 * wgpu::QUERY_SIZE as u64;
        let resolve = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps resolved"),
            size: bytes,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timestamps read back"),
            size: bytes,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let period_ns = queue.get_timestamp_period() as f64;
        Some(PassTimer { set, resolve, readback, capacity, labels: Vec::new(), period_ns })
    }

    /// Forget the last frame's passes; call before encoding a frame.
    pub fn begin_frame(&mut self) {
        self.labels.clear();
    }

    /// The next pair of slots, or `None` when the frame has used them all.
    fn slots(&mut self, label: &'static str) -> Option<u32> {
        let first = self.labels.len() as u32 * 2;
        (first + 2 <= self.capacity).then(|| {
            self.labels.push(label);
            first
        })
    }

    /// Timestamp writes for a render pass labelled `label`.
    pub fn pass(&mut self, label: &'static str) -> Option<wgpu::RenderPassTimestampWrites<'_>> {
        let first = self.slots(label)?;
        Some(wgpu::RenderPassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(first),
            end_of_pass_write_index: Some(first + 1),
        })
    }

    /// Time what `work` records into `encoder` outside any pass (a copy, say).
    pub fn around<T>(
        &mut self,
        encoder: &mut wgpu::CommandEncoder,
        label: &'static str,
        work: impl FnOnce(&mut wgpu::CommandEncoder) -> T,
    ) -> T {
        let first = self.start(encoder, label);
        let out = work(encoder);
        if let Some(first) = first {
            self.end(encoder, first);
        }
        out
    }

    /// Start a span on the encoder (passes may follow); `None` when out of slots.
    pub fn start(&mut self, encoder: &mut wgpu::CommandEncoder, label: &'static str) -> Option<u32> {
        let first = self.slots(label)?;
        encoder.write_timestamp(&self.set, first);
        Some(first)
    }

    /// End the span [`PassTimer::start`] began.
    pub fn end(&mut self, encoder: &mut wgpu::CommandEncoder, first: u32) {
        encoder.write_timestamp(&self.set, first + 1);
    }

    /// Record the copy of this frame's timestamps to the readback buffer; call last,
    /// before the frame's encoder is finished.
    pub fn resolve(&self, encoder: &mut wgpu::CommandEncoder) {
        let used = self.labels.len() as u32 * 2;
        if used == 0 {
            return;
        }
        encoder.resolve_query_set(&self.set, 0..used, &self.resolve, 0);
        encoder.copy_buffer_to_buffer(
            &self.resolve,
            0,
            &self.readback,
            0,
            used as u64 * wgpu::QUERY_SIZE as u64,
        );
    }

    /// Wait for the frame to finish and return each pass's time, in the order recorded.
    pub fn read(&self, device: &wgpu::Device) -> Result<Vec<PassTime>, RenderError> {
        let used = self.labels.len() as u64 * 2;
        if used == 0 {
            return Ok(Vec::new());
        }
        let ticks: Vec<u64> = crate::readback::read_back(
            device,
            &self.readback,
            used * wgpu::QUERY_SIZE as u64,
            "the timestamps",
            |data| data.chunks_exact(8).map(|b| u64::from_le_bytes(b.try_into().expect("8 bytes"))).collect(),
        )?;
        Ok(self
            .labels
            .iter()
            .zip(ticks.chunks_exact(2))
            // A counter that wrapped or went backwards reads as zero, not as years.
            .map(|(&label, t)| PassTime {
                label,
                ms: t[1].saturating_sub(t[0]) as f64 * self.period_ns / 1e6,
            })
            .collect())
    }
}
