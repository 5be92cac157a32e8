//! Stage 5 in paper mode (`planes_paper.wgsl`): the flip surfaces drawn back to front in the
//! paper's order with its stencil rule (Biri et al. 2006, §5.1.5), additive on front faces and
//! subtractive on back faces, into a float target, so nothing clamps.
//!
//! Γ is evaluated per fragment, at the pixel ray's exact crossing with the plane, so the
//! paper's order and stencil rule are the mode's only approximations, which is what the mode
//! is kept to measure (why not per vertex: docs/architecture.md §8).
//!
//! With [`crate::RenderOptions::work`] two passes before it count each pixel's flip-surface
//! fragments and Γ evaluations (stage 4's on pixels whose stencil is 0, and one per fragment
//! the pass's shader keeps) into a buffer of their own; the pass itself is unchanged.

use crate::GpuContext;
use crate::frame_data::{FLIP_ATTRIBUTES, FlipVertex};
use crate::pipeline::{
    RenderPipelineDesc, bind_group, color_attachment, color_target, compute_pipeline, depth_state,
    entry, pipeline_layout, read_only_depth, render_pipeline, shader, storage, texture,
    vertex_buffer,
};
use crate::scene_pass::{ScenePass, Stream, scene_wgsl};
use crate::target::{BLEND_ADD, FrameTargets, HdrFormat, ReadbackError, read_words};
use crate::timing::{FrameEncoder, PassRecord};

/// The complete WGSL of the paper-mode module.
pub fn paper_wgsl() -> String {
    let mut s = scene_wgsl();
    s.push('\n');
    s.push_str(include_str!("planes_paper.wgsl"));
    s
}

/// The paper's stencil rule (§5.1.5), reference 1, surfaces drawn back to front: a
/// front-facing plane (entering shadow away from the camera) contributes where the count behind
/// it is 1 and a back-facing plane where it is 0 (1 > 0, `Greater`); whether or not its test
/// passed, a front face then decrements the count and a back face increments it, so the
/// stencil follows the shadow count toward the camera. Only surfaces in front of the visible
/// point may count: a fragment failing the stencil test never reaches the depth test (the
/// problem the paper describes in §5.1.5), so `fs_paper` discards hidden fragments itself and
/// the fixed-function depth test is off.
const STENCIL_PAPER: wgpu::StencilState = wgpu::StencilState {
    front: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Equal,
        fail_op: wgpu::StencilOperation::DecrementWrap,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::DecrementWrap,
    },
    back: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Greater,
        fail_op: wgpu::StencilOperation::IncrementWrap,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::IncrementWrap,
    },
    read_mask: 0xff,
    write_mask: 0xff,
};

/// The work counters' buffer for the present targets (2 words per pixel: fragments, Γ
/// evaluations) and its bind groups: the counts, and the counts with the targets' stencil
/// view.
struct PaperWork {
    width: u32,
    height: u32,
    counts: wgpu::Buffer,
    group: wgpu::BindGroup,
    lit_group: wgpu::BindGroup,
}

/// The counting passes, built on the first frame with the work counters on.
struct PaperCounting {
    work_layout: wgpu::BindGroupLayout,
    lit_layout: wgpu::BindGroupLayout,
    /// `fs_paper_count`: the planes' fragments, and those that evaluate Γ.
    fragments: wgpu::RenderPipeline,
    /// `cs_paper_lit_count`: stage 4's Γ evaluations of a light.
    lit_count: wgpu::ComputePipeline,
    work: Option<PaperWork>,
}

/// The paper mode's pipeline, and its counting passes once a frame counted its work.
pub(crate) struct PaperPass {
    module: wgpu::ShaderModule,
    pipeline: wgpu::RenderPipeline,
    counting: Option<PaperCounting>,
}

/// The pass's render pipeline: flip vertices, fragment entry `fs` with `targets` and `depth`
/// (the paper's stencil rule, or none), bind groups `layouts`.
fn planes_pipeline(
    device: &wgpu::Device,
    module: &wgpu::ShaderModule,
    (label, fs): (&str, &str),
    targets: &[Option<wgpu::ColorTargetState>],
    depth: Option<wgpu::DepthStencilState>,
    layouts: &[&wgpu::BindGroupLayout],
) -> wgpu::RenderPipeline {
    render_pipeline(
        device,
        RenderPipelineDesc {
            label,
            module,
            vs: "vs_paper",
            fs: Some(fs),
            buffers: &[vertex_buffer::<FlipVertex>(&FLIP_ATTRIBUTES)],
            targets,
            depth_stencil: depth,
            layouts,
        },
    )
}

impl PaperCounting {
    fn new(device: &wgpu::Device, module: &wgpu::ShaderModule, scene: &ScenePass) -> PaperCounting {
        // The counts alone for the planes' pass, which writes the stencil; the counts and the
        // stencil for the stage-4 count before it.
        let counts = entry(
            0,
            wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE,
            storage(false),
        );
        let stencil = entry(
            1,
            wgpu::ShaderStages::COMPUTE,
            texture(
                wgpu::TextureSampleType::Uint,
                wgpu::TextureViewDimension::D2,
            ),
        );
        let layout = |label, entries: &[wgpu::BindGroupLayoutEntry]| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries,
            })
        };
        let work_layout = layout("paper-mode work counters bind group layout", &[counts]);
        let lit_layout = layout(
            "paper-mode work counters and stencil bind group layout",
            &[counts, stencil],
        );
        let (world, gbuffer) = (&scene.world_layout, &scene.gbuffer_layout);
        // Every rasterized fragment, so no stencil test and no colour.
        let fragments = planes_pipeline(
            device,
            module,
            ("paper: count fragments", "fs_paper_count"),
            &[],
            depth_state(
                scene.depth_format,
                wgpu::CompareFunction::Always,
                false,
                wgpu::StencilState::default(),
            ),
            &[world, gbuffer, &work_layout],
        );
        let layout = pipeline_layout(device, "paper: lit Γ count", &[world, gbuffer, &lit_layout]);
        let lit_count = compute_pipeline(device, &layout, module, "cs_paper_lit_count");
        PaperCounting {
            work_layout,
            lit_layout,
            fragments,
            lit_count,
            work: None,
        }
    }

    /// Makes the work counters for `targets` unless the present ones are theirs.
    fn ensure_work(&mut self, device: &wgpu::Device, targets: &FrameTargets) -> &PaperWork {
        let fits = self
            .work
            .as_ref()
            .is_some_and(|w| w.width == targets.width && w.height == targets.height);
        if !fits {
            let pixels = u64::from(targets.width) * u64::from(targets.height);
            let counts = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("paper-mode work counters"),
                size: (pixels * 8).max(16),
                usage: wgpu::BufferUsages::STORAGE
                    | wgpu::BufferUsages::COPY_DST
                    | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            });
            let group = bind_group(
                device,
                "paper-mode work counters bind group",
                &self.work_layout,
                &[(0, counts.as_entire_binding())],
            );
            let lit_group = bind_group(
                device,
                "paper-mode work counters and stencil bind group",
                &self.lit_layout,
                &[
                    (0, counts.as_entire_binding()),
                    (1, wgpu::BindingResource::TextureView(&targets.stencil_view)),
                ],
            );
            self.work = Some(PaperWork {
                width: targets.width,
                height: targets.height,
                counts,
                group,
                lit_group,
            });
        }
        self.work.as_ref().expect("made above")
    }
}

impl PaperPass {
    /// Compiles the sorted-planes pass for radiance targets of `hdr_format`, after `scene`'s
    /// passes.
    pub(crate) fn new(context: &GpuContext, scene: &ScenePass, hdr_format: HdrFormat) -> PaperPass {
        let device = &context.device;
        let module = shader(
            device,
            "paper shadow planes (planes_paper.wgsl)",
            paper_wgsl(),
        );
        let pipeline = planes_pipeline(
            device,
            &module,
            ("paper: sorted shadow planes", "fs_paper"),
            &[color_target(hdr_format.texture_format(), Some(BLEND_ADD))],
            depth_state(
                scene.depth_format,
                wgpu::CompareFunction::Always,
                false,
                STENCIL_PAPER,
            ),
            &[&scene.world_layout, &scene.gbuffer_layout],
        );
        PaperPass {
            module,
            pipeline,
            counting: None,
        }
    }

    /// Drops the work counters (their bind group holds a view of targets about to be
    /// replaced).
    pub(crate) fn forget_work(&mut self) {
        if let Some(counting) = &mut self.counting {
            counting.work = None;
        }
    }

    /// Clears the work counters of `targets` (made if needed, with the counting pipelines
    /// after `scene`'s passes), before a counted frame.
    pub(crate) fn begin_frame(
        &mut self,
        context: &GpuContext,
        encoder: &mut wgpu::CommandEncoder,
        scene: &ScenePass,
        targets: &FrameTargets,
    ) {
        let device = &context.device;
        let counting = self
            .counting
            .get_or_insert_with(|| PaperCounting::new(device, &self.module, scene));
        let work = counting.ensure_work(device, targets);
        encoder.clear_buffer(&work.counts, 0, None);
    }

    /// Stage 5 of one light (its uniform at `offset`): the triangles of `planes` in the
    /// paper's order (`order`, their vertex indices), with its stencil rule on the light's
    /// shadow-volume count. With `work` (after
    /// [`PaperPass::begin_frame`]) the light's stage-4 Γ evaluations and the planes'
    /// fragments are counted first, by passes of their own.
    pub(crate) fn encode_light(
        &self,
        f: &mut FrameEncoder<'_>,
        offset: &[u32],
        planes: Stream<'_>,
        order: Stream<'_>,
        work: bool,
    ) {
        // Both streams or neither: the indices exist exactly when the vertices do.
        let planes = planes
            .zip(order)
            .map(|((vertices, _), (indices, count))| (vertices, indices, count));
        if work {
            let counting = self
                .counting
                .as_ref()
                .expect("begin_frame made the counters");
            let work = counting
                .work
                .as_ref()
                .expect("begin_frame made the counters");
            let label = "paper: count lit Γ";
            let mut pass = f.encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(label),
                timestamp_writes: None,
            });
            f.log.push(PassRecord::compute(label, &["stencil view"]));
            pass.set_pipeline(&counting.lit_count);
            pass.set_bind_group(0, f.world, offset);
            pass.set_bind_group(1, &f.targets.gbuffer_group, &[]);
            pass.set_bind_group(2, &work.lit_group, &[]);
            pass.dispatch_workgroups(f.targets.width.div_ceil(8), f.targets.height.div_ceil(8), 1);
            drop(pass);
            let label = "paper: count fragments";
            let mut pass = f.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(label),
                color_attachments: &[],
                depth_stencil_attachment: Some(read_only_depth(&f.targets.depth_view)),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            f.log.push(PassRecord::render(label, true, false));
            if let Some((vertices, indices, count)) = planes {
                pass.set_pipeline(&counting.fragments);
                pass.set_bind_group(0, f.world, offset);
                pass.set_bind_group(1, &f.targets.gbuffer_group, &[]);
                pass.set_bind_group(2, &work.group, &[]);
                pass.set_vertex_buffer(0, vertices.slice(..));
                pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..count, 0, 0..1);
            }
        }
        let label = "paper: sorted shadow planes";
        let mut pass = f.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(color_attachment(
                &f.targets.hdr.view,
                wgpu::LoadOp::Load,
            ))],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &f.targets.depth_view,
                depth_ops: None,
                stencil_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                }),
            }),
            timestamp_writes: f.timer.render(5, label),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        f.log.push(PassRecord::render(label, true, true));
        if let Some((vertices, indices, count)) = planes {
            pass.set_bind_group(0, f.world, offset);
            pass.set_bind_group(1, &f.targets.gbuffer_group, &[]);
            pass.set_stencil_reference(1);
            pass.set_vertex_buffer(0, vertices.slice(..));
            pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.set_pipeline(&self.pipeline);
            pass.draw_indexed(0..count, 0, 0..1);
        }
    }

    /// The last counted frame's work counters, per pixel: flip-surface fragments, Γ
    /// evaluations.
    pub(crate) fn read_work(&self, context: &GpuContext) -> Result<Vec<[u32; 2]>, ReadbackError> {
        let work = self
            .counting
            .as_ref()
            .and_then(|c| c.work.as_ref())
            .expect("a counted frame made the counters");
        let pixels = work.width as usize * work.height as usize;
        let words = read_words(context, &work.counts, 2 * pixels)?;
        Ok(words.chunks_exact(2).map(|p| [p[0], p[1]]).collect())
    }
}
