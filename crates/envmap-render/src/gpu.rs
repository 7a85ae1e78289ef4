//! Getting a device: adapter selection for headless use, and device-loss tracking.

use crate::RenderError;
use std::sync::{Arc, Mutex};

/// An adapter, its device and queue, and what happened to them.
pub struct Gpu {
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// The queue.
    pub queue: wgpu::Queue,
    lost: Arc<Mutex<Option<String>>>,
    errors: Arc<Mutex<Vec<String>>>,
}

/// The message for a machine with no usable adapter.
pub const NO_ADAPTER: &str = "no GPU adapter found: install mesa-vulkan-drivers, or use --backend cpu";

impl Gpu {
    /// A device for offscreen rendering, honouring `WGPU_BACKEND` and `WGPU_ADAPTER_NAME`.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn headless() -> Result<Gpu, RenderError> {
        pollster::block_on(Self::headless_async())
    }

    /// As [`Gpu::headless`], for async callers.
    ///
    /// Without `WGPU_BACKEND`, the native APIs (Vulkan, Metal, DX12) are tried first and
    /// GL only if they offer no adapter: probing GL needs a display connection, which a
    /// headless machine lacks (and which prints noise there).
    pub async fn headless_async() -> Result<Gpu, RenderError> {
        let from_env = wgpu::Backends::from_env();
        let tries = match from_env {
            Some(b) => vec![b],
            None => vec![wgpu::Backends::PRIMARY, wgpu::Backends::GL],
        };
        for backends in tries {
            let desc = wgpu::InstanceDescriptor {
                backends,
                ..wgpu::InstanceDescriptor::new_without_display_handle_from_env()
            };
            let instance = wgpu::Instance::new(desc);
            if let Ok(adapter) = wgpu::util::initialize_adapter_from_env_or_default(&instance, None).await {
                // Timestamps where the adapter has them, for `envmap bench`'s time per pass:
                // enabling them costs nothing until a pass asks for one.
                let features = crate::timing::FEATURES & adapter.features();
                let limits = required_limits(&adapter);
                return Self::open(adapter, limits, features).await;
            }
        }
        Err(RenderError::NoAdapter)
    }

    /// Open a device on `adapter` with the limits the renderer needs (WebGL2's, raised to
    /// what the adapter offers for texture size and buffer alignment).
    pub async fn from_adapter(adapter: wgpu::Adapter) -> Result<Gpu, RenderError> {
        let limits = required_limits(&adapter);
        Self::from_adapter_with_limits(adapter, limits).await
    }

    /// Open a device on `adapter` with exactly `limits`.
    pub async fn from_adapter_with_limits(
        adapter: wgpu::Adapter,
        limits: wgpu::Limits,
    ) -> Result<Gpu, RenderError> {
        Self::open(adapter, limits, wgpu::Features::empty()).await
    }

    async fn open(
        adapter: wgpu::Adapter,
        limits: wgpu::Limits,
        features: wgpu::Features,
    ) -> Result<Gpu, RenderError> {
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("envmap"),
                required_features: features,
                required_limits: limits,
                ..Default::default()
            })
            .await
            .map_err(|e| RenderError::RequestDevice(e.to_string()))?;
        let lost = Arc::new(Mutex::new(None));
        let errors = Arc::new(Mutex::new(Vec::new()));
        watch_device(&device, &lost, &errors);
        Ok(Gpu { adapter, device, queue, lost, errors })
    }

    /// Fail with [`RenderError::DeviceLost`] or the first uncaptured GPU error, if any
    /// happened since the last check.
    pub fn check(&self) -> Result<(), RenderError> {
        if let Some(reason) = self.lost.lock().map(|l| l.clone()).unwrap_or(None) {
            return Err(RenderError::DeviceLost(reason));
        }
        let mut errors = self.errors.lock().map_err(|_| RenderError::Gpu("error log poisoned".into()))?;
        if !errors.is_empty() {
            let first = errors.remove(0);
            errors.clear();
            return Err(RenderError::Gpu(first));
        }
        Ok(())
    }

    /// "name (backend, device type)", for reports.
    pub fn describe(&self) -> String {
        describe_adapter(&self.adapter.get_info())
    }

    /// The adapter for a caption: its name without the driver's details, what kind of
    /// device it is and the API ("llvmpipe, a software rasteriser (Vulkan)").
    pub fn in_words(&self) -> String {
        let info = self.adapter.get_info();
        let name = info.name.split(" (").next().unwrap_or(&info.name).trim();
        let name = if name.is_empty() { "WebGPU" } else { name };
        let kind = match info.device_type {
            wgpu::DeviceType::Cpu => "a software rasteriser",
            wgpu::DeviceType::IntegratedGpu => "an integrated GPU",
            wgpu::DeviceType::DiscreteGpu => "a discrete GPU",
            wgpu::DeviceType::VirtualGpu => "a virtual GPU",
            wgpu::DeviceType::Other => "a GPU",
        };
        format!("{name}, {kind} ({:?})", info.backend)
    }
}

/// "name (backend, device type)".
pub fn describe_adapter(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

/// The limits envmap asks for: the WebGL2 baseline, with the adapter's texture size.
pub fn required_limits(adapter: &wgpu::Adapter) -> wgpu::Limits {
    let have = adapter.limits();
    wgpu::Limits::downlevel_webgl2_defaults().using_resolution(have.clone()).using_alignment(have)
}

/// Record device loss and uncaptured errors instead of letting wgpu panic.
pub fn watch_device(
    device: &wgpu::Device,
    lost: &Arc<Mutex<Option<String>>>,
    errors: &Arc<Mutex<Vec<String>>>,
) {
    let lost = lost.clone();
    device.set_device_lost_callback(move |reason, message| {
        if let Ok(mut l) = lost.lock() {
            *l = Some(format!("{reason:?}: {message}"));
        }
    });
    let errors = errors.clone();
    device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| {
        if let Ok(mut v) = errors.lock() {
            v.push(e.to_string().lines().next().unwrap_or("GPU error").to_string());
        }
    }));
}

/// Run `work`, catching the out-of-memory and validation errors it causes on the GPU as
/// an `Err`, so that a failed upload leaves what was there before in place instead of an
/// invalid texture. On native backends the scopes report at once; in the browser they
/// report later, so there an error is caught by the uncaptured-error handler instead.
pub fn catching<T>(
    device: &wgpu::Device,
    what: &str,
    work: impl FnOnce() -> Result<T, RenderError>,
) -> Result<T, RenderError> {
    let oom = device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let invalid = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let result = work();
    let (invalid, oom) = (pop_now(invalid), pop_now(oom));
    let result = result?;
    match oom.or(invalid) {
        Some(e @ wgpu::Error::OutOfMemory { .. }) => {
            Err(RenderError::Gpu(format!("{what}: out of GPU memory ({e}); what was shown before stays")))
        }
        Some(e) => Err(RenderError::Gpu(format!("{what}: {}", e.to_string().lines().next().unwrap_or("")))),
        None => Ok(result),
    }
}

/// The error an error scope caught, if it is known without waiting.
fn pop_now(scope: wgpu::ErrorScopeGuard) -> Option<wgpu::Error> {
    let mut future = std::pin::pin!(scope.pop());
    let mut cx = std::task::Context::from_waker(std::task::Waker::noop());
    match future.as_mut().poll(&mut cx) {
        std::task::Poll::Ready(e) => e,
        std::task::Poll::Pending => None,
    }
}
