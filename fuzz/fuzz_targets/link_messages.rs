//! Any bytes, read as each link message the way the transport maps them (the
//! `#[repr(C)]` struct's bytes in memory, fields little-endian on the vehicle), must
//! validate to an error or to a checked view that keeps the documented ranges: finite
//! fields, headings normalised to [0, 2pi), known codes. An accepted view re-encoded
//! through the message's constructor must validate to the same view, and rendering an
//! ack must not panic.
//!
//! Input: the bytes of every message type are read from the start of the input (zero
//! padded), so one input exercises all five validators.
#![no_main]

use auvplan_core::Section;
use auvplan_core::link::{
    Ack, Command, FIELD_LEN, HelmMsg, Mode, NavMsg, StatusMsg, UploadAck, UploadRequest,
};
use libfuzzer_sys::fuzz_target;

const TAU: f32 = core::f32::consts::TAU;

/// Little-endian fields from the input, zero past its end.
struct Fields<'a> {
    data: &'a [u8],
    at: usize,
}

impl Fields<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut b = [0u8; N];
        for (i, d) in b.iter_mut().enumerate() {
            *d = self.data.get(self.at + i).copied().unwrap_or(0);
        }
        self.at += N;
        b
    }
    fn u32(&mut self) -> u32 {
        u32::from_le_bytes(self.take())
    }
    fn u64(&mut self) -> u64 {
        u64::from_le_bytes(self.take())
    }
    fn i64(&mut self) -> i64 {
        i64::from_le_bytes(self.take())
    }
    fn f32(&mut self) -> f32 {
        f32::from_le_bytes(self.take())
    }
}

fn fields(data: &[u8]) -> Fields<'_> {
    Fields { data, at: 0 }
}

fn nav(data: &[u8]) {
    let mut r = fields(data);
    let m = NavMsg {
        seq: r.u64(),
        t_s: r.f32(),
        x_m: r.f32(),
        y_m: r.f32(),
        depth_m: r.f32(),
        heading_rad: r.f32(),
        speed_mps: r.f32(),
        altitude_m: r.f32(),
        altitude_valid: r.u32(),
    };
    let Ok(n) = m.validate() else { return };
    let s = n.state;
    assert!(s.t_s >= 0.0 && s.t_s.is_finite(), "{n:?}");
    assert!(s.x_m.abs() <= 1.0e7 && s.y_m.abs() <= 1.0e7, "{n:?}");
    assert!((-50.0..=12_000.0).contains(&s.depth_m), "{n:?}");
    assert!((0.0..TAU).contains(&s.heading_rad), "{n:?}");
    assert!((-20.0..=50.0).contains(&s.speed_mps), "{n:?}");
    assert_eq!(n.altitude_m.is_some(), m.altitude_valid == 1);
    if let Some(a) = n.altitude_m {
        assert!((-100.0..=12_000.0).contains(&a), "{n:?}");
    }
    assert_eq!(n.seq, m.seq);
    let again = NavMsg::new(n.seq, &n.state, n.altitude_m).validate();
    assert_eq!(again, Ok(n), "re-encoded nav");
}

fn helm(data: &[u8]) {
    let mut r = fields(data);
    let m = HelmMsg {
        seq: r.u64(),
        nav_seq: r.u64(),
        t_s: r.f32(),
        heading_rad: r.f32(),
        speed_mps: r.f32(),
        depth_m: r.f32(),
        mode: r.u32(),
        vehicle_mode: r.u32(),
    };
    let Ok(h) = m.validate() else { return };
    assert!(h.t_s >= 0.0 && h.t_s.is_finite(), "{h:?}");
    assert!((0.0..TAU).contains(&h.helm.heading_rad), "{h:?}");
    assert!((0.0..=50.0).contains(&h.helm.speed_mps), "{h:?}");
    assert!((-50.0..=12_000.0).contains(&h.helm.depth_m), "{h:?}");
    assert_eq!(h.mode.code(), m.mode);
    let again = HelmMsg::new(h.seq, h.nav_seq, h.t_s, &h.helm, h.mode)
        .with_vehicle_mode(h.vehicle_mode)
        .validate();
    assert_eq!(again, Ok(h), "re-encoded helm");
}

fn status(data: &[u8]) {
    let mut r = fields(data);
    let m = StatusMsg {
        seq: r.u64(),
        t_s: r.f32(),
        mode: r.u32(),
        dfa_state: r.u32(),
        dfa_distance: r.u32(),
        replans: r.u32(),
        plan_steps: r.u32(),
        step_index: r.u32(),
        last_error: r.u32(),
        mission_id: r.u32(),
        uploads_accepted: r.u32(),
        uploads_rejected: r.u32(),
        restarts: r.u32(),
        cross_track_m: r.f32(),
        nav_age_s: r.f32(),
        mode_since_t_s: r.f32(),
        cycle_cpu_max_s: r.f32(),
    };
    let Ok(s) = m.validate() else { return };
    assert!(s.t_s >= 0.0 && s.t_s.is_finite(), "{s:?}");
    assert!(
        s.cross_track_m >= 0.0 && s.cross_track_m.is_finite(),
        "{s:?}"
    );
    assert!(s.nav_age_s >= 0.0 && s.nav_age_s.is_finite(), "{s:?}");
    assert!(
        s.mode_since_t_s >= 0.0 && s.mode_since_t_s.is_finite(),
        "{s:?}"
    );
    assert!(
        s.cycle_cpu_max_s >= 0.0 && s.cycle_cpu_max_s.is_finite(),
        "{s:?}"
    );
    assert_eq!(Mode::from_code(s.mode.code()), Some(s.mode));
    assert!(!s.mode.name().is_empty() && !s.last_error.name().is_empty());
    // No constructor: the status is published field by field, so re-encode that way.
    let again = StatusMsg {
        seq: s.seq,
        t_s: s.t_s,
        mode: s.mode.code(),
        dfa_state: s.dfa_state,
        dfa_distance: s.dfa_distance,
        replans: s.replans,
        plan_steps: s.plan_steps,
        step_index: s.step_index,
        last_error: s.last_error.code(),
        mission_id: s.mission_id,
        uploads_accepted: s.uploads_accepted,
        uploads_rejected: s.uploads_rejected,
        restarts: s.restarts,
        cross_track_m: s.cross_track_m,
        nav_age_s: s.nav_age_s,
        mode_since_t_s: s.mode_since_t_s,
        cycle_cpu_max_s: s.cycle_cpu_max_s,
    };
    assert_eq!(again, m, "a valid status is its own encoding");
}

fn request(data: &[u8]) {
    let mut r = fields(data);
    let m = UploadRequest {
        command: r.u32(),
        payload_crc: r.u32(),
        payload_len: r.u64(),
    };
    let Ok(c) = m.validate() else {
        assert!(m.command > 2, "{m:?}");
        return;
    };
    assert_eq!(c.code(), m.command);
    let again = UploadRequest::new(c, &[]).validate();
    assert_eq!(again, Ok(c));
    let _: Command = c;
}

fn ack(data: &[u8]) {
    let mut r = fields(data);
    let mut m = UploadAck {
        code: r.u32(),
        detail: r.u32(),
        section: r.u32(),
        index: r.u32(),
        kind: r.u32(),
        field_len: r.u32(),
        values: [r.i64(), r.i64(), r.i64()],
        field: [0; FIELD_LEN],
    };
    m.field = r.take();
    let Ok(a) = m.validate() else { return };
    // Rendering is what the host shows the operator: it must not panic.
    let text = a.to_string();
    assert!(!text.is_empty());
    let again = match &a {
        Ack::Accepted { mission_id } => UploadAck::accepted(*mission_id),
        Ack::AcceptedNotSaved { mission_id } => UploadAck::accepted_not_saved(*mission_id),
        Ack::Aborted => UploadAck::aborted(),
        Ack::Busy { mode } => UploadAck::busy(*mode),
        Ack::BadRequest => UploadAck::bad_request(),
        Ack::Unauthorized { reason } => UploadAck::unauthorized(*reason),
        Ack::TooLarge { len, capacity } => UploadAck::too_large(*len, *capacity),
        Ack::Decode(e) => {
            assert!(Section::from_id(e.section.id()) == Some(e.section));
            assert!(e.field.len() <= FIELD_LEN);
            assert!(text.contains(e.section.name()), "{text}");
            // The field path is a borrowed `&'static str` in a `DecodeError`, so
            // re-encode by clearing what validation ignores instead.
            let mut c = m;
            c.detail = 0;
            let n = e.field.len();
            for b in c.field.iter_mut().skip(n) {
                *b = 0;
            }
            c
        }
    };
    assert_eq!(again.validate(), Ok(a), "re-encoded ack");
}

fuzz_target!(|data: &[u8]| {
    nav(data);
    helm(data);
    status(data);
    request(data);
    ack(data);
});
