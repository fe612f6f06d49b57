//! `tpj plan --format json` reports what the jerk-limited refinement did: its guide,
//! dents, rounds, integration steps and whether the last resort (a uniform slow-down)
//! was taken, and every guide planned with its outcome; the torque method has no
//! refinement. On the shipped default path the jerk
//! plan needs dents and no slow-down, and it is no faster than the torque-only plan.

use std::process::Command;

fn plan(args: &[&str]) -> serde_json::Value {
    let out = Command::new(env!("CARGO_BIN_EXE_tpj"))
        .env(
            "TPJ_ROBOTS_DIR",
            concat!(env!("CARGO_MANIFEST_DIR"), "/../../robots"),
        )
        .args(["plan", "--format", "json"])
        .args(args)
        .output()
        .expect("tpj runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON on stdout")
}

#[test]
fn plan_json_reports_the_refinement() {
    let torque = plan(&[]);
    assert!(torque["refinement"].is_null(), "{}", torque["refinement"]);
    let jerk = plan(&["--method", "jerk", "--jerk-max", "250"]);
    let r = &jerk["refinement"];
    assert!(r["guide"].is_string(), "{r}");
    assert!(r["dents"].as_u64().unwrap() > 0, "{r}");
    assert!(r["rounds"].as_u64().unwrap() >= 1, "{r}");
    assert!(r["integration_steps"].as_u64().unwrap() > 1000, "{r}");
    assert_eq!(r["slowed_down"], false, "{r}");
    assert_eq!(r["scale"], 1.0, "{r}");
    assert!(jerk["duration_s"].as_f64().unwrap() >= torque["duration_s"].as_f64().unwrap());
    // The guide that gave the result is among those planned, with the plan's duration.
    let guides = r["guides"].as_array().expect("the guides planned");
    let winner = guides
        .iter()
        .find(|g| g["guide"] == r["guide"] && g["outcome"] == "planned")
        .unwrap_or_else(|| panic!("{r}"));
    let planned = winner["duration_s"].as_f64().unwrap();
    assert!(
        (planned - jerk["duration_s"].as_f64().unwrap()).abs() < 1e-9,
        "{winner}"
    );
    for g in guides {
        let outcome = g["outcome"].as_str().unwrap();
        assert!(["planned", "behind", "failed"].contains(&outcome), "{g}");
        assert_eq!(g["error"].is_string(), outcome == "failed", "{g}");
    }
}
