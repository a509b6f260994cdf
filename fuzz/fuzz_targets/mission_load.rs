//! Any text must load to a mission or to an error naming the file and, where it has
//! one, a line and column inside the text. A loaded mission is validated, its world
//! built (grids capped so no input takes long) and checked through the core, and its
//! vehicle converted, all without a panic.
#![no_main]

use std::path::Path;

use auvplan::mission::{
    CurrentsSpec, Mission, SeafloorSpec, WorldModel, parse_mission, validate, validate_world,
};
use auvplan::world::vehicle_params;
use libfuzzer_sys::fuzz_target;

/// Keeps the world builder fast: at most ~33 x 33 seafloor nodes and 16 bumps, and
/// one period of a few gyres. The checks under test do not depend on grid size.
fn cap_grids(m: &mut Mission) {
    let Some(w) = m.world.as_mut() else {
        return;
    };
    let extent = (w.x[1] - w.x[0]).abs().max((w.y[1] - w.y[0]).abs());
    if let SeafloorSpec::Peaks {
        features,
        resolution,
        ..
    } = &mut w.seafloor
    {
        *features = (*features).min(16);
        let floor = extent / 32.0;
        *resolution =
            Some(resolution.map_or(floor, |r| if r.is_finite() { r.max(floor) } else { r }));
    }
    if let CurrentsSpec::Gyres {
        count, duration_h, ..
    } = &mut w.currents
    {
        *count = count.map(|c| c.min(4));
        *duration_h = None;
    }
}

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz.toml");
    let lines = text.lines().count() + 1;
    let mut file = match parse_mission(path, text) {
        Ok(f) => f,
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.starts_with("fuzz.toml"),
                "error does not name the file: {msg}"
            );
            for p in e.problems() {
                if let Some(at) = p.at {
                    assert!(
                        at.line >= 1 && at.line <= lines && at.col >= 1,
                        "{at} in {lines} lines: {msg}"
                    );
                }
            }
            return;
        }
    };
    for p in validate(&file) {
        let _ = p.message.len();
    }
    if let Some(v) = &file.mission.vehicle {
        let _ = vehicle_params(v);
    }
    cap_grids(&mut file.mission);
    if let Ok(model) = WorldModel::build(&file.mission)
        && let Ok(view) = model.view()
    {
        let _ = validate_world(&file, &view);
    }
});
