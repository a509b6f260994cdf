//! Fig. 3: time against the number of areas, per approach and mission kind.

use super::*;

/// Fig. 3: mean time (solved runs) against n with sd error bars, one path per
/// (approach, kind); no point where every run failed, but a cross on the time-limit
/// line, and under the axis the n from which the series timed out (larger n not
/// run: [`Row::skipped`]), where it ended unsolved otherwise, and where every run was
/// refused before planning (marked "error"). Log-scale y when the means span more than a factor of 20.
/// Where the sweep crosses from the paper's world to the wide one (n > 10), a dotted
/// line says so.
pub fn fig3_svg(rows: &[Row], time_limit_s: f64) -> String {
    let cells = cells(rows);
    let series = series(rows);
    let stops = stops(rows);
    // Per series, the n from which every run timed out (and the larger n not run),
    // and the n where no run solved for another reason (its most common status).
    let mut notes: Vec<(String, String)> = Vec::new();
    for st in &stops {
        let rest = if st.skipped.is_empty() {
            String::new()
        } else {
            format!(", n > {} not run", st.n)
        };
        notes.push((
            st.approach.clone(),
            format!(
                "{}, {}: timed out from n = {}{rest}",
                st.approach,
                st.kind.name(),
                st.n
            ),
        ));
    }
    for (a, k) in &series {
        let us: Vec<Unsolved> = unsolved(rows)
            .into_iter()
            .filter(|u| &u.approach == a && u.kind == *k)
            .collect();
        let Some(first) = us.first() else { continue };
        let ns: Vec<String> = us.iter().map(|u| u.n.to_string()).collect();
        notes.push((
            a.clone(),
            format!(
                "{a}, {}: unsolved at n = {} ({})",
                k.name(),
                ns.join(", "),
                first.statuses.first().map_or("", |s| s.0.as_str())
            ),
        ));
    }
    for (a, k) in &series {
        let ns: Vec<String> = cells
            .iter()
            .filter(|c| &c.approach == a && c.kind == *k && c.all_errors())
            .map(|c| c.n.to_string())
            .collect();
        if !ns.is_empty() {
            notes.push((
                a.clone(),
                format!(
                    "{a}, {}: every run refused before planning at n = {} (the table says why)",
                    k.name(),
                    ns.join(", ")
                ),
            ));
        }
    }
    let w = 1020.0;
    let h = 480.0
        + if notes.is_empty() {
            0.0
        } else {
            14.0 * notes.len() as f64 + 10.0
        };
    let (left, top, pw, ph) = (80.0, 50.0, 590.0, 360.0);
    let frame = Frame {
        x_m: [0.0, pw],
        y_m: [0.0, ph],
        left_px: left,
        top_px: top,
        width_px: pw,
        height_px: ph,
    };
    let mut svg = Svg::new(frame, w, h);
    let n_max = rows.iter().map(|r| r.n).max().unwrap_or(1).max(2) as f64;
    let stats: Vec<(f64, f64)> = cells
        .iter()
        .filter(|c| !c.solved_times.is_empty())
        .map(|c| mean_sd(&c.solved_times))
        .collect();
    let lo = stats
        .iter()
        .map(|(m, s)| (m - s).max(m * 0.5))
        .fold(f64::INFINITY, f64::min)
        .max(1e-3);
    // Some cell where no run solved: its cross sits on the limit line, so show it.
    let any_failed = cells
        .iter()
        .any(|c| c.solved_times.is_empty() && !c.all_errors());
    let hi = stats
        .iter()
        .map(|(m, s)| m + s)
        .fold(0.0f64, f64::max)
        .max(time_limit_s.min(1.0))
        .max(if any_failed { time_limit_s } else { 0.0 });
    let log = stats.iter().map(|s| s.0).fold(0.0f64, f64::max)
        > 20.0 * stats.iter().map(|s| s.0).fold(f64::INFINITY, f64::min)
        || (any_failed
            && time_limit_s > 20.0 * stats.iter().map(|s| s.0).fold(f64::INFINITY, f64::min));
    let (y0, y1) = if log {
        (
            10f64.powf(lo.log10().floor()),
            10f64.powf(hi.log10().ceil()),
        )
    } else {
        (0.0, hi * 1.1)
    };
    let yv = |t: f64| -> f64 {
        if log {
            (t.max(y0).log10() - y0.log10()) / (y1.log10() - y0.log10()) * ph
        } else {
            (t - y0) / (y1 - y0) * ph
        }
    };
    let xv = |n: f64| (n - 0.5) / (n_max + 0.5 - 0.5) * pw;
    // Axes, ticks, grid: a tick at every n, a label at the n the sweep has.
    let mut ns: Vec<usize> = rows.iter().map(|r| r.n).collect();
    ns.sort_unstable();
    ns.dedup();
    let axis = Style::stroke("#333", 1.0);
    svg.polyline(&[[0.0, ph], [0.0, 0.0], [pw, 0.0]], &axis);
    for n in 1..=n_max as usize {
        let x = xv(n as f64);
        let labelled = ns.contains(&n) || ns.is_empty();
        svg.polyline(&[[x, 0.0], [x, if labelled { -5.0 } else { -2.5 }]], &axis);
        if labelled {
            let p = svg.frame.px([x, 0.0]);
            svg.text_px(p[0], p[1] + 18.0, 12.0, "middle", "#333", &n.to_string());
        }
    }
    let mut ticks = Vec::new();
    if log {
        let mut t = y0;
        while t <= y1 * 1.0001 {
            ticks.push(t);
            t *= 10.0;
        }
    } else {
        let step = nice_step(y1 - y0, 6.0);
        let mut t = 0.0;
        while t <= y1 {
            ticks.push(t);
            t += step;
        }
    }
    let grid = Style::stroke("#ddd", 0.7);
    for t in ticks {
        let y = yv(t);
        svg.polyline(&[[0.0, y], [pw, y]], &grid);
        let p = svg.frame.px([0.0, y]);
        let label = if t >= 1.0 || t == 0.0 {
            format!("{t}")
        } else {
            format!("{t:.3}")
                .trim_end_matches('0')
                .trim_end_matches('.')
                .to_string()
        };
        svg.text_px(p[0] - 6.0, p[1] + 4.0, 12.0, "end", "#333", &label);
    }
    svg.text_px(
        left + pw / 2.0,
        top + ph + 40.0,
        13.0,
        "middle",
        "#111",
        "number of areas n",
    );
    // The paper's 2 km world up to n = 10, the 3 km one past it.
    let (paper_n, wide_n) = (
        ns.iter().copied().filter(|&n| n <= PAPER_MAX_N).max(),
        ns.iter().copied().find(|&n| n > PAPER_MAX_N),
    );
    if let (Some(a), Some(b)) = (paper_n, wide_n) {
        let x = xv(0.5 * (a + b) as f64);
        svg.polyline(
            &[[x, 0.0], [x, ph]],
            &Style::stroke("#888", 1.0).dashed("2 3"),
        );
        let p = svg.frame.px([x, ph]);
        svg.text_px(p[0] - 4.0, p[1] + 12.0, 10.0, "end", "#555", "2 km world");
        svg.text_px(p[0] + 4.0, p[1] + 12.0, 10.0, "start", "#555", "3 km world");
    }
    // The time limit, where a run that solved nothing is drawn.
    let y_limit = yv(time_limit_s);
    if any_failed {
        svg.polyline(
            &[[0.0, y_limit], [pw, y_limit]],
            &Style::stroke("#999", 1.0).dashed("5 3"),
        );
        let p = svg.frame.px([pw, y_limit]);
        svg.text_px(
            p[0] - 4.0,
            p[1] - 4.0,
            10.0,
            "end",
            "#555",
            &format!("time limit {time_limit_s} s"),
        );
    }
    svg.raw(&format!(
        "<text x=\"20\" y=\"{:.1}\" font-size=\"13\" text-anchor=\"middle\" fill=\"#111\" transform=\"rotate(-90 20 {:.1})\">time [s]{}</text>",
        top + ph / 2.0,
        top + ph / 2.0,
        if log { " (log scale)" } else { "" }
    ));
    svg.text_px(
        w / 2.0,
        28.0,
        15.0,
        "middle",
        "#111",
        &format!(
            "Planning time vs. number of areas (mean \u{b1} sd over solved runs; limit {time_limit_s} s)"
        ),
    );
    let colours = [
        "#1565c0", "#c62828", "#2e7d32", "#ef6c00", "#6a1b9a", "#00838f", "#5d4037", "#455a64",
    ];
    svg.begin_layer("series");
    let mut approaches: Vec<&str> = Vec::new();
    for (a, _) in &series {
        if !approaches.contains(&a.as_str()) {
            approaches.push(a);
        }
    }
    for (i, (a, k)) in series.iter().enumerate() {
        // One colour per approach; ordered missions dashed.
        let ai = approaches.iter().position(|x| x == a).unwrap_or(0);
        let colour = colours[ai % colours.len()];
        let mut st = Style::stroke(colour, 2.0);
        if *k == Kind::Ordered {
            st = st.dashed("6 4");
        }
        let pts: Vec<[f64; 2]> = cells
            .iter()
            .filter(|c| &c.approach == a && c.kind == *k && !c.solved_times.is_empty())
            .map(|c| [xv(c.n as f64), yv(mean_sd(&c.solved_times).0)])
            .collect();
        // One path per series (a single point is drawn as a zero-length path).
        let d: String = if pts.len() == 1 {
            let q = svg.frame.px(pts[0]);
            format!("M{:.1} {:.1} L{:.1} {:.1}", q[0], q[1], q[0], q[1])
        } else {
            pts.iter()
                .enumerate()
                .map(|(j, p)| {
                    let q = svg.frame.px(*p);
                    format!("{}{:.1} {:.1}", if j == 0 { "M" } else { " L" }, q[0], q[1])
                })
                .collect()
        };
        if !d.is_empty() {
            svg.raw(&format!(
                "<path class=\"series\" data-series=\"{a} {}\" d=\"{d}\" stroke=\"{colour}\" stroke-width=\"2\" fill=\"none\"{}/>",
                k.name(),
                if *k == Kind::Ordered {
                    " stroke-dasharray=\"6 4\""
                } else {
                    ""
                }
            ));
        }
        svg.markers(&pts, Marker::Circle, 5.0, &st.clone().filled(colour));
        let bar = Style::stroke(colour, 1.2);
        for c in cells
            .iter()
            .filter(|c| &c.approach == a && c.kind == *k && !c.solved_times.is_empty())
        {
            let (m, s) = mean_sd(&c.solved_times);
            let x = xv(c.n as f64);
            let (ya, yb) = (yv((m - s).max(y0)), yv(m + s));
            svg.segments(
                &[
                    ([x, ya], [x, yb]),
                    ([x - 4.0, ya], [x + 4.0, ya]),
                    ([x - 4.0, yb], [x + 4.0, yb]),
                ],
                &bar,
            );
            if c.solved_times.len() < c.runs {
                let p = svg.frame.px([x, yb]);
                svg.text_px(
                    p[0] + 6.0,
                    p[1] - 2.0,
                    9.0,
                    "start",
                    colour,
                    &format!("{}/{}", c.solved_times.len(), c.runs),
                );
            }
        }
        // Every run failed: a cross on the limit line (a series a little above the
        // one before, so they do not hide each other) instead of a point.
        let failed: Vec<[f64; 2]> = cells
            .iter()
            .filter(|c| {
                &c.approach == a && c.kind == *k && c.solved_times.is_empty() && !c.all_errors()
            })
            .map(|c| [xv(c.n as f64), (y_limit + 4.0 * i as f64).min(ph - 2.0)])
            .collect();
        svg.markers(&failed, Marker::Cross, 6.0, &Style::stroke(colour, 1.5));
        // Every run refused before planning (the pipeline's error, not a time-out).
        for c in cells
            .iter()
            .filter(|c| &c.approach == a && c.kind == *k && c.all_errors())
        {
            let p = svg.frame.px([xv(c.n as f64), 6.0 + 10.0 * i as f64]);
            svg.text_px(p[0], p[1], 9.0, "middle", colour, "error");
        }
        // Legend.
        let ly = top + 10.0 + 22.0 * i as f64;
        let lx = left + pw + 20.0;
        svg.raw(&format!(
            "<line x1=\"{lx:.1}\" y1=\"{ly:.1}\" x2=\"{:.1}\" y2=\"{ly:.1}\" stroke=\"{colour}\" stroke-width=\"2\"{}/>",
            lx + 30.0,
            if *k == Kind::Ordered {
                " stroke-dasharray=\"6 4\""
            } else {
                ""
            }
        ));
        let label = match a.as_str() {
            "new" => format!("new (PRM + classes), {}", k.name()),
            "prior" => format!("prior (grid + lead), random controls, {}", k.name()),
            PRIOR_STEERED => format!("prior (grid + lead), our steering, {}", k.name()),
            "ompl" => match k {
                Kind::Coverage => "OMPL LTLPlanner (2-D), coverage".to_string(),
                Kind::Ordered => "OMPL LTLPlanner (2-D), sequence".to_string(),
            },
            _ => format!("{a}, {}", k.name()),
        };
        svg.text_px(lx + 36.0, ly + 4.0, 11.0, "start", "#111", &label);
    }
    svg.end_layer();
    let note_y = top + 20.0 + 22.0 * series.len() as f64;
    for (j, line) in [
        "k/m: k of m runs solved; x at the limit line: none solved;",
        "error: every run refused before planning",
    ]
    .iter()
    .enumerate()
    {
        svg.text_px(
            left + pw + 20.0,
            note_y + 13.0 * j as f64,
            10.0,
            "start",
            "#555",
            line,
        );
    }
    // Under the axis label, full width: they are too long for the legend column.
    for (j, (a, note)) in notes.iter().enumerate() {
        let ai = approaches.iter().position(|x| x == a).unwrap_or(0);
        svg.text_px(
            20.0,
            top + ph + 64.0 + 14.0 * j as f64,
            10.0,
            "start",
            colours[ai % colours.len()],
            note,
        );
    }
    svg.finish()
}
