//! The `mocap-codec` binary end to end on small synthetic files (the real clips are covered
//! through the library in the other test crates).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/units").join(name)
}

fn mocap_codec(args: &[&str]) -> Output {
    let output = Command::new(env!("CARGO_BIN_EXE_mocap-codec")).args(args).output().unwrap();
    assert!(output.status.success(), "{args:?}: {}", String::from_utf8_lossy(&output.stderr));
    output
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

const METRES: &str = "standing-1.7m-in-metres.bvh";

#[test]
fn a_bvh_in_metres_read_as_cm_is_flagged_by_info_and_eval() {
    let bvh = fixture(METRES);
    let bvh = bvh.to_str().unwrap();

    let info = text(&mocap_codec(&["info", bvh]).stdout);
    assert!(info.contains("rest_height_cm: 1.7"), "{info}");
    assert!(info.contains("unit_warning: \"rest height 1.700 cm is implausible"), "{info}");
    assert!(info.contains("--unit-cm"), "{info}");

    let json: serde_json::Value =
        serde_json::from_slice(&mocap_codec(&["info", bvh, "--json"]).stdout).unwrap();
    assert!((json["rest_height_cm"].as_f64().unwrap() - 1.7).abs() < 1e-9);
    assert!(json["unit_warning"].as_str().unwrap().contains("--unit-cm 100"));

    let eval = mocap_codec(&["eval", bvh, "--codec", "lossless"]);
    let warning = text(&eval.stderr);
    assert!(
        warning.contains("warning: standing-1.7m-in-metres: rest height 1.700 cm"),
        "{warning}"
    );
    assert!(warning.contains("--unit-cm"), "{warning}");

    let eval_json = mocap_codec(&["eval", bvh, "--codec", "lossless", "--json"]);
    let report: serde_json::Value = serde_json::from_slice(&eval_json.stdout).unwrap();
    assert!((report["rest_height_cm"].as_f64().unwrap() - 1.7).abs() < 1e-9);
    assert!(report["unit_warning"].as_str().unwrap().contains("--unit-cm"));
}

#[test]
fn the_same_bvh_with_its_unit_given_has_no_warning() {
    let bvh = fixture(METRES);
    let args = ["info", bvh.to_str().unwrap(), "--unit-cm", "100"];
    let info = text(&mocap_codec(&args).stdout);
    assert!(info.contains("rest_height_cm: 170"), "{info}");
    assert!(!info.contains("unit_warning"), "{info}");

    let json: serde_json::Value =
        serde_json::from_slice(&mocap_codec(&[&args[..], &["--json"]].concat()).stdout).unwrap();
    assert!(json["unit_warning"].is_null());

    let eval = mocap_codec(&["eval", args[1], "--unit-cm", "100", "--codec", "lossless"]);
    assert!(!text(&eval.stderr).contains("warning"), "{}", text(&eval.stderr));
}

#[test]
fn a_reader_that_goes_away_ends_the_command_quietly() {
    // `… | true`: the reader has exited long before the command writes, so every write fails
    // with a closed pipe. `println!` would panic there; the command is to stop with status 0
    // and nothing on standard error, as Unix tools do.
    let script = r#"{ sleep 0.3; "$0" codecs; echo "status $?" >&2; } | true"#;
    let output = Command::new("sh")
        .args(["-c", script, env!("CARGO_BIN_EXE_mocap-codec")])
        .output()
        .unwrap();
    assert_eq!(text(&output.stderr), "status 0\n");
}
