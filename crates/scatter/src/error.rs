//! Errors of the scattering core.
//!
//! Every constructor that takes numbers from a user checks them at the door and returns a
//! [`ScatterError`] naming the offending field and value; nothing in this crate panics on bad
//! input.

use thiserror::Error;

/// What was wrong with an input to the scattering core.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScatterError {
    /// The Henyey–Greenstein asymmetry parameter `g` was NaN, infinite or had `|g| >= 1`
    /// (the phase function is not normalisable there).
    #[error("Henyey-Greenstein asymmetry g = {g} is invalid: it must be finite with -1 < g < 1")]
    InvalidAsymmetry {
        /// The rejected value.
        g: f64,
    },
    /// A phase-function name that [`crate::Phase::parse`] does not know.
    #[error(
        "unknown phase function {name:?}: expected \"isotropic\", \"rayleigh\", \"hg:G\" (-1 < G < 1), \"hazy\" or \"murky\""
    )]
    UnknownPhase {
        /// The rejected name.
        name: String,
    },
    /// The number after `hg:` could not be parsed.
    #[error("phase function {name:?}: the asymmetry after \"hg:\" is not a number")]
    MalformedAsymmetry {
        /// The rejected name.
        name: String,
    },
    /// An evaluator name that [`crate::Method::parse`] does not know.
    #[error("unknown in-scattering method {name:?}: expected one of {expected}")]
    UnknownMethod {
        /// The rejected name.
        name: String,
        /// The accepted names, comma separated.
        expected: String,
    },
    /// A coefficient of a medium was NaN, infinite or out of range.
    #[error("medium {field}[{channel}] = {value} is invalid: it must be {requirement}")]
    InvalidMedium {
        /// `"kt"`, `"albedo"` or `"ambient"`.
        field: &'static str,
        /// The RGB channel (0 = red, 1 = green, 2 = blue).
        channel: usize,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy, in words.
        requirement: &'static str,
    },
    /// A scalar argument was NaN, infinite or out of its range.
    #[error("{field} = {value} is invalid: it must be {requirement}")]
    InvalidValue {
        /// The name of the argument (for example `"kt"`, `"x_a"`, `"radius"`).
        field: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy, in words.
        requirement: &'static str,
    },
    /// A vector argument had a NaN or infinite component, or was zero where a direction is
    /// needed.
    #[error("{field} = [{x}, {y}, {z}] is invalid: it must be {requirement}")]
    InvalidVector {
        /// The name of the argument (for example `"origin"`, `"dir"`, `"light"`).
        field: &'static str,
        /// x component.
        x: f64,
        /// y component.
        y: f64,
        /// z component.
        z: f64,
        /// What the vector must satisfy, in words.
        requirement: &'static str,
    },
    /// A segment with `x_b < x_a` or a negative start.
    #[error("segment [x_a, x_b] = [{x_a}, {x_b}] is invalid: it must satisfy 0 <= x_a <= x_b")]
    InvalidSegment {
        /// Start of the segment, distance from the camera origin.
        x_a: f64,
        /// End of the segment, distance from the camera origin.
        x_b: f64,
    },
    /// An axis-aligned box whose `min` exceeds its `max` on some axis.
    #[error("box is inverted on axis {axis}: min = {min} > max = {max}")]
    InvertedBox {
        /// 0 = x, 1 = y, 2 = z.
        axis: usize,
        /// The box's lower bound on that axis.
        min: f64,
        /// The box's upper bound on that axis.
        max: f64,
    },
    /// A polyhedron plane whose normal is zero or not finite, or whose offset is not finite.
    #[error("polyhedron plane {index} is invalid: {reason}")]
    InvalidPlane {
        /// Index of the plane in the list.
        index: usize,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A polyhedron with fewer than four planes cannot be bounded.
    #[error("a convex polyhedron needs at least 4 planes to be bounded, got {count}")]
    TooFewPlanes {
        /// How many planes were given.
        count: usize,
    },
    /// The combination of evaluator and bounded-medium model has no implementation.
    #[error("method {method} cannot evaluate a bounded medium with {model}: {reason}")]
    Unsupported {
        /// The evaluator's name.
        method: &'static str,
        /// The bounded-medium path model.
        model: &'static str,
        /// Why.
        reason: &'static str,
    },
}
