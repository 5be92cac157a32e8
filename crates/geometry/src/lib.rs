//! Meshes, topology, silhouettes, shadow planes and ray queries for crepuscular.
//!
//! The geometry half of Biri, Arquès & Michelin (WSCG 2006), §5.1.1–5.1.4: the silhouettes of
//! shadow casters seen from a light (stage 1), the flip surfaces built from them — the shadow
//! planes extruded from the silhouette and the front caps of undrawn casters (stage 2, in
//! [`flips`], which the CPU and GPU renderers both call) — the caps a z-fail surface-shadow
//! pass needs, the paper's back-to-front order, and the ray queries the CPU renderers use.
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
//! Convex media ([`convex`]): [`convex_planes`], the face planes of a closed convex mesh or a
//! typed [`ConvexError`] saying why it is not one.
//!
//! Topology ([`topology`]): flat half-edge arrays (`3t + k`, sentinel [`NO_TWIN`]), analysis
//! of any mesh ([`Topology::new`]: components, boundary, non-manifold and inconsistent edges,
//! genus) and validation as a separate step ([`Topology::validate`] → [`TopologyError`]).
//!
//! Shadows:
//! * [`Caster`] ([`silhouette`]): a validated mesh placed in the world; [`Caster::silhouette`]
//!   for a light gives the light-facing triangles and the oriented silhouette edges (linked
//!   into loops on request), deciding clusters of triangles at a time where the light is far
//!   from their planes; [`SilhouetteCache`] recomputes only for moved casters or a moved light.
//! * [`shadow`]: [`shadow_planes`] ([`ShadowPlane`]: edge A → B, light, normal toward the lit
//!   side), [`shadow_caps`], [`order_key`] (the paper's order), and the exact crossing of a
//!   ray with a plane or a cap triangle, also prepared for rays from the camera
//!   ([`shadow::CameraFlip`]).
//! * [`flips`]: [`flip_surfaces`] of a caster for a light ([`FlipSurface`]: a shadow plane or
//!   an undrawn caster's front cap), with their crossings, polygons, lit-side planes and order
//!   keys.
//! * [`TriangleBvh`] ([`bvh`]): closest hit and any hit over triangles (`obvhs` CWBVH), `Sync`.
//!
//! Conventions: positions are f32 world units; the predicates (facing, crossings) are
//! evaluated in f64. Symbols: S the light, O the camera, A and B a silhouette edge's ends.

pub mod bvh;
pub mod convex;
pub mod flips;
pub mod light;
pub mod load;
pub mod mesh;
pub mod primitives;
pub mod shadow;
pub mod silhouette;
pub mod topology;

pub use bvh::{Hit, TriangleBvh};
pub use convex::{ConvexError, convex_planes};
pub use flips::{FlipSurface, flip_surfaces};
pub use light::LightSource;
pub use load::{
    GltfMesh, LoadOptions, MeshError, load_gltf, load_gltf_bytes, load_gltf_with, load_obj,
    load_obj_bytes, load_obj_bytes_with, load_obj_with, parse_gltf,
};
pub use mesh::{
    Aabb, MAX_COORDINATE, MAX_WORLD_COORDINATE, MIN_LENGTH, Mesh, MeshDataError,
    triangle_point_distance,
};
pub use primitives::PrimitiveError;
pub use shadow::{
    OrderRank, ShadowPlane, order_key, shadow_caps, shadow_caps_each, shadow_planes,
    shadow_planes_each,
};
pub use silhouette::{
    Caster, ShadowSides, Silhouette, SilhouetteCache, SilhouetteEdge, SilhouetteLoop,
};
pub use topology::{Component, Edge, EdgeKind, NO_TWIN, Topology, TopologyError};
