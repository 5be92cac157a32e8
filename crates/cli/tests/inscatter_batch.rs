//! End-to-end test of `crepuscular inscatter` in batch mode: the built binary reads JSON lines
//! on stdin and answers one line per query, errors included.

use std::io::Write;
use std::process::{Command, Stdio};

use scatter::{DVec3, Method, Phase, gamma};

fn run_batch(input: &str, extra: &[&str]) -> Vec<serde_json::Value> {
    run_batch_bytes(input.as_bytes(), extra)
}

fn run_batch_bytes(input: &[u8], extra: &[&str]) -> Vec<serde_json::Value> {
    let mut child = Command::new(env!("CARGO_BIN_EXE_crepuscular"))
        .arg("inscatter")
        .args(extra)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn crepuscular");
    child.stdin.take().unwrap().write_all(input).unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "exit status {:?}", out.status);
    String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).expect("each answer is one JSON line"))
        .collect()
}

#[test]
fn batch_answers_every_line_and_reports_errors() {
    let good = r#"{"o":[0,0,0],"p":[10,0,0],"light":[4,1.5,0],"intensity":2,"kt":0.3,"albedo":0.8,"phase":"hg:0.7","method":"gl16-f32"}"#;
    let lines = [
        good.to_string(),
        good.replace("gl16-f32", "quadrature"),
        "{not json".to_string(),
        good.replace(r#""kt":0.3,"#, ""),
        good.replace(r#""kt":0.3"#, r#""kt":-1"#),
        good.replace("hg:0.7", "hg:1.5"),
        good.replace("hg:0.7", "fog"),
        good.replace("gl16-f32", "gl12"),
        good.replace(r#""albedo":0.8"#, r#""albedo":2"#),
        good.replace(r#""o":[0,0,0]"#, r#""o":[1e308,0,0]"#),
        good.replace(r#""intensity":2,"#, r#""intensity":2,"colour":1,"#),
        good.replace(r#""p":[10,0,0]"#, r#""p":[0,0,0]"#),
    ];
    let answers = run_batch(&(lines.join("\n") + "\n"), &[]);
    assert_eq!(answers.len(), lines.len());

    // The value is albedo·kt·I·Γ, Γ from the library.
    let g = gamma(
        Method::Gl16F32,
        &Phase::HenyeyGreenstein { g: 0.7 },
        0.3,
        DVec3::ZERO,
        DVec3::X,
        0.0,
        10.0,
        DVec3::new(4.0, 1.5, 0.0),
    );
    let v0 = answers[0]["value"].as_f64().unwrap();
    assert!((v0 - 0.8 * 0.3 * 2.0 * g).abs() <= 1e-12 * v0, "{v0}");
    let v1 = answers[1]["value"].as_f64().unwrap();
    // gl16-f32 against quadrature on an ordinary ray: within the GPU budget 3e−3.
    assert!((v0 - v1).abs() <= 3e-3 * v1, "{v0} vs {v1}");

    let expect_error = [
        (2, "malformed"),
        (3, "kt"),
        (4, "kt"),
        (5, "asymmetry g"),
        (6, "unknown phase"),
        (7, "gl12"),
        (8, "albedo"),
        (9, "overflow"),
        (10, "colour"),
    ];
    for (i, needle) in expect_error {
        let e = answers[i]["error"]
            .as_str()
            .unwrap_or_else(|| panic!("line {i} should be an error: {}", answers[i]));
        assert!(
            e.contains(needle),
            "line {i}: {e:?} should mention {needle}"
        );
    }
    assert_eq!(answers[11]["value"].as_f64(), Some(0.0));
}

/// Issue 12: one line that is not UTF-8 used to end the batch, so the lines after it were
/// never answered. It gets an error of its own, and every later line its answer.
#[test]
fn a_line_that_is_not_utf8_is_answered_and_the_batch_goes_on() {
    let good = r#"{"o":[0,0,0],"p":[10,0,0],"light":[4,1.5,0],"intensity":2,"kt":0.3,"albedo":0.8,"phase":"isotropic","method":"gl16"}"#;
    let mut input = Vec::new();
    input.extend_from_slice(good.as_bytes());
    input.extend_from_slice(b"\n{\"o\":[0,0,0],\"p\":\"\xff\xfe\"}\r\n");
    input.extend_from_slice(good.as_bytes());
    input.extend_from_slice(b"\r\n");
    input.extend_from_slice(good.as_bytes());
    let answers = run_batch_bytes(&input, &[]);
    assert_eq!(answers.len(), 4, "{answers:?}");
    let e = answers[1]["error"].as_str().expect("line 2 is an error");
    assert!(e.contains("not UTF-8"), "{e}");
    for i in [0, 2, 3] {
        assert!(
            answers[i]["value"].as_f64().is_some_and(|v| v > 0.0),
            "line {}: {}",
            i + 1,
            answers[i]
        );
    }
}

#[test]
fn single_query_from_flags() {
    let out = Command::new(env!("CARGO_BIN_EXE_crepuscular"))
        .args([
            "inscatter",
            "--o",
            "0,0,0",
            "--p",
            "5,0,0",
            "--light",
            "2,-1,0",
            "--kt",
            "0.1",
            "--phase",
            "rayleigh",
            "--method",
            "exact",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let expected = 0.1
        * gamma(
            Method::Exact,
            &Phase::Rayleigh,
            0.1,
            DVec3::ZERO,
            DVec3::X,
            0.0,
            5.0,
            DVec3::new(2.0, -1.0, 0.0),
        );
    let got = v["value"].as_f64().unwrap();
    assert!(
        (got - expected).abs() <= 1e-12 * expected,
        "{got} vs {expected}"
    );
    // A bad flag value fails with a message and a non-zero status.
    let out = Command::new(env!("CARGO_BIN_EXE_crepuscular"))
        .args([
            "inscatter",
            "--o",
            "0,0,0",
            "--p",
            "5,0,0",
            "--light",
            "2,1,0",
            "--kt",
            "-3",
        ])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("kt"));
}
