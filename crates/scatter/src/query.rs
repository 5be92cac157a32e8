//! The JSON-line query of `crepuscular inscatter`: one segment O→P of a view ray, its medium
//! and its light, answered with the in-scattered radiance or a message naming what is wrong.
//!
//! A query is `{"o":[x,y,z], "p":[x,y,z], "light":[x,y,z], "intensity":I, "kt":k,
//! "albedo":a, "phase":"hg:0.7", "method":"gl16-f32"}` and its answer one line `{"value":v}`
//! or `{"error":"…"}`, where v = albedo·kt·I·∫₀^{|OP|} p(cos α) e^{−kt(r+x)}/r² dx in an unbounded
//! medium (X = O + xω, ω = (P − O)/|OP|, r = |X − S|, cos α = ((X − S)/r)·(−ω)). Every field
//! is required and unknown fields are refused. [`answer_bytes`] answers any bytes, also those
//! that are not UTF-8, so that a batch goes on past a bad line.

use glam::DVec3;
use serde::Deserialize;

use crate::{Method, Phase, try_gamma};

/// One query line.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Query {
    /// Camera position O.
    pub o: [f64; 3],
    /// Visible point P.
    pub p: [f64; 3],
    /// Point light position S.
    pub light: [f64; 3],
    /// Radiant intensity I, W/sr.
    pub intensity: f64,
    /// Extinction kt per scene unit.
    pub kt: f64,
    /// Albedo in [0, 1].
    pub albedo: f64,
    /// Phase function as [`Phase::parse`] reads it.
    pub phase: String,
    /// Evaluator as [`Method::parse`] reads it.
    pub method: String,
}

/// The radiance of one query, or a message naming what is wrong.
pub fn evaluate(q: &Query) -> Result<f64, String> {
    let method = Method::parse(&q.method).map_err(|e| format!("method: {e}"))?;
    let phase = Phase::parse(&q.phase).map_err(|e| format!("phase: {e}"))?;
    if !(q.intensity.is_finite() && q.intensity >= 0.0) {
        return Err(format!(
            "intensity = {} is invalid: it must be finite and >= 0",
            q.intensity
        ));
    }
    if !(0.0..=1.0).contains(&q.albedo) {
        return Err(format!(
            "albedo = {} is invalid: it must be within [0, 1]",
            q.albedo
        ));
    }
    let (o, p, s) = (
        DVec3::from_array(q.o),
        DVec3::from_array(q.p),
        DVec3::from_array(q.light),
    );
    for (name, v) in [("o", o), ("p", p), ("light", s)] {
        if !v.is_finite() {
            return Err(format!("{name} = {v} is invalid: it must be finite"));
        }
    }
    let op = p - o;
    let l = op.length();
    if !l.is_finite() {
        return Err(format!(
            "|p - o| = {l} overflows: coordinates are too large"
        ));
    }
    if l == 0.0 {
        // An empty segment scatters nothing; still check the medium.
        if !(q.kt.is_finite() && q.kt >= 0.0) {
            return Err(format!(
                "kt = {} is invalid: it must be finite and >= 0",
                q.kt
            ));
        }
        return Ok(0.0);
    }
    let dir = op / l;
    let g = try_gamma(method, &phase, q.kt, o, dir, 0.0, l, s).map_err(|e| e.to_string())?;
    let value = q.albedo * q.kt * q.intensity * g;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(format!(
            "the result is not finite ({value}): inputs are out of the representable range"
        ))
    }
}

/// The answer line (without its line end) to one query line.
pub fn answer(line: &str) -> String {
    let result = serde_json::from_str::<Query>(line)
        .map_err(|e| format!("malformed query: {e}"))
        .and_then(|q| evaluate(&q));
    match result {
        Ok(v) => serde_json::json!({ "value": v }).to_string(),
        Err(e) => serde_json::json!({ "error": e }).to_string(),
    }
}

/// [`answer`] for a line read as bytes: a line that is not UTF-8 is answered with an error
/// naming the first bad byte's offset, so a batch goes on with the lines after it.
pub fn answer_bytes(line: &[u8]) -> String {
    match std::str::from_utf8(line) {
        Ok(text) => answer(text),
        Err(e) => serde_json::json!({
            "error": format!(
                "malformed query: the line is not UTF-8 (invalid byte at offset {})",
                e.valid_up_to()
            )
        })
        .to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = r#"{"o":[0,0,0],"p":[0,0,5],"light":[1,1,2],"intensity":2,"kt":0.3,"albedo":0.8,"phase":"hg:0.5","method":"gl16"}"#;

    #[test]
    fn a_valid_query_gets_a_positive_value() {
        let a: serde_json::Value = serde_json::from_str(&answer(GOOD)).unwrap();
        let v = a["value"].as_f64().expect("a value");
        assert!(v > 0.0 && v.is_finite(), "{a}");
    }

    #[test]
    fn a_non_utf8_line_gets_an_error_naming_the_byte() {
        let mut line = GOOD.as_bytes().to_vec();
        line.insert(10, 0xff);
        let a: serde_json::Value = serde_json::from_str(&answer_bytes(&line)).unwrap();
        let e = a["error"].as_str().expect("an error");
        assert!(e.contains("not UTF-8") && e.contains("offset 10"), "{e}");
    }
}
