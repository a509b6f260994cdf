//! Keeps the no_std smoke binary's embedded table in sync with the host compiler.
//! `UPDATE_GOLDEN=1 cargo test -p auvplan-tests --test nostd_table` rewrites it.

use std::path::PathBuf;

fn golden_path() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("nostd-smoke/coverage2.auvt")
}

fn compile_coverage2() -> Vec<u8> {
    auvplan_tests::dfa_only_tables("F a & F b", &["a", "b"])
}

#[test]
fn smoke_table_matches_the_compiler() {
    let fresh = compile_coverage2();
    let path = golden_path();
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&path, &fresh).unwrap();
    }
    let committed = std::fs::read(&path).expect("golden table missing: run with UPDATE_GOLDEN=1");
    assert_eq!(
        committed, fresh,
        "nostd-smoke/coverage2.auvt is stale: run with UPDATE_GOLDEN=1"
    );
    let t = auvplan_core::tables::Tables::decode(&committed).unwrap();
    assert_eq!(t.dfa.num_states(), 4);
}
