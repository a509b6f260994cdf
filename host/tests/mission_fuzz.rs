//! Mangled mission files never panic the loader or validation: each gives a mission
//! or an error that names the file.

use std::path::Path;

use auvplan::mission::{parse_mission, validate};
use proptest::prelude::*;

fn starter() -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("../missions/starter.toml");
    std::fs::read_to_string(p).unwrap()
}

fn check(text: &str) {
    let path = Path::new("fuzz.toml");
    match parse_mission(path, text) {
        Ok(file) => {
            for p in validate(&file) {
                assert!(!p.message.is_empty());
            }
        }
        Err(e) => assert!(e.to_string().starts_with("fuzz.toml"), "{e}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn splice_into_starter(at in 0usize..2500, cut in 0usize..12, insert in "[-0-9a-z.=\\[\\]{}\",# \n]{0,8}") {
        let base = starter();
        let mut at = at.min(base.len());
        while !base.is_char_boundary(at) {
            at -= 1;
        }
        let mut end = (at + cut).min(base.len());
        while !base.is_char_boundary(end) {
            end -= 1;
        }
        let text = format!("{}{}{}", &base[..at], insert, &base[end..]);
        check(&text);
    }

    #[test]
    fn arbitrary_text(text in "\\PC{0,200}") {
        check(&text);
    }
}
