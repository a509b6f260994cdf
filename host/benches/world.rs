//! World and vehicle query costs: `cargo bench -p auvplan --bench world`.
//!
//! Each figure is the median over 7 runs of ns per call, over 4096 varied inputs, on a
//! 2 km x 2 km peaks + gyres world; the baseline is a bare bilinear lookup on a plain
//! `&[f32]` in the same run.

use std::hint::black_box;
use std::time::Instant;

use auvplan::mission::Mission;
use auvplan::world::{WorldData, vehicle_params};
use auvplan_core::vehicle::{Helm, VehicleState, propagate};

/// The world model's test world (2 km, peaks seafloor with 2 m uncertainty, gyres,
/// a sphere and a box, three areas).
const MISSION: &str = include_str!("../../missions/test-worlds/peaks-gyres-2km.toml");

const INPUTS: usize = 4096;
const REPEATS: usize = 100;
const RUNS: usize = 7;

fn median_ns(mut f: impl FnMut(usize) -> f32) -> f64 {
    let mut runs: Vec<f64> = (0..RUNS)
        .map(|_| {
            let t = Instant::now();
            let mut acc = 0.0f32;
            for _ in 0..REPEATS {
                for i in 0..INPUTS {
                    acc += f(i);
                }
            }
            black_box(acc);
            t.elapsed().as_nanos() as f64 / (REPEATS * INPUTS) as f64
        })
        .collect();
    runs.sort_by(f64::total_cmp);
    runs[RUNS / 2]
}

/// The baseline: bilinear interpolation straight off a slice, no view, no clamping.
fn bare_bilinear(v: &[f32], nx: usize, dx: f32, x: f32, y: f32) -> f32 {
    let (fx, fy) = (x / dx, y / dx);
    let (i, j) = (fx as usize, fy as usize);
    let (wx, wy) = (fx - i as f32, fy - j as f32);
    let a = v[j * nx + i] + (v[j * nx + i + 1] - v[j * nx + i]) * wx;
    let b = v[(j + 1) * nx + i] + (v[(j + 1) * nx + i + 1] - v[(j + 1) * nx + i]) * wx;
    a + (b - a) * wy
}

fn main() {
    let m: Mission = match toml::from_str(MISSION) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("bench mission: {e}");
            std::process::exit(2);
        }
    };
    let (data, params) = match (
        WorldData::from_mission(&m),
        m.vehicle.as_ref().map(vehicle_params),
    ) {
        (Ok(d), Some(Ok(p))) => (d, p),
        _ => {
            eprintln!("bench mission does not build");
            std::process::exit(2);
        }
    };
    let t = Instant::now();
    let compiled = match data.compile() {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let compile_ms = t.elapsed().as_secs_f64() * 1e3;
    let world = match compiled.world() {
        Ok(w) => w,
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    };
    let c = &data.currents;
    println!(
        "world section: {} bytes ({:.1} KiB): seafloor {}x{}, currents {}x{}x{}x{} (emit + decode {:.2} ms)",
        compiled.bytes().len(),
        compiled.bytes().len() as f64 / 1024.0,
        data.seafloor.nx,
        data.seafloor.ny,
        c.nx,
        c.ny,
        c.depths_m.len(),
        c.times_s.len(),
        compile_ms,
    );

    let mut x: u64 = 0x1234_5678;
    let mut rnd = || {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (x >> 40) as f32 / (1u64 << 24) as f32
    };
    let states: Vec<VehicleState> = (0..INPUTS)
        .map(|_| {
            let (px, py) = (rnd() * 1990.0, rnd() * 1990.0);
            let floor = world.seafloor_depth_m(px, py);
            VehicleState {
                x_m: px,
                y_m: py,
                depth_m: (floor - 5.0 - 25.0 * rnd()).max(0.0),
                heading_rad: rnd() * std::f32::consts::TAU,
                speed_mps: rnd() * 2.5,
                t_s: rnd() * 43200.0,
            }
        })
        .collect();
    let helms: Vec<Helm> = (0..INPUTS)
        .map(|_| Helm {
            heading_rad: rnd() * std::f32::consts::TAU,
            speed_mps: rnd() * 2.5,
            depth_m: rnd() * 250.0,
        })
        .collect();
    let g = &data.seafloor;

    let base = median_ns(|i| {
        let s = black_box(&states[i]);
        bare_bilinear(&g.values, g.nx as usize, g.dx_m, s.x_m, s.y_m)
    });
    let sea = median_ns(|i| {
        let s = black_box(&states[i]);
        world.seafloor_depth_m(s.x_m, s.y_m)
    });
    let cur = median_ns(|i| {
        let s = black_box(&states[i]);
        world.current_mps(s.x_m, s.y_m, s.depth_m, s.t_s)[0]
    });
    let prop = median_ns(|i| {
        let mut out = VehicleState::default();
        propagate(
            &params,
            &world,
            black_box(&states[i]),
            black_box(&helms[i]),
            &mut out,
        );
        out.x_m
    });
    let check = median_ns(|i| {
        let s = black_box(&states[i]);
        world.check_state(&params, s, true).is_ok() as u8 as f32
    });
    let label = median_ns(|i| {
        let s = black_box(&states[i]);
        world.label(s.x_m, s.y_m, s.depth_m) as f32
    });
    let clear = median_ns(|i| {
        let s = black_box(&states[i]);
        world.obstacle_clearance_m(s.x_m, s.y_m, s.depth_m)
    });
    println!("median of {RUNS} runs, ns per call over {INPUTS} inputs:");
    for (name, ns) in [
        ("baseline: bare bilinear on &[f32]", base),
        ("World::seafloor_depth_m", sea),
        ("World::current_mps (4-D)", cur),
        ("vehicle::propagate", prop),
        ("World::check_state (2 obstacles)", check),
        ("World::obstacle_clearance_m", clear),
        ("World::label (3 areas)", label),
    ] {
        println!("  {name:<36} {ns:8.2} ns  ({:5.1}x baseline)", ns / base);
    }
}
