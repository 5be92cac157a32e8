//! Stage 5 in exact mode (`planes_exact.wgsl`): every crossing of a pixel's view ray with a
//! flip surface in front of the visible point is appended to a per-pixel linked list (a node
//! pool and an atomic counter); a full-screen resolve sorts each pixel's crossings and walks
//! the shadow count from P's stencil state toward the camera, adding +Γ(O→X) where a lit
//! segment ends and −Γ(O→X) where one starts: exact in 3D, and order-independent
//! (docs/math.md §5).
//!
//! The resolve holds up to [`crate::border::MAX_PIXEL_CROSSINGS`] crossings per pixel; the
//! node pool is sized in nodes per pixel. The renderer doubles it after a frame that
//! overflowed it, and [`crate::Renderer::render_complete`] renders that frame again.

use crate::GpuContext;
use crate::frame_data::{FLIP_ATTRIBUTES, FlipVertex};
use crate::pipeline::{
    RenderPipelineDesc, bind_group, color_attachment, color_target, depth_state, entry,
    read_only_depth, render_pipeline, shader, storage, texture, vertex_buffer,
};
use crate::scene_pass::{ScenePass, Stream, scene_wgsl};
use crate::target::{BLEND_ADD, FrameTargets, HdrFormat, ReadbackError, read_words};
use crate::timing::{FrameEncoder, PassRecord};

/// The complete WGSL of the exact-mode module.
pub fn exact_wgsl() -> String {
    let mut s = scene_wgsl();
    s.push('\n');
    s.push_str(include_str!("planes_exact.wgsl"));
    s
}

/// The buffers both exact-mode passes bind, by label (checked by the compute mode's tests,
/// which must use none of them).
const LIST_RESOURCES: [&str; 3] = [
    "crossing-list heads",
    "crossing-list nodes",
    "crossing-list counters",
];

/// What the lists counted in a frame.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct ListCounters {
    /// Nodes written.
    pub nodes: u32,
    /// Crossings dropped because the pool was full.
    pub dropped: u32,
    /// Pixels with more crossings than the resolve holds.
    pub overflowed: u32,
    /// Walks whose count went negative.
    pub negative: u32,
}

/// The size-dependent lists: heads, node pool, counters and per-pixel work counters, with
/// the bind groups of both passes.
struct CrossingLists {
    width: u32,
    height: u32,
    nodes_per_pixel: u32,
    capacity: u32,
    heads: wgpu::Buffer,
    _nodes: wgpu::Buffer,
    counters: wgpu::Buffer,
    /// Work counters, 3 words per pixel ([`crate::RenderOptions::work`]).
    pixel_work: wgpu::Buffer,
    append_group: wgpu::BindGroup,
    resolve_group: wgpu::BindGroup,
}

/// The exact mode's pipelines, and its lists for the current size.
pub(crate) struct ExactPass {
    append_layout: wgpu::BindGroupLayout,
    resolve_layout: wgpu::BindGroupLayout,
    append: wgpu::RenderPipeline,
    resolve: wgpu::RenderPipeline,
    lists: Option<CrossingLists>,
}

impl ExactPass {
    /// Compiles the append and resolve passes for radiance targets of `hdr_format`, after
    /// `scene`'s passes.
    pub(crate) fn new(context: &GpuContext, scene: &ScenePass, hdr_format: HdrFormat) -> ExactPass {
        let device = &context.device;
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let lists = |label, image: (u32, wgpu::BindingType)| {
            device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
                label: Some(label),
                entries: &[
                    entry(0, fragment, storage(false)),
                    entry(1, fragment, storage(false)),
                    entry(2, fragment, storage(false)),
                    entry(image.0, fragment | wgpu::ShaderStages::COMPUTE, image.1),
                    entry(5, fragment, storage(false)),
                ],
            })
        };
        let d2 = wgpu::TextureViewDimension::D2;
        let append_layout = lists(
            "crossing lists (append) bind group layout",
            (4, texture(wgpu::TextureSampleType::Depth, d2)),
        );
        let resolve_layout = lists(
            "crossing lists (resolve) bind group layout",
            (3, texture(wgpu::TextureSampleType::Uint, d2)),
        );
        let module = shader(
            device,
            "exact shadow planes (planes_exact.wgsl)",
            exact_wgsl(),
        );
        let add = [color_target(hdr_format.texture_format(), Some(BLEND_ADD))];
        let append = render_pipeline(
            device,
            RenderPipelineDesc {
                label: "exact: append crossings",
                module: &module,
                vs: "vs_flip",
                fs: Some("fs_append"),
                buffers: &[vertex_buffer::<FlipVertex>(&FLIP_ATTRIBUTES)],
                targets: &[],
                depth_stencil: depth_state(
                    scene.depth_format,
                    wgpu::CompareFunction::Always,
                    false,
                    wgpu::StencilState::default(),
                ),
                layouts: &[&scene.world_layout, &scene.gbuffer_layout, &append_layout],
            },
        );
        // The resolve runs without a depth attachment (it samples the stencil).
        let resolve = render_pipeline(
            device,
            RenderPipelineDesc {
                label: "exact: resolve",
                module: &module,
                vs: "vs_fullscreen",
                fs: Some("fs_resolve"),
                buffers: &[],
                targets: &add,
                depth_stencil: None,
                layouts: &[&scene.world_layout, &scene.gbuffer_layout, &resolve_layout],
            },
        );
        ExactPass {
            append_layout,
            resolve_layout,
            append,
            resolve,
            lists: None,
        }
    }

    /// Makes lists for `targets` with a pool of at least `nodes_per_pixel` nodes per pixel
    /// (up to the largest storage binding); keeps the present ones where they fit. Call
    /// [`ExactPass::forget_lists`] when the targets are made anew.
    pub(crate) fn ensure_lists(
        &mut self,
        context: &GpuContext,
        targets: &FrameTargets,
        nodes_per_pixel: u32,
    ) {
        let fits = self.lists.as_ref().is_some_and(|l| {
            l.width == targets.width
                && l.height == targets.height
                && l.nodes_per_pixel >= nodes_per_pixel
        });
        if fits {
            return;
        }
        let device = &context.device;
        let pixels = u64::from(targets.width) * u64::from(targets.height);
        let limit = device.limits().max_storage_buffer_binding_size / 8;
        let capacity = (pixels * u64::from(nodes_per_pixel.max(1))).min(limit) as u32;
        let buffer = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage: wgpu::BufferUsages::STORAGE | usage,
                mapped_at_creation: false,
            })
        };
        let counted = wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::COPY_SRC;
        let heads = buffer(LIST_RESOURCES[0], pixels * 4, wgpu::BufferUsages::COPY_DST);
        let nodes = buffer(
            LIST_RESOURCES[1],
            u64::from(capacity.max(1)) * 8,
            wgpu::BufferUsages::empty(),
        );
        let counters = buffer(LIST_RESOURCES[2], 16, counted);
        let pixel_work = buffer("exact-mode work counters", (pixels * 12).max(16), counted);
        let group = |label, layout, image: (u32, &wgpu::TextureView)| {
            bind_group(
                device,
                label,
                layout,
                &[
                    (0, heads.as_entire_binding()),
                    (1, nodes.as_entire_binding()),
                    (2, counters.as_entire_binding()),
                    (image.0, wgpu::BindingResource::TextureView(image.1)),
                    (5, pixel_work.as_entire_binding()),
                ],
            )
        };
        let append_group = group(
            "crossing lists (append) bind group",
            &self.append_layout,
            (4, &targets.depth_only_view),
        );
        let resolve_group = group(
            "crossing lists (resolve) bind group",
            &self.resolve_layout,
            (3, &targets.stencil_view),
        );
        self.lists = Some(CrossingLists {
            width: targets.width,
            height: targets.height,
            nodes_per_pixel,
            capacity,
            heads,
            _nodes: nodes,
            counters,
            pixel_work,
            append_group,
            resolve_group,
        });
    }

    /// Drops the lists (their bind groups hold views of targets about to be replaced).
    pub(crate) fn forget_lists(&mut self) {
        self.lists = None;
    }

    /// The node pool's capacity in nodes (0 while there are no lists: before the first exact
    /// frame at the present size).
    pub(crate) fn capacity(&self) -> u32 {
        self.lists.as_ref().map_or(0, |l| l.capacity)
    }

    /// The pool's nodes per pixel (0 while there are no lists).
    pub(crate) fn nodes_per_pixel(&self) -> u32 {
        self.lists.as_ref().map_or(0, |l| l.nodes_per_pixel)
    }

    /// Whether a larger pool still fits the device's largest storage binding.
    pub(crate) fn can_grow(&self, context: &GpuContext) -> bool {
        u64::from(self.capacity()) * 8 < context.device.limits().max_storage_buffer_binding_size / 2
    }

    /// Clears the frame's counters (and the work counters with `work`).
    pub(crate) fn begin_frame(&self, encoder: &mut wgpu::CommandEncoder, work: bool) {
        let lists = self.lists.as_ref().expect("ensure_lists runs first");
        encoder.clear_buffer(&lists.counters, 0, None);
        if work {
            encoder.clear_buffer(&lists.pixel_work, 0, None);
        }
    }

    /// Stage 5 of one light (its uniform at `offset`): appends the crossings of `flips`,
    /// then resolves them into the radiance target. With `work` the resolve runs over every
    /// pixel, so that it counts each pixel's stage-4 Γ too.
    pub(crate) fn encode_light(
        &self,
        f: &mut FrameEncoder<'_>,
        offset: &[u32],
        flips: Stream<'_>,
        work: bool,
    ) {
        let lists = self.lists.as_ref().expect("ensure_lists runs first");
        f.encoder.clear_buffer(&lists.heads, 0, None);
        {
            let label = "exact: append crossings";
            let mut pass = f.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some(label),
                color_attachments: &[],
                depth_stencil_attachment: Some(read_only_depth(&f.targets.depth_view)),
                timestamp_writes: f.timer.render(5, label),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            f.log.push(PassRecord {
                resources: LIST_RESOURCES.to_vec(),
                ..PassRecord::render(label, true, false)
            });
            if let Some((buffer, count)) = flips {
                pass.set_pipeline(&self.append);
                pass.set_bind_group(0, f.world, offset);
                pass.set_bind_group(1, &f.targets.gbuffer_group, &[]);
                pass.set_bind_group(2, &lists.append_group, &[]);
                pass.set_vertex_buffer(0, buffer.slice(..));
                pass.draw(0..count, 0..1);
            }
        }
        let label = "exact: resolve";
        let mut pass = f.encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(color_attachment(
                &f.targets.hdr.view,
                wgpu::LoadOp::Load,
            ))],
            depth_stencil_attachment: None,
            timestamp_writes: f.timer.render(5, label),
            occlusion_query_set: None,
            multiview_mask: None,
        });
        let mut resources = LIST_RESOURCES.to_vec();
        resources.push("stencil view");
        f.log.push(PassRecord {
            resources,
            ..PassRecord::render(label, false, true)
        });
        if flips.is_some() || work {
            pass.set_pipeline(&self.resolve);
            pass.set_bind_group(0, f.world, offset);
            pass.set_bind_group(1, &f.targets.gbuffer_group, &[]);
            pass.set_bind_group(2, &lists.resolve_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }

    /// The counters of the last frame (after it completed).
    pub(crate) fn read_counters(
        &self,
        context: &GpuContext,
    ) -> Result<ListCounters, ReadbackError> {
        let Some(lists) = &self.lists else {
            return Ok(ListCounters::default());
        };
        let v = read_words(context, &lists.counters, 4)?;
        Ok(ListCounters {
            nodes: v[0],
            dropped: v[1],
            overflowed: v[2],
            negative: v[3],
        })
    }

    /// The last frame's work counters, per pixel: flip-surface fragments, resolved list
    /// length, Γ evaluations (of a frame rendered with the work counters on).
    pub(crate) fn read_work(&self, context: &GpuContext) -> Result<Vec<[u32; 3]>, ReadbackError> {
        let lists = self.lists.as_ref().expect("ensure_lists runs first");
        let pixels = lists.width as usize * lists.height as usize;
        let words = read_words(context, &lists.pixel_work, 3 * pixels)?;
        Ok(words.chunks_exact(3).map(|p| [p[0], p[1], p[2]]).collect())
    }
}
