//! `crepuscular mesh-info FILE [--light x,y,z] [--json] [--weld]`: the topology of a mesh file,
//! and its silhouette for a point light.
//!
//! Reports vertices, triangles, connected components (triangles sharing a vertex), boundary
//! edges, non-manifold edges, the genus of each component (from the Euler characteristic
//! V − E + F = 2 − 2g − b, b boundary loops; undefined for a component that is not an
//! orientable 2-manifold) and whether the mesh is closed, plus inconsistent edges, degenerate
//! triangles, non-manifold vertices and unused vertices. The analysis accepts any mesh (see
//! `geometry::topology`). With `--light`, the silhouette of the mesh for a point light there
//! (`geometry::silhouette`): silhouette edges, loops, and shadow planes; it needs a mesh that
//! can cast shadows (no non-manifold or inconsistent edge, no degenerate triangle), and says
//! why when it cannot.
//!
//! The file is used as it is: vertices are merged only with `--weld` (exact positions). A glTF
//! file's primitives are placed by their node transforms and appended into one mesh.

use std::path::{Path, PathBuf};

use anyhow::Context;
use geometry::{Caster, Mesh, Topology, shadow_planes};
use glam::{DVec3, Mat4};
use serde::Serialize;

/// Arguments of `mesh-info`.
#[derive(clap::Args)]
pub struct Args {
    /// Mesh file: Wavefront .obj, or glTF 2.0 .gltf / .glb.
    pub file: PathBuf,
    /// Point light position "x,y,z" (world units); adds the silhouette, its loops and the
    /// shadow-plane count.
    #[arg(long, value_name = "X,Y,Z", value_parser = parse_light, allow_hyphen_values = true)]
    pub light: Option<DVec3>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
    /// Merge vertices with equal positions before the analysis (default: use the file as is).
    #[arg(long)]
    pub weld: bool,
}

fn parse_light(s: &str) -> Result<DVec3, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected three numbers x,y,z, got {s:?}"));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p
            .parse::<f64>()
            .map_err(|e| format!("coordinate {} ({p:?}): {e}", ["x", "y", "z"][i]))?;
        if !v[i].is_finite() {
            return Err(format!("coordinate {} is not finite", ["x", "y", "z"][i]));
        }
    }
    Ok(DVec3::from_array(v))
}

/// Everything `mesh-info` prints; the JSON keys are the field names.
#[derive(Serialize)]
struct Report {
    file: String,
    welded: bool,
    vertices: u32,
    triangles: u32,
    components: usize,
    boundary_edges: usize,
    non_manifold_edges: usize,
    /// One per component; `null` where undefined.
    genus: Vec<Option<u32>>,
    closed: bool,
    boundary_loops: u32,
    inconsistent_edges: usize,
    degenerate_triangles: usize,
    non_manifold_vertices: usize,
    unreferenced_vertices: u32,
    #[serde(skip_serializing_if = "Option::is_none")]
    light: Option<[f64; 3]>,
    #[serde(skip_serializing_if = "Option::is_none")]
    silhouette_edges: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    loops: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    open_loops: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    shadow_planes: Option<usize>,
    #[serde(skip_serializing_if = "Option::is_none")]
    silhouette_error: Option<String>,
}

fn load(path: &Path) -> anyhow::Result<Mesh> {
    // `MeshError`'s message is complete; flatten it so `{:#}` does not repeat its source.
    let flat = |e: geometry::MeshError| anyhow::anyhow!(e.to_string());
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    match ext.as_deref() {
        Some("obj") => geometry::load_obj_with(path, &crate::limits().load_options()).map_err(flat),
        Some("gltf") | Some("glb") => {
            let mut mesh = Mesh::default();
            for part in
                geometry::load_gltf_with(path, &crate::limits().load_options()).map_err(flat)?
            {
                mesh.append(&part.world_mesh());
            }
            Ok(mesh)
        }
        _ => anyhow::bail!(
            "{}: unknown mesh format (expected .obj, .gltf or .glb)",
            path.display()
        ),
    }
}

fn analyse(args: &Args) -> anyhow::Result<Report> {
    let mut mesh = load(&args.file)?;
    if args.weld {
        mesh = mesh.weld_exact();
    }
    let topo = Topology::new(&mesh)
        .with_context(|| format!("{}: cannot analyse the mesh", args.file.display()))?;
    let mut report = Report {
        file: args.file.display().to_string(),
        welded: args.weld,
        vertices: topo.vertex_count,
        triangles: topo.triangle_count,
        components: topo.components.len(),
        boundary_edges: topo.boundary_half_edges.len(),
        non_manifold_edges: topo.non_manifold_edges.len(),
        genus: topo.components.iter().map(|c| c.genus).collect(),
        closed: topo.is_closed(),
        boundary_loops: topo.components.iter().map(|c| c.boundary_loops).sum(),
        inconsistent_edges: topo.inconsistent_edges.len(),
        degenerate_triangles: topo.degenerate_triangles.len(),
        non_manifold_vertices: topo.non_manifold_vertices.len(),
        unreferenced_vertices: topo.unreferenced_vertices,
        light: None,
        silhouette_edges: None,
        loops: None,
        open_loops: None,
        shadow_planes: None,
        silhouette_error: None,
    };
    if let Some(light) = args.light {
        report.light = Some(light.to_array());
        match Caster::new(&mesh, Mat4::IDENTITY) {
            Ok(caster) => {
                let s = caster.silhouette(light);
                let mut planes = Vec::new();
                shadow_planes(&caster, &s, 0, &mut planes);
                report.silhouette_edges = Some(s.edges.len());
                report.loops = Some(s.loops().len());
                report.open_loops = Some(s.open_loops());
                report.shadow_planes = Some(planes.len());
            }
            Err(e) => report.silhouette_error = Some(format!("cannot cast shadows: {e}")),
        }
    }
    Ok(report)
}

fn print_text(r: &Report) {
    let yes_no = |b: bool| if b { "yes" } else { "no" };
    out!(
        "file:                  {}{}",
        r.file,
        if r.welded { " (welded)" } else { "" }
    );
    out!("vertices:              {}", r.vertices);
    out!("triangles:             {}", r.triangles);
    out!("components:            {}", r.components);
    out!(
        "boundary edges:        {} ({} loops)",
        r.boundary_edges,
        r.boundary_loops
    );
    out!("non-manifold edges:    {}", r.non_manifold_edges);
    let genus: Vec<String> = r
        .genus
        .iter()
        .map(|g| g.map_or("undefined".to_owned(), |g| g.to_string()))
        .collect();
    out!("genus per component:   {}", genus.join(", "));
    out!("closed:                {}", yes_no(r.closed));
    out!("inconsistent edges:    {}", r.inconsistent_edges);
    out!("degenerate triangles:  {}", r.degenerate_triangles);
    out!("non-manifold vertices: {}", r.non_manifold_vertices);
    out!("unused vertices:       {}", r.unreferenced_vertices);
    if let Some([x, y, z]) = r.light {
        out!("light:                 {x}, {y}, {z}");
        if let Some(e) = &r.silhouette_error {
            out!("silhouette:            {e}");
        }
        if let (Some(edges), Some(loops), Some(open), Some(planes)) =
            (r.silhouette_edges, r.loops, r.open_loops, r.shadow_planes)
        {
            out!("silhouette edges:      {edges}");
            out!("loops:                 {loops} ({open} open)");
            out!("shadow planes:         {planes}");
        }
    }
}

/// Runs `mesh-info`.
pub fn run(args: Args) -> anyhow::Result<()> {
    let report = analyse(&args)?;
    if args.json {
        out!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_text(&report);
    }
    Ok(())
}
