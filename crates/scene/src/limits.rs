//! Resource budgets: how large an input may make the work, checked before anything is allocated.
//!
//! A scene file is small text, but a few of its numbers can ask for unbounded work: a
//! `resolution` of 100000², a `uv_sphere` of 65536 × 65536 segments, a glTF file of a million
//! nodes. Each budget below bounds one such quantity; an input that exceeds it gets an error
//! that names the budget, the value asked for, and how to raise it (the CLI's
//! `--limit NAME=VALUE`). The budgets are not keys of the scene file on purpose: a file from
//! elsewhere must not be able to lift its own limits. `docs/scene-format.md` ("Ranges and
//! budgets") lists them with their defaults.

use std::fmt;

/// The budgets (see the module doc). [`Limits::default`] holds the documented defaults.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Largest image width or height, pixels (`image-side`).
    pub image_side: u32,
    /// Largest image, width × height pixels (`pixels`).
    pub pixels: u64,
    /// Most triangles of one mesh: a mesh file, a glTF primitive or a generated primitive
    /// (`mesh-triangles`).
    pub mesh_triangles: u64,
    /// Most triangles of all objects of a scene together (`scene-triangles`).
    pub scene_triangles: u64,
    /// Most distinct face planes of one convex bounded-medium mesh (`medium-faces`); every
    /// ray that meets the medium tests all of them.
    pub medium_faces: u64,
    /// Most nodes of a glTF file (`nodes`).
    pub nodes: u64,
    /// Most samples of a reference render, samples per pixel × pixels (`samples`).
    pub samples: u64,
    /// Whether a glTF file may read buffers outside its own folder tree (absolute paths,
    /// `file://` URIs, `..` that leaves the folder). Off by default; the CLI's
    /// `--allow-outside-paths` turns it on.
    pub allow_outside_paths: bool,
}

impl Default for Limits {
    fn default() -> Limits {
        // The mesh budgets are the geometry loaders' defaults, written once there.
        let mesh = geometry::LoadOptions::default();
        Limits {
            image_side: 16_384,
            pixels: 1 << 26,
            mesh_triangles: mesh.max_triangles,
            scene_triangles: mesh.max_total_triangles,
            medium_faces: 4_096,
            nodes: mesh.max_nodes,
            samples: 1 << 38,
            allow_outside_paths: mesh.allow_outside_paths,
        }
    }
}

/// The budget names of `--limit NAME=VALUE`, with what each bounds.
pub const LIMIT_NAMES: &[(&str, &str)] = &[
    ("image-side", "largest image width or height, pixels"),
    ("pixels", "largest image, width x height pixels"),
    (
        "mesh-triangles",
        "most triangles of one mesh, glTF primitive or generated primitive",
    ),
    ("scene-triangles", "most triangles of a whole scene"),
    (
        "medium-faces",
        "most distinct face planes of a convex medium mesh",
    ),
    ("nodes", "most nodes of a glTF file"),
    (
        "samples",
        "most samples of a reference render, spp x pixels",
    ),
];

/// An input over one of the budgets.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OverBudget {
    /// The budget's name as `--limit` spells it.
    pub name: &'static str,
    /// What was asked for.
    pub asked: u64,
    /// The budget.
    pub limit: u64,
    /// What is being counted, for the message ("triangles", "pixels").
    pub what: &'static str,
}

impl fmt::Display for OverBudget {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} {} exceed the budget of {} (raise it with --limit {}={})",
            self.asked, self.what, self.limit, self.name, self.asked
        )
    }
}

impl std::error::Error for OverBudget {}

impl Limits {
    /// Sets one budget from `NAME=VALUE` (the CLI's `--limit`). VALUE is a whole number,
    /// digits with optional `_` separators, or a power of two as `2^K`.
    pub fn set(&mut self, assignment: &str) -> Result<(), String> {
        let names = || {
            LIMIT_NAMES
                .iter()
                .map(|(n, _)| *n)
                .collect::<Vec<_>>()
                .join(", ")
        };
        let Some((name, value)) = assignment.split_once('=') else {
            return Err(format!(
                "`{assignment}`: expected NAME=VALUE, NAME one of {}",
                names()
            ));
        };
        let (name, value) = (name.trim(), value.trim().replace('_', ""));
        let parsed = match value.split_once('^') {
            Some(("2", k)) => k.parse::<u32>().ok().filter(|&k| k < 64).map(|k| 1u64 << k),
            Some(_) => None,
            None => value.parse::<u64>().ok(),
        };
        let Some(v) = parsed.filter(|&v| v > 0) else {
            return Err(format!(
                "`{assignment}`: the value must be a whole number > 0 (or 2^K)"
            ));
        };
        match name {
            "image-side" => {
                self.image_side = u32::try_from(v)
                    .map_err(|_| format!("`{assignment}`: image-side must fit in 32 bits"))?
            }
            "pixels" => self.pixels = v,
            // Meshes index triangles with u32 (and generated ones count them in u32).
            "mesh-triangles" if v > 1 << 30 => {
                return Err(format!("`{assignment}`: mesh-triangles is at most 2^30"));
            }
            "mesh-triangles" => self.mesh_triangles = v,
            "scene-triangles" => self.scene_triangles = v,
            "medium-faces" => self.medium_faces = v,
            "nodes" => self.nodes = v,
            "samples" => self.samples = v,
            _ => {
                return Err(format!(
                    "`{name}` is not a budget; the budgets are {}",
                    names()
                ));
            }
        }
        Ok(())
    }

    /// Checks an image size against `image-side` and `pixels`.
    pub fn check_image(&self, width: u64, height: u64) -> Result<(), OverBudget> {
        let side = width.max(height);
        if side > u64::from(self.image_side) {
            return Err(OverBudget {
                name: "image-side",
                asked: side,
                limit: self.image_side.into(),
                what: "pixels of image side",
            });
        }
        over("pixels", width * height, self.pixels, "pixels")
    }

    /// Checks a reference render's samples (spp × pixels) against `samples`.
    pub fn check_samples(&self, spp: u64, pixels: u64) -> Result<(), OverBudget> {
        over(
            "samples",
            spp.saturating_mul(pixels),
            self.samples,
            "samples (spp x pixels)",
        )
    }

    /// Checks one mesh's triangle count against `mesh-triangles`.
    pub fn check_mesh(&self, triangles: u64) -> Result<(), OverBudget> {
        over(
            "mesh-triangles",
            triangles,
            self.mesh_triangles,
            "triangles in one mesh",
        )
    }

    /// Checks a scene's running triangle total against `scene-triangles`.
    pub fn check_scene(&self, triangles: u64) -> Result<(), OverBudget> {
        over(
            "scene-triangles",
            triangles,
            self.scene_triangles,
            "triangles in the scene",
        )
    }

    /// The options the geometry crate's loaders take from these budgets.
    pub fn load_options(&self) -> geometry::LoadOptions {
        geometry::LoadOptions {
            max_triangles: self.mesh_triangles,
            max_total_triangles: self.scene_triangles,
            max_nodes: self.nodes,
            allow_outside_paths: self.allow_outside_paths,
        }
    }
}

fn over(name: &'static str, asked: u64, limit: u64, what: &'static str) -> Result<(), OverBudget> {
    if asked > limit {
        Err(OverBudget {
            name,
            asked,
            limit,
            what,
        })
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn set_reads_numbers_powers_and_refuses_unknown_names() {
        let mut l = Limits::default();
        l.set("mesh-triangles=2^24").unwrap();
        assert_eq!(l.mesh_triangles, 1 << 24);
        l.set("pixels = 100_000_000").unwrap();
        assert_eq!(l.pixels, 100_000_000);
        let e = l.set("triangles=5").unwrap_err();
        assert!(
            e.contains("not a budget") && e.contains("mesh-triangles"),
            "{e}"
        );
        assert!(l.set("nodes=0").is_err());
        assert!(l.set("nodes").is_err());
        assert!(l.set("nodes=2^64").is_err());
    }

    #[test]
    fn the_message_names_the_flag_that_raises_the_budget() {
        let e = Limits::default().check_image(20_000, 100).unwrap_err();
        let m = e.to_string();
        assert!(m.contains("--limit image-side=20000"), "{m}");
        assert!(Limits::default().check_image(8192, 8192).is_ok());
        assert!(Limits::default().check_image(8192, 8193).is_err());
    }
}
