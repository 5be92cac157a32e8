//! `bench --compare --json` end to end, through the built binary, on a tiny frame: every key is
//! there, the derived figures follow from the records, and the reference is cached.

use std::process::Command;

#[test]
fn bench_compare_reports_every_mode_and_consistent_derived_figures() {
    // The GPU renderer is what it times; CI has lavapipe.
    if gpu::test_context().is_none() {
        return;
    }
    let target = std::env::temp_dir().join(format!("crepuscular-compare-{}", std::process::id()));
    let run = || {
        let out = Command::new(env!("CARGO_BIN_EXE_crepuscular"))
            .args([
                "bench",
                "stacked-planes",
                "--compare",
                "--size",
                "32x24",
                "--frames",
                "1",
                "--compare-steps",
                "8,64",
                "--compare-maps",
                "256",
                "--reference-spp",
                "64",
                "--json",
            ])
            .env("CARGO_TARGET_DIR", &target)
            .output()
            .expect("runs");
        assert!(
            out.status.success(),
            "bench --compare failed: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).expect("JSON")
    };
    let r = run();
    for key in [
        "scene",
        "width",
        "height",
        "time",
        "adapter",
        "reference",
        "reference_noise",
        "frames",
        "records",
        "exact_method",
        "equal_error",
        "equal_time",
    ] {
        assert!(r.get(key).is_some(), "missing {key}: {r}");
    }
    let records = r["records"].as_array().expect("records");
    let modes: Vec<&str> = records
        .iter()
        .map(|x| x["mode"].as_str().unwrap())
        .collect();
    assert_eq!(modes, ["paper", "exact", "compute", "march", "march"]);
    let ms = |i: usize| records[i]["frame_ms"].as_f64().unwrap();
    let err = |i: usize| records[i]["relative_rmse"].as_f64().unwrap();
    for (i, rec) in records.iter().enumerate() {
        assert!(ms(i) > 0.0 && err(i).is_finite(), "{rec}");
    }
    assert_eq!(records[3]["steps"], 8);
    assert_eq!(records[4]["steps"], 64);
    assert_eq!(records[4]["map_size"], 256);
    // The exact method is the faster of exact and compute.
    let e = r["exact_method"].as_u64().unwrap() as usize;
    assert!(e == 1 || e == 2);
    assert!(ms(e) <= ms(1) && ms(e) <= ms(2));
    let check = |d: &serde_json::Value| {
        let i = d["record"].as_u64().unwrap() as usize;
        assert_eq!(modes[i], "march");
        assert_eq!(d["frame_ms"].as_f64().unwrap(), ms(i));
        assert_eq!(d["relative_rmse"].as_f64().unwrap(), err(i));
        let tr = d["time_ratio"].as_f64().unwrap();
        let er = d["error_ratio"].as_f64().unwrap();
        // Quotients of the records' own numbers: only f64 rounding separates them.
        assert!((tr - ms(i) / ms(e)).abs() <= 1e-12 * tr.abs(), "{d}");
        assert!((er - err(i) / err(e)).abs() <= 1e-12 * er.abs(), "{d}");
        i
    };
    let march: Vec<usize> = (3..records.len()).collect();
    match r["equal_error"].is_null() {
        true => assert!(march.iter().all(|&i| err(i) > err(e))),
        false => {
            let i = check(&r["equal_error"]);
            assert!(err(i) <= err(e));
            assert!(march.iter().all(|&j| err(j) > err(e) || ms(j) >= ms(i)));
        }
    }
    match r["equal_time"].is_null() {
        true => assert!(march.iter().all(|&i| ms(i) > ms(e))),
        false => {
            let i = check(&r["equal_time"]);
            assert!(ms(i) <= ms(e));
            assert!(march.iter().all(|&j| ms(j) > ms(e) || err(j) >= err(i)));
        }
    }
    // The reference was rendered once and cached: a second run reads the same file.
    let reference = r["reference"].as_str().unwrap().to_string();
    assert!(std::path::Path::new(&reference).is_file(), "{reference}");
    assert!(r["reference_noise"].as_f64().unwrap() > 0.0);
    let again = run();
    assert_eq!(again["reference"].as_str().unwrap(), reference);
    assert_eq!(
        again["records"][1]["relative_rmse"],
        r["records"][1]["relative_rmse"]
    );
    let _ = std::fs::remove_dir_all(&target);
}
