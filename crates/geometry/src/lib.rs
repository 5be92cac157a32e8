//! Meshes, topology, silhouettes, shadow planes and ray queries.
