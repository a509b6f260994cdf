//! The plan view: a mission's world with every layer, as `render`, `plan` and `run`
//! draw it.

use super::*;

/// What to draw in a plan view.
#[derive(Debug, Clone)]
pub struct PlanViewOptions {
    /// Time of the current field, seconds from mission start.
    pub t_s: f64,
    /// Longer side of the plot area, pixels.
    pub plot_px: f64,
    pub title: String,
}

/// Cut `s` to at most `n` characters, marking the cut.
pub(super) fn ellipsis(s: &str, n: usize) -> String {
    if s.chars().count() <= n {
        s.to_string()
    } else {
        let cut: String = s.chars().take(n.saturating_sub(1)).collect();
        format!("{cut}\u{2026}")
    }
}

/// The world plan view of a mission: bathymetry, contours, currents at mid-band depth,
/// obstacles, areas, start, and beside the plot the legends, north arrow and scale
/// bar (kept off the map so they never hide an area). Callers add trajectories
/// (`polyline`, `segments`, `markers`) and then `finish`.
pub fn plan_view(m: &Mission, q: &dyn WorldQuery, opts: &PlanViewOptions) -> Option<Svg> {
    let w = m.world.as_ref()?;
    let (left, top) = (78.0, 46.0);
    let frame = Frame::fit(w.x, w.y, opts.plot_px, left, top);
    let bar_h = (frame.height_px * 0.3).clamp(90.0, 200.0);
    // Legends (2 bars + captions) then north arrow and scale bar, in the right margin.
    let margin_h = 22.0 + 2.0 * bar_h + 58.0 + 40.0 + 110.0;
    let width = left + frame.width_px + 150.0;
    let height = top + frame.height_px.max(margin_h) + 56.0;
    let mut svg = Svg::new(frame, width, height);
    svg.text_px(
        left,
        26.0,
        16.0,
        "start",
        "#111111",
        &ellipsis(&opts.title, 96),
    );

    let cells = 160usize;
    let (cols, rows) = if frame.width_px >= frame.height_px {
        (
            cells,
            ((cells as f64 * frame.height_px / frame.width_px).round() as usize).max(2),
        )
    } else {
        (
            ((cells as f64 * frame.width_px / frame.height_px).round() as usize).max(2),
            cells,
        )
    };
    let g = DepthGrid::sample(q, w, cols, rows);
    let flat = g.max_m - g.min_m < 0.5;
    let (dlo, dhi) = depth_scale(&g);
    svg.begin_clip();
    bathymetry(&mut svg, &g, 24);
    contours(&mut svg, w, &g, nice_step(g.max_m - g.min_m, 12.0));
    let band_mid = m
        .vehicle
        .as_ref()
        .map_or(0.0, |v| (v.altitude[0] + v.altitude[1]) / 2.0);
    let depth_at =
        |x: f64, y: f64| (q.seafloor_depth_m(x, y) - band_mid).clamp(w.depth[0], w.depth[1]);
    let vmax = q.max_current_mps();
    // Colours span the speeds drawn (this time and depth), for contrast.
    let drawn = current_arrows(&mut svg, w, q, &depth_at, opts.t_s, 22, 0.0);
    obstacles(&mut svg, &w.obstacles);
    areas(&mut svg, m);
    tasks(&mut svg, m);
    if let Some(v) = &m.vehicle {
        if let Some(r) = &v.recovery {
            svg.markers(
                &[[r.x, r.y]],
                Marker::Diamond,
                14.0,
                &Style::stroke("#111111", 1.2).filled("#7ad151"),
            );
        }
        start_marker(&mut svg, v.start.x, v.start.y, v.start.heading, "start");
    }
    svg.end_clip();
    axes(&mut svg);

    let lx = left + frame.width_px + 22.0;
    let mut y = top + 22.0;
    if flat {
        svg.text_px(lx, y - 8.0, 12.0, "start", "#222222", "seafloor");
        svg.text_px(
            lx,
            y + 8.0,
            11.0,
            "start",
            "#444444",
            &format!("flat, {:.0} m deep", g.min_m),
        );
        y += 40.0;
    } else {
        let label = |v: f64| format!("{v:.0} m");
        let legend = Legend {
            ramp: DEPTH_RAMP,
            title: "seafloor depth",
            lo: dlo,
            hi: dhi,
            label: &label,
        };
        colour_bar(&mut svg, lx, y, bar_h, &legend);
        y += bar_h + 58.0;
    }
    if vmax > 0.0 && drawn > 0.0 {
        let label = |v: f64| format!("{v:.2} m/s");
        let legend = Legend {
            ramp: SPEED_RAMP,
            title: "current speed",
            lo: 0.0,
            hi: drawn,
            label: &label,
        };
        colour_bar(&mut svg, lx, y, bar_h, &legend);
        let t_h = opts.t_s / 3600.0;
        svg.text_px(
            lx,
            y + bar_h + 20.0,
            10.0,
            "start",
            "#444444",
            &format!("at t = {t_h:.1} h,"),
        );
        svg.text_px(
            lx,
            y + bar_h + 33.0,
            10.0,
            "start",
            "#444444",
            "mid-band depth",
        );
        y += bar_h + 40.0;
    } else {
        svg.text_px(lx, y, 12.0, "start", "#222222", "currents");
        svg.text_px(lx, y + 16.0, 11.0, "start", "#444444", "none");
        y += 30.0;
    }
    let bottom = (top + frame.height_px).max(y + 110.0);
    north_arrow(&mut svg, lx + 20.0, bottom - 100.0);
    scale_bar(&mut svg, lx, bottom - 5.0, 110.0);
    Some(svg)
}
