//! Upload, rejection with the reason, re-task and abort against a real firmware process.

mod e2e_support;

use std::process::Command as Cmd;
use std::time::Duration;

use auvplan::link_host::{StatusWatch, request};
use auvplan_core::link::{Ack, Command, Mode, mission_id};
use auvplan_core::tables::crc32;
use auvplan_core::{DecodeErrorKind, Section};
use e2e_support::*;

const T: Duration = Duration::from_secs(10);

#[test]
fn e2e_upload_ack_reject_retask_abort() {
    let name = vehicle("upload");
    let dir = scratch("upload");
    let (_toml, auvt) = mission_files(&dir, "F a1 & F a2");
    let tables = std::fs::read(&auvt).unwrap();
    let l = link(&name);
    let _fw = firmware(&name, None);
    let watch = StatusWatch::new(&l).unwrap();

    let ack = request(&l, Command::Upload, &tables, T).unwrap();
    let id = mission_id(&tables);
    assert_eq!(ack, Ack::Accepted { mission_id: id });
    let st = expect_status(&watch, T, "the mission to load", |s| s.mission_id == id);
    assert!(st.mode.is_active(), "{st:?}");

    // A plain upload during a mission is refused.
    let ack = request(&l, Command::Upload, &tables, T).unwrap();
    assert!(matches!(ack, Ack::Busy { .. }), "{ack:?}");

    // A corrupted re-task (one flipped byte) is rejected with the CRC reason...
    let mut bad = tables.clone();
    bad[40] ^= 0x40;
    let ack = request(&l, Command::Replace, &bad, T).unwrap();
    let Ack::Decode(e) = &ack else {
        panic!("expected a decode error, got {ack:?}")
    };
    assert_eq!(e.section, Section::Header);
    assert!(matches!(e.kind, DecodeErrorKind::CrcMismatch { .. }), "{e}");
    assert!(ack.to_string().contains("CRC32 mismatch"), "{ack}");

    // ... and one with a correct CRC but a bad field names the section and field.
    let mut bad = tables.clone();
    // The DFA section's `initial` is past `num_states`: find the DFA body by decoding.
    let c = auvplan_core::tables::Container::decode(&tables).unwrap();
    let body = c.section(Section::Dfa).unwrap();
    let off = body.as_ptr() as usize - tables.as_ptr() as usize;
    bad[off + 5] = 0xff; // initial: u16 after num_props u8, num_states u16, num_letters u16
    bad[off + 6] = 0x7f;
    let n = bad.len();
    let crc = crc32(&bad[..n - 4]);
    bad[n - 4..].copy_from_slice(&crc.to_le_bytes());
    let ack = request(&l, Command::Replace, &bad, T).unwrap();
    let Ack::Decode(e) = &ack else {
        panic!("expected a decode error, got {ack:?}")
    };
    assert_eq!(
        (e.section, e.field.as_str()),
        (Section::Dfa, "initial"),
        "{e}"
    );

    // The mission in progress was not disturbed.
    let st = expect_status(&watch, T, "a status after the rejections", |s| {
        s.uploads_rejected >= 3
    });
    assert_eq!(st.mission_id, id);
    assert!(st.mode.is_active(), "{st:?}");

    // The CLI prints the reason and exits 2.
    let bad_path = dir.join("bad.auvt");
    std::fs::write(&bad_path, &bad).unwrap();
    let out = Cmd::new(bin_dir().join("auvplan"))
        .args([
            "upload",
            bad_path.to_str().unwrap(),
            "--vehicle",
            &name,
            "--replace",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("dfa section, field `initial`"), "{err}");

    // A valid re-task is accepted; abort sends the vehicle to its safe behaviour.
    let (_t2, auvt2) = mission_files(&scratch("upload2"), "F a2");
    let tables2 = std::fs::read(&auvt2).unwrap();
    let ack = request(&l, Command::Replace, &tables2, T).unwrap();
    assert_eq!(
        ack,
        Ack::Accepted {
            mission_id: mission_id(&tables2)
        }
    );
    let out = Cmd::new(bin_dir().join("auvplan"))
        .args(["abort", "--vehicle", &name])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    expect_status(&watch, T, "aborted", |s| s.mode == Mode::Aborted);
    // After an abort a plain upload is accepted again.
    let ack = request(&l, Command::Upload, &tables, T).unwrap();
    assert_eq!(ack, Ack::Accepted { mission_id: id });
}

#[test]
fn e2e_upload_without_a_vehicle_times_out() {
    let l = link(&vehicle("nobody"));
    let err = request(&l, Command::Upload, b"x", Duration::from_millis(500)).unwrap_err();
    assert!(err.to_string().contains("no answer"), "{err}");
}
