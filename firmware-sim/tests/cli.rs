//! The vehicle binary's command line: bad arguments end with exit 2 and a message
//! naming the argument and what was expected, before any link is opened.
//! (Also what makes `cargo test --workspace` build this binary for the end-to-end
//! tests in `tests/`.)

use std::process::Command;

fn firmware(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_auvplan-firmware-sim"))
        .args(args)
        .output()
        .expect("running auvplan-firmware-sim");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn zero_tables_buffer_is_refused_with_the_range() {
    let (code, err) = firmware(&["--max-tables-bytes", "0"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--max-tables-bytes 0: expected 1..="), "{err}");
}

#[test]
fn state_dir_that_is_a_file_is_named() {
    let file = std::env::current_exe().unwrap();
    let (code, err) = firmware(&["--state-dir", &file.display().to_string()]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--state-dir"), "{err}");
}

#[test]
fn unknown_argument_is_refused_by_name() {
    let (code, err) = firmware(&["--no-such-flag"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--no-such-flag"), "{err}");
}
