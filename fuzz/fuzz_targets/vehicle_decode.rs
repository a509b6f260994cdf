//! Any bytes must decode to an error or to vehicle parameters that pass their own
//! validation, re-encode to the same bytes' meaning, and propagate without a panic,
//! staying finite and within the decoded limits for any helm set-point.
#![no_main]

use auvplan_core::le::SliceSink;
use auvplan_core::vehicle::{Helm, VehicleParams, VehicleState, propagate_with};
use libfuzzer_sys::fuzz_target;

fn f32_at(data: &[u8], i: usize) -> f32 {
    match data.get(i * 4..i * 4 + 4) {
        Some(b) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        None => 0.0,
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(p) = VehicleParams::decode(data) else {
        return;
    };
    p.validate()
        .expect("decoded params fail their own validation");
    let mut buf = [0u8; 512];
    let mut sink = SliceSink::new(&mut buf);
    p.emit(&mut sink).expect("fits 512 bytes");
    let n = sink.len;
    let again = VehicleParams::decode(&buf[..n]).expect("re-encoded params decode");
    assert_eq!(again, p);

    let mut s = p.start;
    for i in 0..300 {
        // Helm from the input bytes (any bit pattern), cycling.
        let k = i * 3;
        let helm = Helm {
            heading_rad: f32_at(data, k % 32),
            speed_mps: f32_at(data, (k + 1) % 32),
            depth_m: f32_at(data, (k + 2) % 32).abs() % 1000.0,
        };
        let mut out = VehicleState::default();
        propagate_with(&p, |_, _, _, _| [0.3, -0.2], &s, &helm, &mut out);
        assert!(
            out.x_m.is_finite() && out.y_m.is_finite() && out.depth_m.is_finite(),
            "step {i}: {out:?}"
        );
        assert!(
            out.speed_mps >= 0.0 && out.speed_mps <= p.max_speed_mps,
            "{out:?}"
        );
        assert!(
            (0.0..core::f32::consts::TAU).contains(&out.heading_rad),
            "{out:?}"
        );
        assert!(out.depth_m >= 0.0, "{out:?}");
        s = out;
    }
});
