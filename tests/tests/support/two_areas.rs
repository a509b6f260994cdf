//! The two-area mission the end-to-end and no-allocation tests fly: a flat 600 m
//! world with a uniform current, `F a1 & F a2` (callers swap the spec).

/// The mission file's text.
pub const TWO_AREAS: &str = r#"
name = "e2e"
spec = "F a1 & F a2"

[world]
x = [0.0, 600.0]
y = [0.0, 600.0]
depth = [0.0, 100.0]

[world.seafloor]
kind = "flat"
mean_depth = 60.0

[world.currents]
kind = "uniform"
velocity = [0.1, 0.05]

[areas]
a1 = { min = [400.0, 400.0, 0.0], max = [500.0, 500.0, 100.0] }
a2 = { min = [100.0, 450.0, 0.0], max = [200.0, 550.0, 100.0] }

[vehicle]
start = { x = 50.0, y = 50.0, depth = 5.0, heading = 45.0, speed = 0.0 }
max_speed = 2.5
cruise_speed = 1.5
max_accel = 0.2
max_decel = 0.5
max_turn_rate = 12.0
max_depth_rate = 1.0
altitude = [5.0, 30.0]
"#;
