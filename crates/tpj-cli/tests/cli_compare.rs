//! `tpj compare --format json` on the shipped default robot and path: every method's row
//! is there, within its limits, and the durations are ordered as the methods promise.

use std::process::Command;

#[test]
fn compare_json_has_every_method_within_limits_and_ordered_durations() {
    let out = Command::new(env!("CARGO_BIN_EXE_tpj"))
        .env(
            "TPJ_ROBOTS_DIR",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots"),
        )
        .args(["compare", "--format", "json", "--no-plots"])
        .output()
        .expect("tpj runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    let methods = v["methods"].as_array().expect("methods");
    let names: Vec<&str> = methods
        .iter()
        .map(|m| m["method"].as_str().unwrap())
        .collect();
    assert_eq!(
        names,
        ["torque-only (TOPP-RA)", "jerk-limited", "convex reference"]
    );
    let values = |m: &serde_json::Value, key: &str| -> Vec<f64> {
        m[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    let duration: Vec<f64> = methods
        .iter()
        .map(|m| m["duration_s"].as_f64().unwrap())
        .collect();
    // The torque-only plan is the time-optimal one under the weaker constraints.
    assert!(
        duration[1] > duration[0] && duration[2] > duration[0],
        "{duration:?}"
    );
    for m in methods {
        for f in values(m, "peak_torque_fraction") {
            assert!(f <= 1.0 + 1e-6, "{}: torque {f}", m["method"]);
        }
    }
    for m in &methods[1..] {
        for f in values(m, "peak_jerk_fraction") {
            assert!(f <= 1.0 + 1e-6, "{}: jerk {f}", m["method"]);
        }
        // Table III: the jerk-limited methods cut torque rate on joints 1-3.
        for r in &values(m, "istr_reduction_pct")[..3] {
            assert!(*r > 60.0, "{}: ISTR reduction {r}%", m["method"]);
        }
    }
    // The torque-only baseline is far beyond the jerk limit somewhere.
    assert!(
        values(&methods[0], "peak_jerk_fraction")
            .iter()
            .any(|f| *f > 10.0)
    );
    let base_reduction = values(&methods[0], "istr_reduction_pct");
    assert!(base_reduction.iter().all(|r| r.abs() < 1e-9));
}
