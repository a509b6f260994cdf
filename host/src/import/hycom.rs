//! HYCOM currents from a NetCDF subset as THREDDS NCSS serves it (NetCDF-3 or -4):
//! `water_u`, `water_v` over (time, depth, lat, lon), CF packing applied, fill values
//! (land, below the seafloor) read as no current, times mapped to mission seconds
//! through the mission's `start_time`, resampled onto a regular local grid.

use std::path::Path;

use auvplan_core::capacity::{MAX_CURRENT_DEPTHS, MAX_CURRENT_SAMPLES, MAX_CURRENT_TIMES};

use super::{
    Axis, CurrentGrid, ImportError, check_workspace, grid_axis, nc, source_spacing_m, unwrap_lon,
};
use crate::geo::LocalFrame;
use crate::geo::Origin;
use crate::grid::CurrentData;

const DIMS: [&str; 4] = ["time", "depth", "lat", "lon"];

/// Reads a HYCOM subset and resamples it over the workspace `x_m` × `y_m` (local
/// metres about `origin`). `start_time` (RFC 3339 UTC) is mission t = 0; without it
/// the first record is t = 0 (said in a warning).
pub fn load_hycom(
    path: &Path,
    origin: &Origin,
    start_time: Option<&str>,
    x_m: [f64; 2],
    y_m: [f64; 2],
) -> Result<CurrentGrid, ImportError> {
    check_workspace(path, x_m, y_m)?;
    hycom_from(&nc::open(path)?, origin, start_time, x_m, y_m)
}

/// [`load_hycom`] on an opened file (errors name the file's path).
pub(crate) fn hycom_from(
    file: &nc::NcSource,
    origin: &Origin,
    start_time: Option<&str>,
    x_m: [f64; 2],
    y_m: [f64; 2],
) -> Result<CurrentGrid, ImportError> {
    let path = file.path();
    let lat = Axis::new(path, "variable `lat`", file.coordinate("lat")?)?;
    let lon_raw = file.coordinate("lon")?;
    let lon = Axis::new(
        path,
        "variable `lon`",
        lon_raw.iter().map(|&l| unwrap_lon(l, origin.lon)).collect(),
    )?;
    let depth = file.coordinate("depth")?;
    if let Some(k) =
        (0..depth.len()).find(|&k| !depth[k].is_finite() || (k > 0 && depth[k] <= depth[k - 1]))
    {
        return Err(ImportError::new(
            path,
            "variable `depth`",
            format!(
                "expected finite, strictly increasing depths (m, positive down), found {} at index {k}",
                depth[k]
            ),
        ));
    }
    let time_var = file.variable("time")?;
    let units = nc::NcSource::attr_string(time_var, "units").ok_or_else(|| {
        ImportError::new(
            path,
            "variable `time` attribute `units`",
            "expected e.g. \"hours since 2000-01-01 00:00:00\", found none",
        )
    })?;
    let (unit_s, ref_epoch_s) = parse_cf_time_units(&units)
        .map_err(|m| ImportError::new(path, "variable `time` attribute `units`", m))?;
    let time_raw = file.coordinate("time")?;
    let mut warnings = Vec::new();
    let start_epoch_s = match start_time {
        Some(s) => parse_rfc3339(s).map_err(|m| {
            ImportError::new(path, "world.start_time", format!("{m}, found \"{s}\""))
        })?,
        None => {
            warnings.push(format!(
                "{}: no world.start_time: mission t = 0 is the first HYCOM time",
                path.display()
            ));
            time_raw.first().map_or(0.0, |&t| t * unit_s + ref_epoch_s)
        }
    };
    let times: Vec<f64> = time_raw
        .iter()
        .map(|&t| t * unit_s + ref_epoch_s - start_epoch_s)
        .collect();
    if let Some(k) =
        (0..times.len()).find(|&k| !times[k].is_finite() || (k > 0 && times[k] <= times[k - 1]))
    {
        return Err(ImportError::new(
            path,
            "variable `time`",
            format!(
                "expected finite, strictly increasing times, found {} at index {k}",
                time_raw[k]
            ),
        ));
    }
    if let (Some(&first), Some(&last)) = (times.first(), times.last())
        && (first > 0.0 || last < 0.0)
    {
        warnings.push(format!(
            "{}: the forecast covers mission t = {first:.0}..{last:.0} s, which does not \
             contain the mission start: the nearest record is used",
            path.display()
        ));
    }

    let (nt, nz, nlat, nlon) = (times.len(), depth.len(), lat.values.len(), lon.values.len());
    for (name, n) in [("time", nt), ("depth", nz)] {
        if n == 0 {
            return Err(ImportError::new(
                path,
                format!("variable `{name}`"),
                "expected at least one value, found none",
            ));
        }
    }
    let mut layers = Vec::new();
    let mut fill_cells = vec![false; nz * nlat * nlon];
    for name in ["water_u", "water_v"] {
        let var = file.variable(name)?;
        let shape = file.expect_dims(var, &DIMS)?;
        if shape != [nt, nz, nlat, nlon] {
            return Err(ImportError::new(
                path,
                format!("variable `{name}`"),
                format!(
                    "expected shape (time, depth, lat, lon) = ({nt}, {nz}, {nlat}, {nlon}) as the \
                     coordinates, found {shape:?}"
                ),
            ));
        }
        let raw = file.values_f64(var)?;
        let mut vals = file.unpack(var, raw)?;
        for (idx, v) in vals.iter_mut().enumerate() {
            if !v.is_finite() {
                fill_cells[idx % (nz * nlat * nlon)] = true;
                *v = 0.0;
            }
        }
        layers.push(vals);
    }
    let filled = fill_cells.iter().filter(|&&f| f).count();
    if filled > 0 {
        warnings.push(format!(
            "{}: {filled} of {} (depth, lat, lon) cells of water_u/water_v are fill values \
             (land or below the seafloor): no current there",
            path.display(),
            fill_cells.len()
        ));
    }

    if nz > MAX_CURRENT_DEPTHS || nt > MAX_CURRENT_TIMES || nt * nz * 4 > MAX_CURRENT_SAMPLES {
        return Err(ImportError::new(
            path,
            "variable `water_u`",
            format!(
                "expected at most {MAX_CURRENT_DEPTHS} depths, {MAX_CURRENT_TIMES} times and                  {MAX_CURRENT_SAMPLES} samples (the vehicle's capacity), found {nz} depths and                  {nt} times: subset fewer (NCSS `vertCoord`, `time_start`/`time_end`)"
            ),
        ));
    }
    // The local grid: half the source spacing, at least 2 points a side, coarsened
    // until it fits the vehicle's capacity.
    let mut step = 0.5 * source_spacing_m(&lat, &lon, origin);
    let (nx, dx, ny, dy) = loop {
        let (nx, dx) = grid_axis(x_m[0], x_m[1], step);
        let (ny, dy) = grid_axis(y_m[0], y_m[1], step);
        if nt * nz * nx * ny <= MAX_CURRENT_SAMPLES || (nx == 2 && ny == 2) {
            break (nx, dx, ny, dy);
        }
        step = dx.max(dy) * 1.25;
    };
    let frame = LocalFrame::new(origin);
    let mut stencils = Vec::with_capacity(nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            let (x, y) = (x_m[0] + i as f64 * dx, y_m[0] + j as f64 * dy);
            let (la, lo) = frame.to_geo(x, y);
            let lo = unwrap_lon(lo, origin.lon);
            match (lat.locate(la), lon.locate(lo)) {
                (Some(a), Some(b)) => stencils.push((a, b)),
                _ => {
                    let (la0, la1) = lat.range();
                    let (lo0, lo1) = lon.range();
                    return Err(ImportError::new(
                        path,
                        "variable `water_u`",
                        format!(
                            "expected the subset to cover the workspace: local ({x:.0}, {y:.0}) m \
                             is lat {la:.4}, lon {lo:.4}, outside the subset's lat \
                             {la0:.4}..{la1:.4}, lon {lo0:.4}..{lo1:.4}"
                        ),
                    ));
                }
            }
        }
    }
    let mut out = [
        Vec::with_capacity(nt * nz * nx * ny),
        Vec::with_capacity(nt * nz * nx * ny),
    ];
    for (layer, dst) in layers.iter().zip(out.iter_mut()) {
        for t in 0..nt {
            for k in 0..nz {
                let base = (t * nz + k) * nlat * nlon;
                for &((j0, j1, wy), (i0, i1, wx)) in &stencils {
                    let at = |j: usize, i: usize| layer[base + j * nlon + i];
                    let v = (1.0 - wy) * ((1.0 - wx) * at(j0, i0) + wx * at(j0, i1))
                        + wy * ((1.0 - wx) * at(j1, i0) + wx * at(j1, i1));
                    dst.push(v as f32);
                }
            }
        }
    }
    let [u_mps, v_mps] = out;
    // Quantised as HYCOM ships them: 0.001 m/s steps (its own `scale_factor`).
    Ok(CurrentGrid {
        field: CurrentData::quantised(
            [nx as u16, ny as u16],
            [x_m[0] as f32, y_m[0] as f32, dx as f32, dy as f32],
            depth.iter().map(|&d| d as f32).collect(),
            times.iter().map(|&t| t as f32).collect(),
            &u_mps,
            &v_mps,
        ),
        warnings,
    })
}

/// CF time units "UNIT since DATE[ TIME][Z]" -> (seconds per unit, reference epoch s).
pub fn parse_cf_time_units(units: &str) -> Result<(f64, f64), String> {
    let expected = || {
        format!(
            "expected \"<seconds|minutes|hours|days> since YYYY-MM-DD[ hh:mm:ss]\", found \"{units}\""
        )
    };
    let (unit, rest) = units.trim().split_once(" since ").ok_or_else(expected)?;
    let unit_s = match unit.trim().to_ascii_lowercase().as_str() {
        "seconds" | "second" | "secs" | "sec" | "s" => 1.0,
        "minutes" | "minute" | "mins" | "min" => 60.0,
        "hours" | "hour" | "hrs" | "hr" | "h" => 3600.0,
        "days" | "day" | "d" => 86400.0,
        _ => return Err(expected()),
    };
    let rest = rest.trim().trim_end_matches('Z').trim_end_matches(" UTC");
    let (date, time) = match rest.split_once([' ', 'T']) {
        Some((d, t)) => (d, t.trim()),
        None => (rest, "00:00:00"),
    };
    let epoch = civil_epoch_s(date, time).ok_or_else(expected)?;
    Ok((unit_s, epoch))
}

/// RFC 3339 date-time ("2026-12-14T06:00:00Z", offsets allowed) -> Unix seconds.
pub fn parse_rfc3339(s: &str) -> Result<f64, String> {
    let expected = || "expected an RFC 3339 UTC time like \"2026-12-14T06:00:00Z\"".to_string();
    let s = s.trim();
    let (date, rest) = s.split_once(['T', 't', ' ']).ok_or_else(expected)?;
    let (time, offset_s) = if let Some(t) = rest.strip_suffix(['Z', 'z']) {
        (t, 0.0)
    } else if rest.len() > 6 && matches!(rest.as_bytes()[rest.len() - 6], b'+' | b'-') {
        let (t, off) = rest.split_at(rest.len() - 6);
        let sign = if off.starts_with('-') { -1.0 } else { 1.0 };
        let (h, m) = off[1..].split_once(':').ok_or_else(expected)?;
        let h: f64 = h.parse().map_err(|_| expected())?;
        let m: f64 = m.parse().map_err(|_| expected())?;
        (t, sign * (h * 3600.0 + m * 60.0))
    } else {
        return Err(expected());
    };
    civil_epoch_s(date, time)
        .map(|e| e - offset_s)
        .ok_or_else(expected)
}

/// "YYYY-MM-DD" and "hh:mm[:ss[.fff]]" -> Unix seconds (proleptic Gregorian).
fn civil_epoch_s(date: &str, time: &str) -> Option<f64> {
    let mut d = date.split('-');
    let y: i64 = d.next()?.parse().ok()?;
    let m: i64 = d.next()?.parse().ok()?;
    let day: i64 = d.next()?.parse().ok()?;
    if d.next().is_some() || !(1..=12).contains(&m) || !(1..=31).contains(&day) {
        return None;
    }
    let mut t = time.split(':');
    let hh: f64 = t.next()?.parse().ok()?;
    let mm: f64 = t.next().unwrap_or("0").parse().ok()?;
    let ss: f64 = t.next().unwrap_or("0").parse().ok()?;
    if t.next().is_some()
        || !(0.0..24.0).contains(&hh)
        || !(0.0..60.0).contains(&mm)
        || !(0.0..61.0).contains(&ss)
    {
        return None;
    }
    // Days from 1970-01-01 (H. Hinnant's days_from_civil).
    let y = if m <= 2 { y - 1 } else { y };
    let era = y.div_euclid(400);
    let yoe = y - era * 400;
    let mp = (m + 9) % 12;
    let doy = (153 * mp + 2) / 5 + day - 1;
    let doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
    let days = era * 146_097 + doe - 719_468;
    Some(days as f64 * 86400.0 + hh * 3600.0 + mm * 60.0 + ss)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_parse() {
        assert_eq!(parse_rfc3339("1970-01-01T00:00:00Z"), Ok(0.0));
        assert_eq!(parse_rfc3339("2000-01-01T00:00:00Z"), Ok(946_684_800.0));
        assert_eq!(
            parse_rfc3339("2000-01-01T02:00:00+02:00"),
            Ok(946_684_800.0)
        );
        assert_eq!(parse_rfc3339("2026-12-14T06:00:00Z"), Ok(1_797_228_000.0));
        assert!(parse_rfc3339("2026-13-14T06:00:00Z").is_err());
        assert!(parse_rfc3339("yesterday").is_err());
        assert_eq!(
            parse_cf_time_units("hours since 2000-01-01 00:00:00"),
            Ok((3600.0, 946_684_800.0))
        );
        assert_eq!(
            parse_cf_time_units("days since 2000-01-02"),
            Ok((86400.0, 946_771_200.0))
        );
        assert_eq!(
            parse_cf_time_units("hours since 2000-01-01 00:00:00.000 UTC"),
            Ok((3600.0, 946_684_800.0))
        );
        assert_eq!(
            parse_cf_time_units("seconds since 1970-01-01T00:00:00Z"),
            Ok((1.0, 0.0))
        );
        assert!(parse_cf_time_units("fortnights since 2000-01-01").is_err());
    }
}
