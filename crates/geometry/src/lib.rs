//! Meshes, topology, silhouettes, shadow planes and ray queries for crepuscular.
//!
//! Meshes and files:
//! * [`Mesh`]: indexed triangles, counter-clockwise = outward front face; [`Mesh::transformed`],
//!   [`Mesh::weld_exact`] (explicit repair), [`Mesh::bounds`] ([`Aabb`]), [`Mesh::append`].
//! * [`load_obj`] (Wavefront OBJ through `tobj`) and [`load_gltf`] (glTF 2.0 / GLB through
//!   `gltf`, every primitive of every node with its world transform and base colour, as
//!   [`GltfMesh`]); errors are [`MeshError`], naming the file and the problem.
//! * [`primitives`]: `uv_sphere`, `cuboid` (the box), `slab`, `cylinder`, `pen`, `torus`,
//!   `cone_open` (for spot lights), all along +Z.
//!
//! Conventions: positions are f32 world units; exact predicates (facing, crossings) are
//! evaluated in f64.

pub mod load;
pub mod mesh;
pub mod primitives;

pub use load::{GltfMesh, MeshError, load_gltf, load_obj, load_obj_bytes};
pub use mesh::{Aabb, Mesh, MeshDataError};
pub use primitives::PrimitiveError;
pub mod topology;
pub use topology::{Component, Edge, EdgeKind, NO_TWIN, Topology, TopologyError};
pub mod bvh;
pub mod shadow;
pub mod silhouette;
pub use bvh::{Hit, TriangleBvh};
pub use shadow::{
    Crossing, MeshedPlane, ShadowPlane, plane_crossings, shadow_caps, shadow_planes,
    sort_back_to_front,
};
pub use silhouette::{Caster, Silhouette, SilhouetteCache, SilhouetteEdge, SilhouetteLoop};
