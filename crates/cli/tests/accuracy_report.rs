//! End-to-end test of `crepuscular accuracy --json --plot`: every evaluator × phase row is
//! present with the documented fields, the GPU evaluators (homogeneous and height fog) meet
//! their budget, and the plot is a PNG of the documented size.

use std::process::Command;

#[test]
fn json_report_has_every_row_and_the_plot_is_written() {
    let dir = std::env::temp_dir().join(format!("crepuscular-accuracy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("accuracy.png");
    let out = Command::new(env!("CARGO_BIN_EXE_crepuscular"))
        .args(["accuracy", "--json", "--plot"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<serde_json::Value> = serde_json::from_slice(&out.stdout).unwrap();
    let methods = [
        "taylor4",
        "gl8",
        "gl16",
        "gl8-f32",
        "gl16-f32",
        "exact",
        "log-gl16x2",
        "log-gl16x2-f32",
    ];
    let phases = [
        "isotropic",
        "rayleigh",
        "hg:0.3",
        "hg:0.7",
        "hg:0.9",
        "hazy",
        "murky",
    ];
    // Plus the height-fog rows (docs/math.md §12): two evaluators per phase and the sun's.
    assert_eq!(
        rows.len(),
        methods.len() * phases.len() + 2 * phases.len() + 1
    );
    for p in phases {
        for m in ["height-gl16", "height-gl16-f32"] {
            let row = rows
                .iter()
                .find(|r| r["method"] == m && r["phase"] == p)
                .unwrap_or_else(|| panic!("row {m} {p} missing"));
            // The target for the GPU's f32 height-fog evaluator, and f64 within it.
            assert!(row["max"].as_f64().unwrap() <= 3e-3, "{row}");
            assert!(row["max"].as_f64() >= row["median"].as_f64());
        }
    }
    let sun = rows
        .iter()
        .find(|r| r["method"] == "height-sun-gl16")
        .expect("the sun's height-fog row");
    // Gauss–Legendre on parts of ≤ 4 depths of a smooth integrand: far below 1e-6.
    assert!(sun["max"].as_f64().unwrap() <= 1e-6, "{sun}");
    for m in methods {
        for p in phases {
            let row = rows
                .iter()
                .find(|r| r["method"] == m && r["phase"] == p)
                .unwrap_or_else(|| panic!("row {m} {p} missing"));
            for key in ["max", "p99", "median", "ns"] {
                let v = row[key].as_f64().unwrap_or_else(|| panic!("{m} {p} {key}"));
                assert!(v.is_finite() && v >= 0.0, "{m} {p} {key} = {v}");
            }
            // max ≥ p99 ≥ median by construction.
            assert!(row["max"].as_f64() >= row["p99"].as_f64());
            assert!(row["p99"].as_f64() >= row["median"].as_f64());
            if m == "gl16-f32" {
                // The GPU evaluator's budget (docs/math.md §9).
                assert!(row["max"].as_f64().unwrap() <= 3e-3, "{row}");
            }
            if m == "taylor4" && p == "hg:0.9" {
                // The paper's evaluator is wrong by ~100% for forward scattering (docs/math.md §8).
                assert!(row["median"].as_f64().unwrap() > 0.5, "{row}");
            }
        }
    }
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (1200, 800));
    // Not a blank canvas: some pixels differ from white.
    let rgb = img.to_rgb8();
    assert!(rgb.pixels().filter(|p| p.0 != [255, 255, 255]).count() > 10_000);
    std::fs::remove_dir_all(&dir).ok();
}
