//! Stage 5 in paper mode (`planes_paper.wgsl`): the flip surfaces drawn back to front in the
//! paper's order with its stencil rule (Biri et al. 2006, §5.1.5), additive on front faces and
//! subtractive on back faces, into a float target, so nothing clamps.
//!
//! Γ is evaluated per fragment, at the pixel ray's exact crossing with the plane, so the
//! paper's order and stencil rule are the mode's only approximations, which is what the mode
//! is kept to measure (why not per vertex: docs/architecture.md §8).

use crate::GpuContext;
use crate::frame_data::{FLIP_ATTRIBUTES, FlipVertex};
use crate::pipeline::{
    RenderPipelineDesc, color_attachment, color_target, depth_state, render_pipeline, shader,
    vertex_buffer,
};
use crate::scene_pass::{ScenePass, Stream, scene_wgsl};
use crate::target::{BLEND_ADD, FrameTargets, HdrFormat};
use crate::timing::{PassRecord, PassTimer};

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

/// The paper mode's pipeline.
pub(crate) struct PaperPass {
    pipeline: wgpu::RenderPipeline,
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
        let pipeline = render_pipeline(
            device,
            RenderPipelineDesc {
                label: "paper: sorted shadow planes",
                module: &module,
                vs: "vs_paper",
                fs: Some("fs_paper"),
                buffers: &[vertex_buffer::<FlipVertex>(&FLIP_ATTRIBUTES)],
                targets: &[color_target(hdr_format.texture_format(), Some(BLEND_ADD))],
                depth_stencil: depth_state(
                    scene.depth_format,
                    wgpu::CompareFunction::Always,
                    false,
                    STENCIL_PAPER,
                ),
                layouts: &[&scene.world_layout, &scene.gbuffer_layout],
            },
        );
        PaperPass { pipeline }
    }

    /// Stage 5 of one light (its uniform at `offset`): `planes`, in the paper's order, with
    /// its stencil rule on the light's shadow-volume count.
    pub(crate) fn encode_light(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        timer: &mut PassTimer<'_>,
        targets: &FrameTargets,
        world: &wgpu::BindGroup,
        offset: &[u32],
        planes: Stream<'_>,
    ) -> PassRecord {
        let label = "paper: sorted shadow planes";
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(color_attachment(
                &targets.hdr.view,
                wgpu::LoadOp::Load,
            ))],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth_view,
                depth_ops: None,
                stencil_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Load,
                    store: wgpu::StoreOp::Store,
                }),
            }),
            timestamp_writes: timer.render(5, label),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let Some((buffer, count)) = planes {
            pass.set_bind_group(0, world, offset);
            pass.set_bind_group(1, &targets.gbuffer_group, &[]);
            pass.set_stencil_reference(1);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.set_pipeline(&self.pipeline);
            pass.draw(0..count, 0..1);
        }
        PassRecord::render(label, true, true)
    }
}
