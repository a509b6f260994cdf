//! Any bytes must decode to an error or to a world whose queries are total: finite
//! answers at any point (NaN and infinities included), labels within the areas, and
//! validity checks and propagation that never panic.
//!
//! Input: `[world_len: u32 LE][world section][vehicle_len: u8][vehicle section][query
//! floats...]`. A vehicle section that does not decode is replaced by a fixed valid
//! one, so the world queries are exercised either way.
#![no_main]

use auvplan_core::vehicle::{Fix, Helm, Surfacing, VehicleParams, VehicleState, propagate};
use auvplan_core::world::{MAX_CURRENT_MPS, World};
use libfuzzer_sys::fuzz_target;

const FALLBACK: VehicleParams = VehicleParams {
    max_speed_mps: 2.5,
    cruise_speed_mps: 1.5,
    max_accel_mps2: 0.2,
    max_decel_mps2: 0.5,
    max_turn_rate_rad_s: 0.2,
    max_depth_rate_mps: 1.0,
    dt_s: 1.0,
    altitude_min_m: 5.0,
    altitude_max_m: 30.0,
    clearance_m: 5.0,
    nav_uncertainty_m: 0.0,
    visit_areas: 0,
    avoid_areas: 0,
    endurance_s: None,
    recovery_m: None,
    recovery_by_s: None,
    start: VehicleState {
        x_m: 10.0,
        y_m: 10.0,
        depth_m: 5.0,
        heading_rad: 0.5,
        speed_mps: 0.0,
        t_s: 0.0,
    },
    min_control_speed_mps: 0.5,
    buoyancy_rate_mps: 0.1,
    nav_gap_s: 5.0,
    energy_wh: None,
    reserve: 0.2,
    hotel_w: 30.0,
    propulsion_w_at_cruise: 15.0,
    surfacing: Surfacing::OFF,
    start_fix: Fix::FRESH,
    start_task: auvplan_core::world::Task::OUTSIDE,
};

/// Query values: each 4 bytes are either a raw f32 (any bit pattern) or, when the
/// low bit is clear, a fraction placing the value inside `[lo, hi]` widened by 10%.
struct Queries<'a> {
    bytes: &'a [u8],
    pos: usize,
}

impl Queries<'_> {
    fn next(&mut self, lo: f32, hi: f32) -> f32 {
        let b = self.bytes.get(self.pos..self.pos + 4);
        self.pos += 4;
        let Some(b) = b else {
            return 0.5 * (lo + hi);
        };
        let raw = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        if raw & 1 == 1 {
            f32::from_bits(raw)
        } else {
            let f = (raw >> 1) as f32 / (u32::MAX >> 1) as f32;
            let w = hi - lo;
            lo - 0.1 * w + 1.2 * w * f
        }
    }
}

fn exercise(w: &World<'_>, p: &VehicleParams, q: &mut Queries<'_>) {
    let b = w.bounds();
    let (xl, xh) = (b.x_m[0], b.x_m[1]);
    let (yl, yh) = (b.y_m[0], b.y_m[1]);
    let (dl, dh) = (b.depth_m[0], b.depth_m[1]);
    let (t0, t1) = w.current_time_range_s();
    let areas = w.num_areas();
    for _ in 0..8 {
        let (x, y, d) = (q.next(xl, xh), q.next(yl, yh), q.next(dl, dh));
        let t = q.next(t0, t1 + 1.0);
        let floor = w.seafloor_depth_m(x, y);
        assert!(floor.is_finite(), "seafloor at ({x}, {y}) = {floor}");
        let [u, v] = w.current_mps(x, y, d, t);
        assert!(
            u.abs() <= MAX_CURRENT_MPS && v.abs() <= MAX_CURRENT_MPS,
            "current ({u}, {v}) at ({x}, {y}, {d}, {t})"
        );
        let l = w.label(x, y, d);
        assert!(
            areas >= 64 || l >> areas == 0,
            "label {l:#x} with {areas} areas"
        );
        let c = w.obstacle_clearance_m(x, y, d);
        assert!(!c.is_nan() || !(x.is_finite() && y.is_finite() && d.is_finite()));
        let s = VehicleState {
            x_m: x,
            y_m: y,
            depth_m: d,
            heading_rad: q.next(0.0, 6.3),
            speed_mps: q.next(0.0, p.max_speed_mps),
            t_s: t,
        };
        let _ = w.check_state(p, &s, true);
        let _ = w.check_state(p, &s, false);
        let _ = w.band_depth_range_m(p, x, y);
        let e = VehicleState {
            x_m: q.next(xl, xh),
            y_m: q.next(yl, yh),
            ..s
        };
        let _ = w.check_segment(p, &s, &e, false);
        let _ = w.check_leg(p, &s, &e);
        let _ = w.step_label(p, Some(&s), &e);
    }
    // Propagation from the validated start: the state stays finite and within limits.
    let mut s = p.start;
    let mut reached = false;
    for i in 0..200 {
        let helm = Helm {
            heading_rad: q.next(0.0, 6.3),
            speed_mps: q.next(0.0, p.max_speed_mps),
            depth_m: q.next(dl, dh),
        };
        let mut out = VehicleState::default();
        propagate(p, w, &s, &helm, &mut out);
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
        reached = w.band_reached_after(p, &out, reached);
        let _ = w.check_segment(p, &s, &out, reached);
        let _ = w.label(out.x_m, out.y_m, out.depth_m);
        s = out;
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((len, rest)) = data.split_first_chunk::<4>() else {
        return;
    };
    let len = (u32::from_le_bytes(*len) as usize).min(rest.len());
    let (world, rest) = rest.split_at(len);
    let Ok(w) = World::decode(world) else {
        return;
    };
    let (vlen, rest) = rest
        .split_first()
        .map_or((0, &[][..]), |(n, r)| (*n as usize, r));
    let vlen = vlen.min(rest.len());
    let (vehicle, queries) = rest.split_at(vlen);
    let p = VehicleParams::decode(vehicle).unwrap_or(FALLBACK);
    let mut q = Queries {
        bytes: queries,
        pos: 0,
    };
    exercise(&w, &p, &mut q);
});
