//! Descriptor helpers shared by the passes: 2D textures, bind-group layout entries, pipeline
//! layouts, render and compute pipelines, colour and depth attachments.
//!
//! wgpu's descriptors are explicit by design; the passes of this crate fill most of their
//! fields the same way (one vertex buffer or none, triangle lists, no culling, no
//! multisampling, no pipeline cache). These helpers hold those choices once, so that a pass's
//! file says only what is particular to it.
//!
//! Most are internal to the crate. The few that are public ([`texture_2d`], [`entry`],
//! [`texture`], [`bind_group`], [`fullscreen_pipeline`], [`fullscreen_pass`]) are the ones a
//! caller needs to write a full-screen pass like [`crate::ToneMapPass`] (the viewer's blit).

/// A `width` × `height` 2D texture of `format` and `usage`: one mip level, one sample, one
/// layer, no extra view formats.
pub fn texture_2d(
    device: &wgpu::Device,
    label: &str,
    width: u32,
    height: u32,
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// A bind-group layout entry of `ty` visible to `visibility`.
pub fn entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty,
        count: None,
    }
}

/// A uniform buffer binding, with or without a dynamic offset.
pub(crate) fn uniform(dynamic: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Uniform,
        has_dynamic_offset: dynamic,
        min_binding_size: None,
    }
}

/// A storage buffer binding.
pub(crate) fn storage(read_only: bool) -> wgpu::BindingType {
    wgpu::BindingType::Buffer {
        ty: wgpu::BufferBindingType::Storage { read_only },
        has_dynamic_offset: false,
        min_binding_size: None,
    }
}

/// A sampled (not multisampled) texture binding.
pub fn texture(
    sample_type: wgpu::TextureSampleType,
    view_dimension: wgpu::TextureViewDimension,
) -> wgpu::BindingType {
    wgpu::BindingType::Texture {
        sample_type,
        view_dimension,
        multisampled: false,
    }
}

/// A write-only 2D storage texture of `format` (the compute passes' radiance output).
pub(crate) fn storage_texture(format: wgpu::TextureFormat) -> wgpu::BindingType {
    wgpu::BindingType::StorageTexture {
        access: wgpu::StorageTextureAccess::WriteOnly,
        format,
        view_dimension: wgpu::TextureViewDimension::D2,
    }
}

/// A WGSL module from generated source.
pub(crate) fn shader(device: &wgpu::Device, label: &str, source: String) -> wgpu::ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    })
}

/// A pipeline layout of `groups`, in group order, without immediates.
pub(crate) fn pipeline_layout(
    device: &wgpu::Device,
    label: &str,
    groups: &[&wgpu::BindGroupLayout],
) -> wgpu::PipelineLayout {
    let groups: Vec<Option<&wgpu::BindGroupLayout>> = groups.iter().map(|l| Some(*l)).collect();
    device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &groups,
        immediate_size: 0,
    })
}

/// A compute pipeline of `entry_point` in `module`, labelled by its entry point.
pub(crate) fn compute_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    entry_point: &str,
) -> wgpu::ComputePipeline {
    device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(entry_point),
        layout: Some(layout),
        module,
        entry_point: Some(entry_point),
        compilation_options: Default::default(),
        cache: None,
    })
}

/// A vertex buffer of `T`s, one per vertex, read through `attributes`.
pub(crate) fn vertex_buffer<T>(
    attributes: &[wgpu::VertexAttribute],
) -> wgpu::VertexBufferLayout<'_> {
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<T>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes,
    }
}

/// One colour target of `format`, replacing or blending with `blend`.
pub(crate) fn color_target(
    format: wgpu::TextureFormat,
    blend: Option<wgpu::BlendState>,
) -> Option<wgpu::ColorTargetState> {
    Some(wgpu::ColorTargetState {
        format,
        blend,
        write_mask: wgpu::ColorWrites::ALL,
    })
}

/// What differs between the render pipelines of the passes: triangle lists, no culling, no
/// multisampling are common to all of them.
pub(crate) struct RenderPipelineDesc<'a> {
    /// Label of the pipeline and its layout.
    pub label: &'a str,
    /// The module holding both entry points.
    pub module: &'a wgpu::ShaderModule,
    /// Vertex entry point.
    pub vs: &'a str,
    /// Fragment entry point (none for stencil-only passes).
    pub fs: Option<&'a str>,
    /// Vertex buffers.
    pub buffers: &'a [wgpu::VertexBufferLayout<'a>],
    /// Colour targets.
    pub targets: &'a [Option<wgpu::ColorTargetState>],
    /// Depth-stencil state (none for passes without a depth attachment).
    pub depth_stencil: Option<wgpu::DepthStencilState>,
    /// Bind-group layouts, in group order.
    pub layouts: &'a [&'a wgpu::BindGroupLayout],
}

/// A render pipeline of triangle lists, both faces drawn (the shadow passes tell the faces
/// apart by their stencil states or their shaders), counter-clockwise front faces.
pub(crate) fn render_pipeline(
    device: &wgpu::Device,
    d: RenderPipelineDesc<'_>,
) -> wgpu::RenderPipeline {
    let layout = pipeline_layout(device, d.label, d.layouts);
    let buffers: Vec<Option<wgpu::VertexBufferLayout<'_>>> =
        d.buffers.iter().cloned().map(Some).collect();
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(d.label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: d.module,
            entry_point: Some(d.vs),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        fragment: d.fs.map(|fs| wgpu::FragmentState {
            module: d.module,
            entry_point: Some(fs),
            compilation_options: Default::default(),
            targets: d.targets,
        }),
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: d.depth_stencil,
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    })
}

/// The pipeline of a full-screen pass: `vs` draws one triangle covering the target without
/// vertex buffers, `fs` writes one colour target of `format` without blending; one bind group
/// of `layout`. `label` names the pipeline and its layout.
pub fn fullscreen_pipeline(
    device: &wgpu::Device,
    label: &str,
    module: &wgpu::ShaderModule,
    vs: &str,
    fs: &str,
    format: wgpu::TextureFormat,
    layout: &wgpu::BindGroupLayout,
) -> wgpu::RenderPipeline {
    render_pipeline(
        device,
        RenderPipelineDesc {
            label,
            module,
            vs,
            fs: Some(fs),
            buffers: &[],
            targets: &[color_target(format, None)],
            depth_stencil: None,
            layouts: &[layout],
        },
    )
}

/// Records a full-screen pass labelled `label`: clears `target` to black, then draws one
/// triangle (three vertices, one instance) with `pipeline` and `bind_group` as group 0.
pub fn fullscreen_pass(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    bind_group: &wgpu::BindGroup,
) {
    let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(color_attachment(
            target,
            wgpu::LoadOp::Clear(wgpu::Color::BLACK),
        ))],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    pass.set_pipeline(pipeline);
    pass.set_bind_group(0, bind_group, &[]);
    pass.draw(0..3, 0..1);
}

/// A depth-stencil state of `format` with the depth test `compare`, depth writes `write`
/// and `stencil`, without depth bias.
pub(crate) fn depth_state(
    format: wgpu::TextureFormat,
    compare: wgpu::CompareFunction,
    write: bool,
    stencil: wgpu::StencilState,
) -> Option<wgpu::DepthStencilState> {
    Some(wgpu::DepthStencilState {
        format,
        depth_write_enabled: Some(write),
        depth_compare: Some(compare),
        stencil,
        bias: Default::default(),
    })
}

/// A colour attachment of `view` that loads with `load` and stores.
pub(crate) fn color_attachment(
    view: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
) -> wgpu::RenderPassColorAttachment<'_> {
    wgpu::RenderPassColorAttachment {
        view,
        depth_slice: None,
        resolve_target: None,
        ops: wgpu::Operations {
            load,
            store: wgpu::StoreOp::Store,
        },
    }
}

/// A depth-stencil attachment that is tested against and not written.
pub(crate) fn read_only_depth(
    view: &wgpu::TextureView,
) -> wgpu::RenderPassDepthStencilAttachment<'_> {
    wgpu::RenderPassDepthStencilAttachment {
        view,
        depth_ops: None,
        stencil_ops: None,
    }
}

/// A bind group of `layout` binding each `(binding, resource)` pair.
pub fn bind_group(
    device: &wgpu::Device,
    label: &str,
    layout: &wgpu::BindGroupLayout,
    resources: &[(u32, wgpu::BindingResource<'_>)],
) -> wgpu::BindGroup {
    let entries: Vec<wgpu::BindGroupEntry<'_>> = resources
        .iter()
        .map(|(binding, resource)| wgpu::BindGroupEntry {
            binding: *binding,
            resource: resource.clone(),
        })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some(label),
        layout,
        entries: &entries,
    })
}
