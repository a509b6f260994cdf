//! The link messages as little-endian bytes, for the network (shared memory moves the
//! `repr(C)` values themselves). `emit` writes every field in declaration order;
//! `parse` reads them back into the raw message, which the receiver then validates as
//! it would one from shared memory.

use super::*;

/// A little-endian writer over a fixed array.
struct W<'a> {
    out: &'a mut [u8],
    at: usize,
}

impl W<'_> {
    fn put(&mut self, b: &[u8]) {
        if let Some(d) = self.out.get_mut(self.at..self.at + b.len()) {
            d.copy_from_slice(b);
        }
        self.at += b.len();
    }
}

/// A little-endian reader; `parse` checks the length first, so reads never run short.
struct R<'a> {
    b: &'a [u8],
    at: usize,
}

impl R<'_> {
    fn take<const N: usize>(&mut self) -> [u8; N] {
        let mut a = [0u8; N];
        if let Some(s) = self.b.get(self.at..self.at + N) {
            a.copy_from_slice(s);
        }
        self.at += N;
        a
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

fn reader<'a>(b: &'a [u8], len: usize, field: &'static str) -> Result<R<'a>, LinkError> {
    if b.len() == len {
        Ok(R { b, at: 0 })
    } else {
        Err(LinkError::OutOfRange { field })
    }
}

/// Bytes of each message on the network.
pub const STATUS_LEN: usize = core::mem::size_of::<StatusMsg>();
pub const NAV_LEN: usize = core::mem::size_of::<NavMsg>();
pub const HELM_LEN: usize = core::mem::size_of::<HelmMsg>();
pub const ACK_LEN: usize = core::mem::size_of::<UploadAck>();

impl StatusMsg {
    pub fn emit(&self) -> [u8; STATUS_LEN] {
        let mut out = [0u8; STATUS_LEN];
        let mut w = W {
            out: &mut out,
            at: 0,
        };
        w.put(&self.seq.to_le_bytes());
        w.put(&self.t_s.to_le_bytes());
        for v in [
            self.mode,
            self.dfa_state,
            self.dfa_distance,
            self.replans,
            self.plan_steps,
            self.step_index,
            self.last_error,
            self.mission_id,
            self.uploads_accepted,
            self.uploads_rejected,
            self.restarts,
        ] {
            w.put(&v.to_le_bytes());
        }
        for v in [
            self.cross_track_m,
            self.nav_age_s,
            self.mode_since_t_s,
            self.cycle_cpu_max_s,
        ] {
            w.put(&v.to_le_bytes());
        }
        out
    }

    /// The raw message from exactly [`STATUS_LEN`] bytes (validate it next).
    pub fn parse(b: &[u8]) -> Result<Self, LinkError> {
        let mut r = reader(b, STATUS_LEN, "status")?;
        Ok(StatusMsg {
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
        })
    }
}

impl NavMsg {
    pub fn emit(&self) -> [u8; NAV_LEN] {
        let mut out = [0u8; NAV_LEN];
        let mut w = W {
            out: &mut out,
            at: 0,
        };
        w.put(&self.seq.to_le_bytes());
        for v in [
            self.t_s,
            self.x_m,
            self.y_m,
            self.depth_m,
            self.heading_rad,
            self.speed_mps,
            self.altitude_m,
        ] {
            w.put(&v.to_le_bytes());
        }
        w.put(&self.altitude_valid.to_le_bytes());
        out
    }

    /// The raw message from exactly [`NAV_LEN`] bytes (validate it next).
    pub fn parse(b: &[u8]) -> Result<Self, LinkError> {
        let mut r = reader(b, NAV_LEN, "nav")?;
        Ok(NavMsg {
            seq: r.u64(),
            t_s: r.f32(),
            x_m: r.f32(),
            y_m: r.f32(),
            depth_m: r.f32(),
            heading_rad: r.f32(),
            speed_mps: r.f32(),
            altitude_m: r.f32(),
            altitude_valid: r.u32(),
        })
    }
}

impl HelmMsg {
    pub fn emit(&self) -> [u8; HELM_LEN] {
        let mut out = [0u8; HELM_LEN];
        let mut w = W {
            out: &mut out,
            at: 0,
        };
        w.put(&self.seq.to_le_bytes());
        w.put(&self.nav_seq.to_le_bytes());
        for v in [self.t_s, self.heading_rad, self.speed_mps, self.depth_m] {
            w.put(&v.to_le_bytes());
        }
        w.put(&self.mode.to_le_bytes());
        w.put(&self.vehicle_mode.to_le_bytes());
        out
    }

    /// The raw message from exactly [`HELM_LEN`] bytes (validate it next).
    pub fn parse(b: &[u8]) -> Result<Self, LinkError> {
        let mut r = reader(b, HELM_LEN, "helm")?;
        Ok(HelmMsg {
            seq: r.u64(),
            nav_seq: r.u64(),
            t_s: r.f32(),
            heading_rad: r.f32(),
            speed_mps: r.f32(),
            depth_m: r.f32(),
            mode: r.u32(),
            vehicle_mode: r.u32(),
        })
    }
}

impl UploadAck {
    pub fn emit(&self) -> [u8; ACK_LEN] {
        let mut out = [0u8; ACK_LEN];
        let mut w = W {
            out: &mut out,
            at: 0,
        };
        for v in [
            self.code,
            self.detail,
            self.section,
            self.index,
            self.kind,
            self.field_len,
        ] {
            w.put(&v.to_le_bytes());
        }
        for v in self.values {
            w.put(&v.to_le_bytes());
        }
        w.put(&self.field);
        out
    }

    /// The raw ack from exactly [`ACK_LEN`] bytes (validate it next).
    pub fn parse(b: &[u8]) -> Result<Self, LinkError> {
        let mut r = reader(b, ACK_LEN, "ack")?;
        Ok(UploadAck {
            code: r.u32(),
            detail: r.u32(),
            section: r.u32(),
            index: r.u32(),
            kind: r.u32(),
            field_len: r.u32(),
            values: [r.i64(), r.i64(), r.i64()],
            field: r.take(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_message_round_trips_through_bytes() {
        let s = StatusMsg {
            seq: 1 << 33,
            t_s: 1.5,
            mode: 2,
            dfa_state: 3,
            dfa_distance: 4,
            replans: 5,
            plan_steps: 6,
            step_index: 7,
            last_error: 1,
            mission_id: 0xdead_beef,
            uploads_accepted: 9,
            uploads_rejected: 10,
            restarts: 11,
            cross_track_m: 12.5,
            nav_age_s: 0.25,
            mode_since_t_s: 14.0,
            cycle_cpu_max_s: 0.001,
        };
        assert_eq!(StatusMsg::parse(&s.emit()).unwrap(), s);
        let n = NavMsg {
            seq: 3,
            t_s: 1.0,
            x_m: -2.0,
            y_m: 3.0,
            depth_m: 4.0,
            heading_rad: 0.5,
            speed_mps: 1.5,
            altitude_m: 20.0,
            altitude_valid: 1,
        };
        assert_eq!(NavMsg::parse(&n.emit()).unwrap(), n);
        let h = HelmMsg {
            seq: 4,
            nav_seq: 3,
            t_s: 1.0,
            heading_rad: 0.1,
            speed_mps: 1.2,
            depth_m: 30.0,
            mode: 1,
            vehicle_mode: 2,
        };
        assert_eq!(HelmMsg::parse(&h.emit()).unwrap(), h);
        let a = UploadAck::too_large(5, 4);
        assert_eq!(UploadAck::parse(&a.emit()).unwrap(), a);
        assert!(StatusMsg::parse(&s.emit()[..10]).is_err());
        assert!(UploadAck::parse(&[0; ACK_LEN + 1]).is_err());
    }
}
