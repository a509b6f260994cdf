//! Plan and run plots: the mission's world plan view with roadmap, motion tree,
//! planned path and driven path drawn over it.

use crate::mission::{Mission, WorldModel};
use crate::svg::{Marker, PlanViewOptions, Style, plan_view};

/// What to draw over the world, in local metres.
#[derive(Debug, Default, Clone)]
pub struct Overlay {
    pub roadmap: Vec<([f64; 2], [f64; 2])>,
    pub tree: Vec<([f64; 2], [f64; 2])>,
    pub planned: Vec<[f64; 2]>,
    pub driven: Vec<[f64; 2]>,
    pub waypoints: Vec<[f64; 2]>,
    /// Where re-plans happened.
    pub replans: Vec<[f64; 2]>,
}

/// The world of `m` with `overlay`, as SVG; `None` when the mission has no world.
pub fn mission_plot(
    m: &Mission,
    model: &WorldModel,
    title: &str,
    overlay: &Overlay,
) -> Result<Option<String>, String> {
    let view = model.view().map_err(|e| e.to_string())?;
    let opts = PlanViewOptions {
        t_s: 0.0,
        plot_px: 760.0,
        title: title.to_string(),
    };
    let Some(mut svg) = plan_view(m, &view, &opts) else {
        return Ok(None);
    };
    svg.begin_clip();
    svg.begin_layer("roadmap");
    svg.segments(
        &overlay.roadmap,
        &Style::stroke("#ffffff", 0.5).opacity(0.35),
    );
    svg.end_layer();
    svg.begin_layer("tree");
    svg.segments(&overlay.tree, &Style::stroke("#f5f5f5", 0.7).opacity(0.8));
    svg.end_layer();
    svg.begin_layer("planned");
    // A dark casing under the path keeps it readable over any shade of blue.
    svg.polyline(
        &overlay.planned,
        &Style::stroke("#0b1a2a", 4.5).opacity(0.6),
    );
    svg.polyline(&overlay.planned, &Style::stroke("#ffd54f", 2.4));
    svg.markers(
        &overlay.waypoints,
        Marker::Circle,
        5.0,
        &Style::stroke("#0b1a2a", 1.0).filled("#ffd54f"),
    );
    svg.end_layer();
    svg.begin_layer("driven");
    svg.polyline(
        &overlay.driven,
        &Style::stroke("#00e5ff", 1.8).dashed("5 3"),
    );
    svg.markers(
        &overlay.replans,
        Marker::Diamond,
        9.0,
        &Style::stroke("#0b1a2a", 1.0).filled("#ff4081"),
    );
    svg.end_layer();
    svg.end_clip();
    Ok(Some(svg.finish()))
}
