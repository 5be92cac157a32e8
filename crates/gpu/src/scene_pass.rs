//! The scene passes, stages 3 and 4 (`passes.wgsl`): the depth pre-pass into the G-buffer,
//! the ambient fog, and per light the z-fail stencil shadow volumes, Blinn–Phong where the
//! stencil is 0 and Γ(O→P) where it is 0.
//!
//! They also own the layouts of the two bind groups the later passes read the frame through
//! (the groups are made in `buffers.rs` and `target.rs`): the world group (frame uniform, media, lights, materials, the per-light uniform at a dynamic
//! offset) and the G-buffer group.
//!
//! The stencil counts a light's shadow volume at each visible point (docs/architecture.md §5):
//! side quads and front caps drawn with the depth test change it where they are behind P
//! (z-fail), and the back caps at infinity, behind every surface, always do. So the count is
//! right with the camera inside a volume, and for background pixels.

use crate::GpuContext;
use crate::frame_data::{OBJECT_ATTRIBUTES, ObjectVertex, POSITION_ATTRIBUTES};
use crate::gamma;
use crate::pipeline::{
    RenderPipelineDesc, color_attachment, color_target, depth_state, entry, read_only_depth,
    render_pipeline, shader, storage, texture, uniform, vertex_buffer,
};
use crate::target::{BLEND_ADD, HdrFormat};
use crate::timing::{FrameEncoder, PassRecord};

/// A vertex stream to draw: its buffer and vertex count, none when the stream is empty.
pub(crate) type Stream<'a> = Option<(&'a wgpu::Buffer, u32)>;

/// Stencil state of the z-fail shadow-volume faces drawn with the depth test (side quads and
/// front caps): back faces increment and front faces decrement where the depth test fails
/// (the face is behind the visible point).
const STENCIL_ZFAIL: wgpu::StencilState = wgpu::StencilState {
    front: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Always,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::DecrementWrap,
        pass_op: wgpu::StencilOperation::Keep,
    },
    back: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Always,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::IncrementWrap,
        pass_op: wgpu::StencilOperation::Keep,
    },
    read_mask: 0xff,
    write_mask: 0xff,
};

/// Stencil state of the back caps at infinity, drawn with depth compare `Always`: they lie
/// behind every surface, so they always count as failing the depth test.
const STENCIL_DARK_CAP: wgpu::StencilState = wgpu::StencilState {
    front: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Always,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::DecrementWrap,
    },
    back: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Always,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::IncrementWrap,
    },
    read_mask: 0xff,
    write_mask: 0xff,
};

/// Stencil test "count = 0" (lit), no writes: reference 0.
const STENCIL_LIT: wgpu::StencilState = wgpu::StencilState {
    front: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Equal,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::Keep,
    },
    back: wgpu::StencilFaceState {
        compare: wgpu::CompareFunction::Equal,
        fail_op: wgpu::StencilOperation::Keep,
        depth_fail_op: wgpu::StencilOperation::Keep,
        pass_op: wgpu::StencilOperation::Keep,
    },
    read_mask: 0xff,
    write_mask: 0,
};

/// Reversed-Z (depth = near / distance, 0 at infinity): "in front of" is `Greater`, strictly, so
/// a caster's front cap, which rasterizes to exactly its surface's depth, counts as behind it.
const DEPTH_IN_FRONT: wgpu::CompareFunction = wgpu::CompareFunction::Greater;

/// The complete WGSL of the scene module (the Γ library, world.wgsl, passes.wgsl), which the
/// shadow-plane modules extend.
pub fn scene_wgsl() -> String {
    let mut s = gamma::library_wgsl();
    s.push('\n');
    s.push_str(include_str!("world.wgsl"));
    s.push('\n');
    s.push_str(include_str!("passes.wgsl"));
    s
}

/// The scene passes' layouts and pipelines.
pub(crate) struct ScenePass {
    /// The world bind group's layout (group 0 of every pass of the frame but the march
    /// mode's shadow maps).
    pub world_layout: wgpu::BindGroupLayout,
    /// The G-buffer bind group's layout (group 1 of the full-screen, shadow-plane and compute
    /// passes).
    pub gbuffer_layout: wgpu::BindGroupLayout,
    /// The depth-stencil format: `Depth32FloatStencil8` where the device has it.
    pub depth_format: wgpu::TextureFormat,
    prepass: wgpu::RenderPipeline,
    fog: wgpu::RenderPipeline,
    volume: wgpu::RenderPipeline,
    dark_cap: wgpu::RenderPipeline,
    surface_light: wgpu::RenderPipeline,
    lit_gamma: wgpu::RenderPipeline,
}

/// Visibility of the world group's read-only bindings: every stage of every pass.
const EVERY_STAGE: wgpu::ShaderStages =
    wgpu::ShaderStages::VERTEX_FRAGMENT.union(wgpu::ShaderStages::COMPUTE);

impl ScenePass {
    /// Compiles the scene passes for radiance targets of `hdr_format`.
    pub(crate) fn new(context: &GpuContext, hdr_format: HdrFormat) -> ScenePass {
        let device = &context.device;
        let world_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("world bind group layout"),
            entries: &[
                entry(0, EVERY_STAGE, uniform(false)),
                entry(1, EVERY_STAGE, storage(true)),
                entry(2, EVERY_STAGE, storage(true)),
                entry(3, EVERY_STAGE, storage(true)),
                entry(4, EVERY_STAGE, uniform(true)),
            ],
        });
        let float = texture(
            wgpu::TextureSampleType::Float { filterable: false },
            wgpu::TextureViewDimension::D2,
        );
        let read = wgpu::ShaderStages::FRAGMENT | wgpu::ShaderStages::COMPUTE;
        let gbuffer_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gbuffer bind group layout"),
            entries: &[entry(0, read, float), entry(1, read, float)],
        });
        let depth_format = if device
            .features()
            .contains(wgpu::Features::DEPTH32FLOAT_STENCIL8)
        {
            wgpu::TextureFormat::Depth32FloatStencil8
        } else {
            wgpu::TextureFormat::Depth24PlusStencil8
        };
        let module = shader(device, "scene passes (passes.wgsl)", scene_wgsl());
        let objects = [vertex_buffer::<ObjectVertex>(&OBJECT_ATTRIBUTES)];
        let positions = [vertex_buffer::<[f32; 4]>(&POSITION_ATTRIBUTES)];
        let hdr = hdr_format.texture_format();
        let gbuffer = wgpu::TextureFormat::Rgba32Float;
        let gbuffer_targets = [color_target(gbuffer, None), color_target(gbuffer, None)];
        let fog_target = [color_target(hdr, None)];
        let add = [color_target(hdr, Some(BLEND_ADD))];
        let none = wgpu::StencilState::default();
        let world = [&world_layout];
        let world_gbuffer = [&world_layout, &gbuffer_layout];
        let depth = |compare, write, stencil| depth_state(depth_format, compare, write, stencil);
        let always = wgpu::CompareFunction::Always;
        let fullscreen = |label, fs, targets, stencil| {
            render_pipeline(
                device,
                RenderPipelineDesc {
                    label,
                    module: &module,
                    vs: "vs_fullscreen",
                    fs: Some(fs),
                    buffers: &[],
                    targets,
                    depth_stencil: depth(always, false, stencil),
                    layouts: &world_gbuffer,
                },
            )
        };
        let volume = |label, compare, stencil| {
            render_pipeline(
                device,
                RenderPipelineDesc {
                    label,
                    module: &module,
                    vs: "vs_volume",
                    fs: None,
                    buffers: &positions,
                    targets: &[],
                    depth_stencil: depth(compare, false, stencil),
                    layouts: &world,
                },
            )
        };
        ScenePass {
            prepass: render_pipeline(
                device,
                RenderPipelineDesc {
                    label: "depth pre-pass / gbuffer",
                    module: &module,
                    vs: "vs_object",
                    fs: Some("fs_gbuffer"),
                    buffers: &objects,
                    targets: &gbuffer_targets,
                    depth_stencil: depth(DEPTH_IN_FRONT, true, none.clone()),
                    layouts: &world,
                },
            ),
            fog: fullscreen("ambient fog", "fs_fog", &fog_target, none.clone()),
            volume: volume(
                "shadow volume z-fail (sides, front caps)",
                DEPTH_IN_FRONT,
                STENCIL_ZFAIL,
            ),
            dark_cap: volume(
                "shadow volume back caps at infinity",
                always,
                STENCIL_DARK_CAP,
            ),
            surface_light: fullscreen(
                "blinn-phong on lit surfaces",
                "fs_surface_light",
                &add,
                STENCIL_LIT,
            ),
            lit_gamma: fullscreen("gamma on lit surfaces", "fs_lit_gamma", &add, STENCIL_LIT),
            world_layout,
            gbuffer_layout,
            depth_format,
        }
    }

    /// Stage 3: the depth pre-pass, drawing `objects` into the G-buffer and the depth buffer
    /// (cleared to infinity), and clearing the stencil unless `stencil` is off (the modes
    /// without stencil volumes leave that aspect untouched).
    pub(crate) fn encode_prepass(
        &self,
        f: &mut FrameEncoder<'_>,
        objects: Stream<'_>,
        stencil: bool,
    ) {
        let label = "depth pre-pass";
        // Background pixels: distance −1 (gbuffer position w), normal and material 0.
        let background = wgpu::Color {
            r: 0.0,
            g: 0.0,
            b: 0.0,
            a: -1.0,
        };
        let mut pass = f.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[
                Some(color_attachment(
                    &f.targets.gbuffer_position,
                    wgpu::LoadOp::Clear(background),
                )),
                Some(color_attachment(
                    &f.targets.gbuffer_normal,
                    wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                )),
            ],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &f.targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: stencil.then_some(wgpu::Operations {
                    load: wgpu::LoadOp::Clear(0),
                    store: wgpu::StoreOp::Store,
                }),
            }),
            timestamp_writes: f.timer.render(3, label),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        if let Some((buffer, count)) = objects {
            pass.set_pipeline(&self.prepass);
            pass.set_bind_group(0, f.world, &[0]);
            pass.set_vertex_buffer(0, buffer.slice(..));
            pass.draw(0..count, 0..1);
        }
        drop(pass);
        f.log.push(PassRecord::render(label, true, stencil));
    }

    /// Stage 3: the ambient fog, clearing the radiance target.
    pub(crate) fn encode_fog(&self, f: &mut FrameEncoder<'_>) {
        let label = "ambient fog";
        let mut pass = f.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(color_attachment(
                &f.targets.hdr.view,
                wgpu::LoadOp::Clear(wgpu::Color::BLACK),
            ))],
            depth_stencil_attachment: Some(read_only_depth(&f.targets.depth_view)),
            timestamp_writes: f.timer.render(3, label),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_pipeline(&self.fog);
        pass.set_bind_group(0, f.world, &[0]);
        pass.set_bind_group(1, &f.targets.gbuffer_group, &[]);
        pass.draw(0..3, 0..1);
        drop(pass);
        f.log.push(PassRecord::render(label, true, false));
    }

    /// Stages 3–4 of one light (its uniform at `offset`): the stencil shadow volume of
    /// `volume` (sides and front caps) and `dark_caps`, then Blinn–Phong and Γ(O→P) where
    /// the count is 0.
    pub(crate) fn encode_light(
        &self,
        f: &mut FrameEncoder<'_>,
        offset: &[u32],
        volume: Stream<'_>,
        dark_caps: Stream<'_>,
    ) {
        {
            let label = "shadow volumes";
            let mut pass = f.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(label),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &f.targets.depth_view,
                    depth_ops: None,
                    stencil_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(0),
                        store: wgpu::StoreOp::Store,
                    }),
                }),
                timestamp_writes: f.timer.render(3, label),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            f.log.push(PassRecord::render(label, true, true));
            pass.set_bind_group(0, f.world, offset);
            for (pipeline, stream) in [(&self.volume, volume), (&self.dark_cap, dark_caps)] {
                if let Some((buffer, count)) = stream {
                    pass.set_pipeline(pipeline);
                    pass.set_vertex_buffer(0, buffer.slice(..));
                    pass.draw(0..count, 0..1);
                }
            }
        }
        for (stage, label, pipeline) in [
            (3, "blinn-phong", &self.surface_light),
            (4, "gamma on lit surfaces", &self.lit_gamma),
        ] {
            let mut pass = f.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(label),
                color_attachments: &[Some(color_attachment(
                    &f.targets.hdr.view,
                    wgpu::LoadOp::Load,
                ))],
                depth_stencil_attachment: Some(read_only_depth(&f.targets.depth_view)),
                timestamp_writes: f.timer.render(stage, label),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(pipeline);
            pass.set_bind_group(0, f.world, offset);
            pass.set_bind_group(1, &f.targets.gbuffer_group, &[]);
            pass.set_stencil_reference(0);
            pass.draw(0..3, 0..1);
            f.log.push(PassRecord::render(label, true, true));
        }
    }
}
