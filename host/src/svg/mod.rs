//! A small, dependency-free SVG writer for plan views, with the layers `render`, `plan`
//! and `run` share: bathymetry shading and contours, current arrows, obstacles, areas,
//! start marker, scale bar, north arrow and axes; plus `polyline`, `segments` and
//! `markers` for trajectories and motion trees.
//!
//! World frame: x east, y north (metres); the picture has north up.

use std::fmt::Write as _;

use crate::mission::{Mission, ObstacleSpec, WorldQuery, WorldSpec};

mod layers;
mod plan_view;
mod tables_view;
mod writer;

pub use layers::*;
pub use plan_view::*;
pub use tables_view::{TablesView, tables_plan_svg};
pub use writer::*;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nice_steps() {
        assert_eq!(nice_step(2000.0, 5.0), 500.0);
        assert_eq!(nice_step(100.0, 5.0), 20.0);
        assert_eq!(nice_step(60.0, 12.0), 5.0);
    }

    #[test]
    fn frame_is_north_up() {
        let fr = Frame::fit([0.0, 100.0], [0.0, 50.0], 200.0, 10.0, 20.0);
        assert_eq!(fr.px([0.0, 50.0]), [10.0, 20.0]);
        assert_eq!(fr.px([100.0, 0.0]), [210.0, 120.0]);
    }

    #[test]
    fn ramp_ends_and_escape() {
        assert_eq!(DEPTH_RAMP.at(0.0), "#def3f7");
        assert_eq!(DEPTH_RAMP.at(1.0), "#0c2656");
        assert_eq!(DEPTH_RAMP.at(f64::NAN), "#def3f7");
        assert_eq!(esc("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }

    #[test]
    fn polyline_segments_markers_write_paths() {
        let fr = Frame::fit([0.0, 10.0], [0.0, 10.0], 100.0, 0.0, 0.0);
        let mut s = Svg::new(fr, 100.0, 100.0);
        s.polyline(&[[0.0, 0.0], [10.0, 10.0]], &Style::stroke("red", 2.0));
        s.segments(
            &[([0.0, 0.0], [5.0, 5.0])],
            &Style::stroke("blue", 1.0).dashed("2 2"),
        );
        s.markers(&[[5.0, 5.0]], Marker::Cross, 4.0, &Style::stroke("k", 1.0));
        let out = s.finish();
        assert!(out.contains("d=\"M0 100 L100 0\""), "{out}");
        assert!(out.contains("M0 100L50 50"), "{out}");
        assert!(out.contains("stroke-dasharray=\"2 2\""));
        assert!(out.contains("M48 48L52 52"), "{out}");
        assert!(out.ends_with("</svg>\n"));
    }
}
