//! The CPU renderers of crepuscular: the ground-truth **reference** renderer and the exact
//! **analytic** renderer (the paper's method evaluated per pixel), with the HDR [`Image`] type,
//! image files and the difference metrics every renderer comparison uses.
//!
//! # The radiance model
//!
//! Both renderers compute the same quantity, defined here once; the GPU renderer mirrors it.
//! Notation as in the paper and docs/math.md §1: camera O, unit view direction ω, view ray
//! X(x) = O + xω, visible surface point P = X(L) (L = ∞ when the ray hits nothing), light S
//! with RGB intensity I (W/sr), extinction kt, albedo Ω, σs = Ω·kt, phase p(cos α) with
//! cos α = ((X − S)/|X − S|)·(−ω) (α = 0 is forward scattering), r(X) = |X − S|.
//!
//! ```text
//! L = L_surface(P) · T(O, P)
//!   + Σ_lights Σ_pieces  σs I ∫_piece f(X) p(cos α) V_S(X) T(S, X) T(O, X) / r(X)² dx
//!   + Σ_pieces  A · T(O, X(x_a)) · (1 − e^{−kt (x_b − x_a)})
//! ```
//!
//! (for homogeneous media; height fog below).
//!
//! * **Media** ([`media`]): the view ray is cut into *pieces* [x_a, x_b], each inside one
//!   medium: a point belongs to the first listed bounded medium containing it,
//!   otherwise to the global medium. Bounded media **replace** the global medium inside them;
//!   overlapping bounded media are resolved by list order. σs, kt, p and the ambient radiance A
//!   in the formula are those of the piece's medium. A medium is homogeneous (the paper's) or
//!   an exponential height fog (docs/math.md §12), whose kt and σs are scaled at every point
//!   by the density ρ(X) = e^{−(X_y − h0)/H}: in the formula σs becomes σs ρ(X), and optical
//!   depths use the fog's closed-form column; the ambient term becomes A T(O, X(x_a))
//!   (1 − e^{−τ_piece}) with τ_piece the piece's optical depth (the same ∫ σt A T dx).
//! * **Transmittance** T(A, B) = e^{−τ(A, B)}, with τ the exact optical depth of the segment
//!   through this piecewise-constant extinction field, per RGB channel — for the view path and
//!   for the light path alike. (The paper's bounded-medium model, docs/math.md §6, counts only
//!   the medium's own extinction on the light path; that is the special case with one medium
//!   and nothing else on the light's way.)
//! * **Visibility** V_S(X) ∈ {0, 1}: 1 when the segment [X, S] hits no shadow caster of that
//!   light. Casters are the objects with `casts_shadow` plus, for a spot light, its open-cone
//!   caster mesh.
//! * **Emission** f(X) ∈ [0, 1]: a light emits I · f toward the unit direction w of S→X
//!   ([`world::WorldLight::emission_toward`]). f = 1 for point lights and for hard spots
//!   (`soft_edge` = 0): a hard spot is the paper's, a point light inside an open cone (its rim
//!   is the silhouette, §6 of the paper), and its boundary *is* the cone mesh, through V_S, in
//!   both CPU renderers (the analytic one through the cone's shadow planes, the reference
//!   through its BVH shadow rays) — exactly that polygonal cone, no circular test. A spot with
//!   a soft edge keeps the same V_S and adds f = `scene::FrameSpot::falloff(w)`: 1 inside the
//!   inner cone of half-angle `cone_angle − soft_edge`, a smoothstep on the cosine down to 0
//!   at the circular cone of `cone_angle`, 0 outside it. f multiplies both the surface
//!   irradiance and the in-scattering integrand, and since it vanishes at the circular outer
//!   cone, the slivers between that circle and the polygonal cone mesh (which circumscribes
//!   it) carry no light. (How the analytic renderer integrates f: [`analytic`].)
//! * **Surfaces**: Blinn–Phong, `scene::Material::reflect` (energy-normalised), lit by each
//!   light with irradiance V_S(P) f(P) I T(S, P) / r(P)² (the paper's e^{−kt r} factor,
//!   §5.1.2, with the exact optical depth), with the geometric normal of the hit triangle
//!   turned toward the viewer (surfaces are two-sided; a closed mesh never shows its back).
//! * **Ambient fog** (the paper's constant multiple-scattering term, "an ambient fog ... to take
//!   into account both absorption and multiple scattering", §5.1): each medium emits its
//!   ambient radiance A with the same extinction, ∫ kt A T(O, X) dx over each piece, whose
//!   closed form is A · T(O, X(x_a)) · (1 − e^{−kt (x_b − x_a)}). With only a global medium this
//!   is OpenGL's exponential fog: L = L_surface e^{−kt L} + A (1 − e^{−kt L}).
//! * **Background**: a ray that hits nothing has L_surface = 0, and its last piece of global
//!   medium extends to x = ∞: the in-scattering integral converges (e^{−kt x}, and 1/x² when
//!   kt = 0), and the fog term tends to A (kt > 0). The reference integrates to ∞ exactly
//!   (equiangular θ reaches π/2); the analytic renderer stops at a far distance where the
//!   remaining tail is below 1e−6 of the ray's total ([`analytic`]).
//! * **Directional lights** (the sun, light travelling along the unit vector t with irradiance
//!   E, W/m²; docs/math.md §11): the lights' term becomes
//!   σs E ∫_piece p(cos α) V(X) T_sun(X) T(O, X) dx with the constant cos α = t·(−ω), V(X) = 1
//!   when the ray from X toward −t hits no caster, and T_sun the transmittance of that ray
//!   through the **bounded** media only: a homogeneous global medium does not attenuate the
//!   sun's own path (docs/scene-format.md, "Sunlight in the global medium"), while a global
//!   height fog does (its column toward the sun is finite, docs/math.md §12). Surfaces receive
//!   V(P) E T_sun(P), no fall-off. A background ray's in-scattering converges through
//!   e^{−kt x} alone (σs = 0 where kt = 0); both renderers integrate it to ∞.
//! * **Pixels**: one primary ray per pixel, through the pixel centre (`scene::Camera::primary_ray`);
//!   no anti-aliasing, in either renderer, so images compare per pixel.
//!
//! The h clamp of `scatter` (h ≥ `scatter::H_MIN`) applies to both renderers: a ray through a
//! light stays finite.

// `!(x > 0.0)` is this crate's idiom for "not a positive number, NaN included": the negated
// comparison is deliberate wherever it appears.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod analytic;
pub mod diff;
pub mod flips;
pub mod image;
pub mod media;
mod rays;
pub mod reference;
mod sun;
pub mod world;

pub use analytic::{AnalyticOptions, AnalyticStats, BoundedModel, LitIntegration};
pub use image::{Image, ImageError};
pub use reference::{ReferenceOptions, ReferenceOutput};
pub use world::World;
