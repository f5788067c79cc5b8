//! An event criterion's aggregate over `[[events]]` is the mean of the per-event ratios at
//! the scenario's largest and smallest shares (1e6, 1e-6), and gamma counts it; shares past
//! them (1e308, whose sum overflowed the plain mean, and 5e-324, whose products underflowed
//! it) are refused by the scenario, and the mean itself is right for any finite positive
//! shares (model::objectives' and run::optimize::problem's tests).

use std::process::Command;

use serde_json::Value;

/// Two events of share `share` (the paper's bump at 30 and 60 km/h), the mean aggregate.
fn scenario(share: &str) -> String {
    format!(
        "[objectives]\naggregate = \"mean\"\n\n\
         [[events]]\nname = \"bump 30\"\nspeed_km_h = 30\nshare = {share}\n\n\
         [[events]]\nname = \"bump 60\"\nspeed_km_h = 60\nshare = {share}\n"
    )
}

fn optimize(file: &std::path::Path, method: &str, out: &std::path::Path) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_silentblock"))
        .arg("optimize")
        .arg(file)
        .args([
            "--method",
            method,
            "--budget",
            "64",
            "--backend",
            "cpu",
            "--json",
            "--out",
        ])
        .arg(out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "{method}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn huge_and_tiny_shares_give_the_mean_of_the_ratios_and_gamma_counts_it() {
    let dir = std::env::temp_dir().join(format!("silentblock-aggregate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for share in ["1e6", "1e-6", "1"] {
        let file = dir.join(format!("shares-{share}.toml"));
        std::fs::write(&file, scenario(share)).unwrap();
        for method in ["cmaes", "goal"] {
            let out = dir.join(format!("run-{share}-{method}"));
            let _ = std::fs::remove_dir_all(&out);
            let v = optimize(&file, method, &out);
            let r4 = v["relative_to_c0"]["r4"].as_f64();
            let per_event: Vec<f64> = v["per_event"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| e["relative_to_c0"]["r4"].as_f64().unwrap())
                .collect();
            let mean = (per_event[0] + per_event[1]) / 2.0;
            let r4 = r4.unwrap_or_else(|| panic!("share {share}, {method}: r4 {v}"));
            assert!(
                (r4 - mean).abs() <= 1e-12,
                "share {share}, {method}: {r4} vs {mean}"
            );
            // gamma (goals 0, weights 1) is the largest ratio, r4's included.
            let worst = v["relative_to_c0"]
                .as_object()
                .unwrap()
                .values()
                .map(|x| x.as_f64().unwrap())
                .fold(f64::NEG_INFINITY, f64::max);
            let gamma = v["gamma"].as_f64().unwrap();
            assert!(
                (gamma - worst).abs() <= 1e-12,
                "share {share}, {method}: {gamma} vs {worst}"
            );
            assert!(gamma >= r4);
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}
