//! Per-stage timings of a frame: the stage names, GPU timestamp queries handed out one pair
//! per pass, and what each pass used.
//!
//! Stages 1–2 run on the CPU and are timed with its clock; stages 3–5 are GPU passes, timed
//! with timestamp queries where the adapter has them (`TIMESTAMP_QUERY`) and summed per
//! stage. Without timestamps a frame has stage times for 1–2 only.

use crate::GpuContext;
use crate::frame_data::CpuStageTimes;
use crate::target::{FrameTargets, ReadbackError, read_buffer};

/// The paper's stage names (its Table 1), in stage order 1–5.
pub const STAGE_NAMES: [&str; 5] = [
    "silhouettes",
    "shadow planes",
    "scene",
    "lit surfaces",
    "shadow-plane contributions",
];

/// Largest number of timestamp queries per frame (2 per timed pass).
const MAX_QUERIES: u32 = 4096;

/// One timed stage of a frame.
#[derive(Clone, Debug, PartialEq)]
pub struct StageTime {
    /// The paper's stage number (1–5).
    pub stage: u32,
    /// Its name.
    pub name: &'static str,
    /// Milliseconds.
    pub ms: f64,
    /// Which clock measured it: "cpu" or "gpu".
    pub clock: &'static str,
}

/// One timed GPU pass.
#[derive(Clone, Debug, PartialEq)]
pub struct PassTime {
    /// The paper's stage (3–5) it belongs to.
    pub stage: u32,
    /// The pass's label.
    pub label: &'static str,
    /// Milliseconds (GPU timestamps).
    pub ms: f64,
}

/// What one GPU pass of a frame used: enough to check what a mode does not use (compute
/// mode: no stencil, no crossing lists).
#[derive(Clone, Debug, PartialEq)]
pub struct PassRecord {
    /// The pass's label.
    pub label: &'static str,
    /// A compute pass (else a render pass).
    pub compute: bool,
    /// A depth attachment.
    pub depth: bool,
    /// A stencil aspect that the pass clears, writes or tests.
    pub stencil: bool,
    /// The labels of the buffers and storage textures it binds beyond the world and G-buffer
    /// groups.
    pub resources: Vec<&'static str>,
}

impl PassRecord {
    /// A render pass binding nothing beyond the world and G-buffer groups.
    pub(crate) fn render(label: &'static str, depth: bool, stencil: bool) -> PassRecord {
        PassRecord {
            label,
            compute: false,
            depth,
            stencil,
            resources: Vec::new(),
        }
    }

    /// A compute pass binding `resources`.
    pub(crate) fn compute(label: &'static str, resources: &[&'static str]) -> PassRecord {
        PassRecord {
            label,
            compute: true,
            depth: false,
            stencil: false,
            resources: resources.to_vec(),
        }
    }
}

/// The timestamp query set of a renderer and the buffers its results are read through.
pub(crate) struct Timestamps {
    set: wgpu::QuerySet,
    resolve: wgpu::Buffer,
    staging: wgpu::Buffer,
    /// Nanoseconds per tick.
    period: f32,
}

impl Timestamps {
    /// The query set, when the context has timestamp queries.
    pub(crate) fn new(context: &GpuContext) -> Option<Timestamps> {
        if !context.timestamps {
            return None;
        }
        let device = &context.device;
        let set = device.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("stage timestamps"),
            ty: wgpu::QueryType::Timestamp,
            count: MAX_QUERIES,
        });
        let buffer = |label: &str, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: u64::from(MAX_QUERIES) * 8,
                usage,
                mapped_at_creation: false,
            })
        };
        Some(Timestamps {
            set,
            resolve: buffer(
                "timestamp resolve buffer",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            staging: buffer(
                "timestamp staging buffer",
                wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            ),
            period: context.queue.get_timestamp_period(),
        })
    }
}

/// One timed pass's (stage, label, milliseconds).
pub(crate) type PassTiming = (u32, &'static str, f64);

/// Resolves the timestamps `timer` handed out, submits `encoder` and waits for the frame;
/// returns each timed pass's (stage, label, ms), in pass order.
pub(crate) fn submit_and_wait(
    context: &GpuContext,
    timestamps: Option<&Timestamps>,
    mut encoder: wgpu::CommandEncoder,
    timer: PassTimer<'_>,
) -> Result<Vec<PassTiming>, ReadbackError> {
    let used = timer.used();
    let timed = timestamps.filter(|_| used > 0);
    if let Some(t) = timed {
        encoder.resolve_query_set(&t.set, 0..used, &t.resolve, 0);
        encoder.copy_buffer_to_buffer(&t.resolve, 0, &t.staging, 0, u64::from(used) * 8);
    }
    context.queue.submit([encoder.finish()]);
    let mut out = Vec::new();
    if let Some(t) = timed {
        let bytes = read_buffer(context, &t.staging)?;
        let ticks: &[u64] = bytemuck::cast_slice(&bytes);
        for (i, &(stage, label)) in timer.stages.iter().enumerate() {
            let (a, b) = (ticks[2 * i], ticks[2 * i + 1]);
            let ns = b.saturating_sub(a) as f64 * f64::from(t.period);
            out.push((stage, label, ns * 1e-6));
        }
    } else {
        context.wait_idle();
    }
    Ok(out)
}

/// What every pass of a frame records into: the command encoder, the timestamp queries, the
/// log of what each pass used, and the frame's targets and world bind group.
pub(crate) struct FrameEncoder<'a> {
    /// The frame's command encoder.
    pub(crate) encoder: wgpu::CommandEncoder,
    /// The timestamp-query pairs of the timed passes.
    pub(crate) timer: PassTimer<'a>,
    /// One record per pass, in pass order.
    pub(crate) log: Vec<PassRecord>,
    /// The radiance target, the G-buffer and the depth-stencil buffer.
    pub(crate) targets: &'a FrameTargets,
    /// The world bind group (frame uniform, lights, media).
    pub(crate) world: &'a wgpu::BindGroup,
}

/// Hands out timestamp-query pairs, one per timed pass, and remembers each pass's stage.
pub(crate) struct PassTimer<'a> {
    set: Option<&'a wgpu::QuerySet>,
    stages: Vec<(u32, &'static str)>,
}

/// The query pair of one pass.
pub(crate) struct PassWrites<'a> {
    set: &'a wgpu::QuerySet,
    index: u32,
}

impl<'a> PassWrites<'a> {
    /// As a render pass's timestamp writes.
    pub(crate) fn writes(&self) -> wgpu::RenderPassTimestampWrites<'a> {
        wgpu::RenderPassTimestampWrites {
            query_set: self.set,
            beginning_of_pass_write_index: Some(self.index),
            end_of_pass_write_index: Some(self.index + 1),
        }
    }

    /// As a compute pass's timestamp writes.
    pub(crate) fn compute_writes(&self) -> wgpu::ComputePassTimestampWrites<'a> {
        wgpu::ComputePassTimestampWrites {
            query_set: self.set,
            beginning_of_pass_write_index: Some(self.index),
            end_of_pass_write_index: Some(self.index + 1),
        }
    }
}

impl<'a> PassTimer<'a> {
    /// A timer handing out pairs of `timestamps`' set, or nothing without timestamps.
    pub(crate) fn new(timestamps: Option<&'a Timestamps>) -> Self {
        PassTimer {
            set: timestamps.map(|t| &t.set),
            stages: Vec::new(),
        }
    }

    /// The query pair of the next pass, of `stage`, or none (no timestamps, or the set is
    /// used up).
    pub(crate) fn next(&mut self, stage: u32, label: &'static str) -> Option<PassWrites<'a>> {
        let set = self.set?;
        let index = 2 * self.stages.len() as u32;
        if index + 2 > MAX_QUERIES {
            return None;
        }
        self.stages.push((stage, label));
        Some(PassWrites { set, index })
    }

    /// A render pass's timestamp writes for the next pass.
    pub(crate) fn render(
        &mut self,
        stage: u32,
        label: &'static str,
    ) -> Option<wgpu::RenderPassTimestampWrites<'a>> {
        self.next(stage, label).map(|w| w.writes())
    }

    fn used(&self) -> u32 {
        2 * self.stages.len() as u32
    }
}

/// Stage times of a frame: CPU stages 1–2, then the GPU passes summed per stage.
pub(crate) fn stage_times(cpu: CpuStageTimes, gpu: &[PassTiming]) -> Vec<StageTime> {
    let mut out = vec![
        StageTime {
            stage: 1,
            name: STAGE_NAMES[0],
            ms: cpu.silhouettes * 1e3,
            clock: "cpu",
        },
        StageTime {
            stage: 2,
            name: STAGE_NAMES[1],
            ms: cpu.planes * 1e3,
            clock: "cpu",
        },
    ];
    if !gpu.is_empty() {
        for stage in 3..=5u32 {
            let ms = gpu
                .iter()
                .filter(|(s, _, _)| *s == stage)
                .map(|(_, _, ms)| ms)
                .sum();
            out.push(StageTime {
                stage,
                name: STAGE_NAMES[stage as usize - 1],
                ms,
                clock: "gpu",
            });
        }
    }
    out
}
