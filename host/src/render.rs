//! `auvplan render`: a mission's world as an SVG plan view.

use std::path::Path;
use std::process::ExitCode;

use crate::mission::{CheckedMission, MissionError};
use crate::pipeline::Pipeline;
use crate::svg::{PlanViewOptions, plan_view};

/// Why a render failed.
#[derive(Debug)]
pub enum RenderError {
    Mission(MissionError),
    /// The mission has no `[world]` to draw.
    NoWorld,
    BadTime(f64),
}

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RenderError::Mission(e) => write!(f, "{e}"),
            RenderError::NoWorld => write!(f, "world: the mission has no [world] table to draw"),
            RenderError::BadTime(t) => write!(f, "--time: expected finite hours >= 0, found {t}"),
        }
    }
}

impl std::error::Error for RenderError {}

/// The plan view of a checked mission at `time_h` hours, as SVG text.
pub fn render_svg(c: &CheckedMission, time_h: f64) -> Result<String, RenderError> {
    if !(time_h.is_finite() && time_h >= 0.0) {
        return Err(RenderError::BadTime(time_h));
    }
    let m = &c.file.mission;
    let model = c.world.as_ref().ok_or(RenderError::NoWorld)?;
    let view = model.view().map_err(|e| {
        RenderError::Mission(MissionError::Invalid {
            path: c.file.path.clone(),
            problems: vec![c.file.problem(&e.path, e.message)],
        })
    })?;
    let opts = PlanViewOptions {
        t_s: time_h * 3600.0,
        plot_px: 720.0,
        title: format!("{}: {}", m.name, m.spec),
    };
    let svg = plan_view(m, &view, &opts).ok_or(RenderError::NoWorld)?;
    Ok(svg.finish())
}

/// Load, validate and render `mission` to `out`: exit 0, or 2 on bad input.
pub fn render_command(mission: &Path, out: &Path, time_h: f64) -> ExitCode {
    let result = Pipeline::load(mission)
        .map_err(RenderError::Mission)
        .and_then(|p| p.into_checked().ok_or(RenderError::NoWorld))
        .and_then(|c| render_svg(&c, time_h));
    match result {
        Ok(svg) => match std::fs::write(out, svg) {
            Ok(()) => {
                println!("wrote {}", out.display());
                ExitCode::SUCCESS
            }
            Err(e) => {
                eprintln!("{}: cannot write the SVG: {e}", out.display());
                ExitCode::from(2)
            }
        },
        Err(e) => {
            eprintln!("{e}");
            ExitCode::from(2)
        }
    }
}
