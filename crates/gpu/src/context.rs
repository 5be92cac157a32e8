//! The GPU context: a wgpu instance, adapter, device and queue, created with an explicit
//! backend choice and a clear error when no adapter exists.
//!
//! The renderer needs, beyond WebGPU's baseline:
//! * storage buffers and atomics in fragment shaders (the per-pixel crossing lists of the exact
//!   shadow-plane mode), which every native backend has;
//! * `FLOAT32_BLENDABLE`, when the adapter offers it, so that the HDR target can be
//!   `Rgba32Float` (otherwise it is `Rgba16Float`, which is always blendable);
//! * `TIMESTAMP_QUERY` (+ `TIMESTAMP_QUERY_INSIDE_ENCODERS`), when offered, for per-stage
//!   timings (the paper's Table 1). Without it the renderer still works and reports no timings.
//!
//! The no-adapter path is part of the contract: [`GpuContext::new`] returns
//! [`ContextError::NoAdapter`] (never panics), naming the backends that were searched, so that
//! a caller can fall back to the analytic CPU renderer and say so. Tests exercise it by asking
//! for a backend set that has no adapters ([`wgpu::Backends::empty`]).
//!
//! Mesa's lavapipe (Vulkan on the CPU) is the adapter in CI; tests force the Vulkan backend
//! because GL (llvmpipe) lacks `Rgba32Float` blending and depth/stencil readback.

use std::fmt;

/// How to choose the adapter.
#[derive(Clone, Debug)]
pub struct ContextOptions {
    /// Backends to search, default: the `WGPU_BACKEND` environment variable when set, otherwise
    /// every native backend wgpu was built with.
    pub backends: wgpu::Backends,
    /// Power preference passed to wgpu, default `HighPerformance` (a discrete GPU when present).
    pub power_preference: wgpu::PowerPreference,
    /// Ask for wgpu's fallback (software) adapter only, default `false`.
    pub force_fallback_adapter: bool,
}

impl Default for ContextOptions {
    fn default() -> Self {
        Self {
            backends: wgpu::Backends::from_env().unwrap_or(wgpu::Backends::PRIMARY),
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
        }
    }
}

impl ContextOptions {
    /// Vulkan only: the backend the tests use (lavapipe in CI).
    pub fn vulkan() -> Self {
        Self {
            backends: wgpu::Backends::VULKAN,
            ..Self::default()
        }
    }
}

/// Why no GPU context could be made.
#[derive(Debug, thiserror::Error)]
pub enum ContextError {
    /// No adapter exists on any of the searched backends (no GPU, no driver, or a backend set
    /// with no adapters). The CPU renderer is the fallback.
    #[error(
        "no GPU adapter found on backends {backends} ({reason}); install a Vulkan driver \
         (for example Mesa's lavapipe, Debian package mesa-vulkan-drivers) or use the CPU renderer"
    )]
    NoAdapter {
        /// The backends that were searched, as wgpu names them.
        backends: String,
        /// wgpu's own explanation.
        reason: String,
    },
    /// An adapter exists but refused to create a device with the features the renderer needs.
    #[error("GPU adapter '{adapter}' could not create a device: {source}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// wgpu's error.
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// The adapter lacks something the renderer cannot do without.
    #[error("GPU adapter '{adapter}' is unsuitable: {missing}")]
    Unsuitable {
        /// The adapter's name.
        adapter: String,
        /// What is missing.
        missing: String,
    },
}

/// An open GPU: instance, adapter, device, queue, and what the renderer may use on it.
pub struct GpuContext {
    /// The wgpu instance (also used to create window surfaces).
    pub instance: wgpu::Instance,
    /// The chosen adapter.
    pub adapter: wgpu::Adapter,
    /// The logical device.
    pub device: wgpu::Device,
    /// The device's queue.
    pub queue: wgpu::Queue,
    /// The adapter's description (name, backend, driver).
    pub info: wgpu::AdapterInfo,
    /// Whether `Rgba32Float` render targets can be blended (the `FLOAT32_BLENDABLE` feature).
    pub float32_blendable: bool,
    /// Whether timestamp queries can be written between passes in a command encoder.
    pub timestamps: bool,
}

impl fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("GpuContext")
            .field("adapter", &self.info.name)
            .field("backend", &self.info.backend)
            .field("float32_blendable", &self.float32_blendable)
            .field("timestamps", &self.timestamps)
            .finish()
    }
}

impl GpuContext {
    /// Opens the best adapter on `options.backends`, or says why there is none.
    pub fn new(options: &ContextOptions) -> Result<Self, ContextError> {
        pollster::block_on(Self::new_async(options))
    }

    /// Async form of [`GpuContext::new`], for callers that already run an executor.
    pub async fn new_async(options: &ContextOptions) -> Result<Self, ContextError> {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
        descriptor.backends = options.backends;
        let instance = wgpu::Instance::new(descriptor);
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: options.power_preference,
                force_fallback_adapter: options.force_fallback_adapter,
                compatible_surface: None,
                apply_limit_buckets: false,
            })
            .await
            .map_err(|err| ContextError::NoAdapter {
                backends: backend_names(options.backends),
                reason: err.to_string(),
            })?;
        Self::from_adapter(instance, adapter).await
    }

    /// Opens the best adapter on `options.backends` that can present to `surface`, for a
    /// window. `instance` must be the one `surface` was created from (make it with
    /// [`instance_for_display`] so that backends that need the window system's display, GL
    /// on Wayland, get it). Fails like [`GpuContext::new`] when no adapter exists, and with
    /// [`ContextError::NoAdapter`] naming the surface when adapters exist but none can
    /// present to it.
    pub fn for_surface(
        instance: wgpu::Instance,
        surface: &wgpu::Surface<'_>,
        options: &ContextOptions,
    ) -> Result<Self, ContextError> {
        pollster::block_on(Self::for_surface_async(instance, surface, options))
    }

    /// Async form of [`GpuContext::for_surface`].
    pub async fn for_surface_async(
        instance: wgpu::Instance,
        surface: &wgpu::Surface<'_>,
        options: &ContextOptions,
    ) -> Result<Self, ContextError> {
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: options.power_preference,
                force_fallback_adapter: options.force_fallback_adapter,
                compatible_surface: Some(surface),
                apply_limit_buckets: false,
            })
            .await
            .map_err(|err| ContextError::NoAdapter {
                backends: backend_names(options.backends),
                reason: format!("none that can present to the window: {err}"),
            })?;
        Self::from_adapter(instance, adapter).await
    }

    /// Opens a device on an adapter chosen by the caller (for example one compatible with a
    /// window surface).
    pub async fn from_adapter(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
    ) -> Result<Self, ContextError> {
        let info = adapter.get_info();
        let offered = adapter.features();
        check_downlevel(&adapter)?;
        let wanted = wgpu::Features::FLOAT32_BLENDABLE
            | wgpu::Features::DEPTH32FLOAT_STENCIL8
            | wgpu::Features::TIMESTAMP_QUERY
            | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS;
        let required_features = offered & wanted;
        let adapter_limits = adapter.limits();
        let required_limits = wgpu::Limits {
            max_storage_buffer_binding_size: adapter_limits.max_storage_buffer_binding_size,
            max_buffer_size: adapter_limits.max_buffer_size,
            max_storage_buffers_per_shader_stage: adapter_limits
                .max_storage_buffers_per_shader_stage,
            max_texture_dimension_2d: adapter_limits.max_texture_dimension_2d,
            ..wgpu::Limits::default().using_resolution(adapter_limits.clone())
        };
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("crepuscular device"),
                required_features,
                required_limits,
                ..Default::default()
            })
            .await
            .map_err(|source| ContextError::RequestDevice {
                adapter: info.name.clone(),
                source,
            })?;
        Self::from_device(instance, adapter, device, queue)
    }

    /// Wraps a device the caller already opened, an engine's own, so that the renderer draws
    /// with it. What the renderer uses comes from the features the device was created with:
    /// `FLOAT32_BLENDABLE` for Rgba32Float targets (else Rgba16Float),
    /// `DEPTH32FLOAT_STENCIL8` (else Depth24PlusStencil8) and `TIMESTAMP_QUERY` with
    /// `TIMESTAMP_QUERY_INSIDE_ENCODERS` for GPU stage timings (else CPU-clock timings).
    /// wgpu's default limits are enough for images up to about 5792 × 5792 (the crossing-list
    /// heads, 4 bytes a pixel, are bound whole; larger images get
    /// [`crate::RenderError::TooLarge`]); the crossing-list pool is sized to the device's
    /// `max_storage_buffer_binding_size`. Fails with [`ContextError::Unsuitable`] when the
    /// adapter cannot write storage buffers from fragment shaders.
    pub fn from_device(
        instance: wgpu::Instance,
        adapter: wgpu::Adapter,
        device: wgpu::Device,
        queue: wgpu::Queue,
    ) -> Result<Self, ContextError> {
        let info = adapter.get_info();
        check_downlevel(&adapter)?;
        let features = device.features();
        Ok(Self {
            float32_blendable: features.contains(wgpu::Features::FLOAT32_BLENDABLE),
            timestamps: features.contains(
                wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TIMESTAMP_QUERY_INSIDE_ENCODERS,
            ),
            instance,
            adapter,
            device,
            queue,
            info,
        })
    }

    /// "name (backend, driver)" for reports.
    pub fn adapter_description(&self) -> String {
        let driver = [self.info.driver.as_str(), self.info.driver_info.as_str()]
            .iter()
            .filter(|s| !s.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join(" ");
        if driver.is_empty() {
            format!("{} ({:?})", self.info.name, self.info.backend)
        } else {
            format!("{} ({:?}, {driver})", self.info.name, self.info.backend)
        }
    }

    /// Blocks until all submitted work is done.
    pub fn wait_idle(&self) {
        // An error here means the device was lost; the next submission reports it.
        let _ = self.device.poll(wgpu::PollType::wait_indefinitely());
    }
}

/// What the renderer cannot do without: fragment shaders that write storage buffers (the
/// exact mode's per-pixel crossing lists and the frame counters).
fn check_downlevel(adapter: &wgpu::Adapter) -> Result<(), ContextError> {
    let flags = adapter.get_downlevel_capabilities().flags;
    if flags.contains(wgpu::DownlevelFlags::FRAGMENT_WRITABLE_STORAGE) {
        Ok(())
    } else {
        Err(ContextError::Unsuitable {
            adapter: adapter.get_info().name,
            missing: "writable storage buffers in fragment shaders".into(),
        })
    }
}

/// A wgpu instance on `options.backends` connected to a window system's `display` (for
/// winit, its `OwnedDisplayHandle`), from which window surfaces are created and then
/// [`GpuContext::for_surface`] opens an adapter that can present to them. Vulkan, Metal and
/// DX12 ignore the display; GL needs it to present (on Wayland especially).
pub fn instance_for_display(
    options: &ContextOptions,
    display: Box<dyn wgpu::wgt::WgpuHasDisplayHandle>,
) -> wgpu::Instance {
    let mut descriptor = wgpu::InstanceDescriptor::new_with_display_handle(display);
    descriptor.backends = options.backends;
    wgpu::Instance::new(descriptor)
}

/// The GPU-test policy of this project: a Vulkan context, or `None` with a visible message when
/// there is no adapter and the `CI` environment variable is unset. With `CI` set, a missing
/// adapter is a failure (CI installs lavapipe), so this panics with the reason.
pub fn test_context() -> Option<GpuContext> {
    match GpuContext::new(&ContextOptions::vulkan()) {
        Ok(context) => Some(context),
        Err(err) if std::env::var_os("CI").is_none() => {
            eprintln!("SKIPPED (no GPU adapter and CI is unset): {err}");
            None
        }
        Err(err) => panic!("CI is set, so GPU tests must run, but: {err}"),
    }
}

/// wgpu's names for a backend set, "none" for the empty set.
fn backend_names(backends: wgpu::Backends) -> String {
    if backends.is_empty() {
        return "none".into();
    }
    let names: Vec<&str> = [
        (wgpu::Backends::VULKAN, "vulkan"),
        (wgpu::Backends::METAL, "metal"),
        (wgpu::Backends::DX12, "dx12"),
        (wgpu::Backends::GL, "gl"),
        (wgpu::Backends::BROWSER_WEBGPU, "webgpu"),
    ]
    .iter()
    .filter(|(flag, _)| backends.contains(*flag))
    .map(|(_, name)| *name)
    .collect();
    names.join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn empty_backend_set_is_a_clear_error_not_a_panic() {
        let options = ContextOptions {
            backends: wgpu::Backends::empty(),
            ..ContextOptions::default()
        };
        let err = GpuContext::new(&options).expect_err("no backend cannot give an adapter");
        assert!(matches!(err, ContextError::NoAdapter { .. }), "{err}");
        let message = err.to_string();
        assert!(message.contains("no GPU adapter"), "{message}");
        assert!(message.contains("none"), "{message}");
    }

    #[test]
    fn vulkan_context_opens_with_what_the_renderer_needs() {
        let Some(context) = test_context() else {
            return;
        };
        // Rgba16Float is always blendable; the renderer only needs to know about Rgba32Float.
        let description = context.adapter_description();
        assert!(!description.is_empty());
        assert_eq!(context.info.backend, wgpu::Backend::Vulkan, "{description}");
        eprintln!(
            "adapter: {description}, float32_blendable: {}, timestamps: {}",
            context.float32_blendable, context.timestamps
        );
    }

    #[test]
    fn backend_names_lists_each_flag() {
        assert_eq!(
            backend_names(wgpu::Backends::VULKAN | wgpu::Backends::GL),
            "vulkan,gl"
        );
    }
}
