//! Reading a mission file: every error names the file, line, column and field path,
//! and says what was expected.

use std::collections::BTreeMap;
use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

use toml::de::{DeTable, DeValue};

use crate::schema::Mission;

/// 1-based line and column in the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct LineCol {
    pub line: usize,
    pub col: usize,
}

impl fmt::Display for LineCol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}", self.line, self.col)
    }
}

/// One problem found in a mission: which field, where in the file, what is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct Problem {
    /// Field path such as `vehicle.altitude[1]` or `areas.a3`; empty for the whole file.
    pub field: String,
    pub at: Option<LineCol>,
    pub message: String,
}

#[derive(Debug)]
pub enum MissionError {
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    /// The file is not a mission: bad TOML, a missing or unknown key, a wrong type.
    Parse { path: PathBuf, problem: Problem },
    /// The file reads but does not make a mission: all problems found.
    Invalid {
        path: PathBuf,
        problems: Vec<Problem>,
    },
}

impl MissionError {
    pub fn problems(&self) -> &[Problem] {
        match self {
            MissionError::Io { .. } => &[],
            MissionError::Parse { problem, .. } => std::slice::from_ref(problem),
            MissionError::Invalid { problems, .. } => problems,
        }
    }
}

fn write_problem(f: &mut fmt::Formatter<'_>, path: &Path, p: &Problem) -> fmt::Result {
    write!(f, "{}", path.display())?;
    if let Some(at) = p.at {
        write!(f, ":{at}")?;
    }
    if p.field.is_empty() {
        write!(f, ": {}", p.message)
    } else {
        write!(f, ": {}: {}", p.field, p.message)
    }
}

impl fmt::Display for MissionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MissionError::Io { path, error } => {
                write!(
                    f,
                    "{}: cannot read the mission file: {error}",
                    path.display()
                )
            }
            MissionError::Parse { path, problem } => write_problem(f, path, problem),
            MissionError::Invalid { path, problems } => {
                for (i, p) in problems.iter().enumerate() {
                    if i > 0 {
                        writeln!(f)?;
                    }
                    write_problem(f, path, p)?;
                }
                Ok(())
            }
        }
    }
}

impl std::error::Error for MissionError {}

/// Where each field path starts in the source, to point validation problems at a line.
#[derive(Debug, Clone, Default)]
pub struct Locations {
    starts: BTreeMap<String, usize>,
    /// Start of single-line string values (after the opening quote), for pointing at a
    /// character inside one (a column in the spec).
    strings: BTreeMap<String, usize>,
    line_starts: Vec<usize>,
}

impl Locations {
    fn new(src: &str) -> Self {
        let mut line_starts = vec![0];
        line_starts.extend(src.match_indices('\n').map(|(i, _)| i + 1));
        Locations {
            starts: BTreeMap::new(),
            strings: BTreeMap::new(),
            line_starts,
        }
    }

    fn line_col(&self, offset: usize) -> LineCol {
        let line = self.line_starts.partition_point(|&s| s <= offset).max(1);
        let start = self.line_starts.get(line - 1).copied().unwrap_or(0);
        LineCol {
            line,
            col: offset - start + 1,
        }
    }

    /// The position of exactly `field`.
    pub fn find_exact(&self, field: &str) -> Option<LineCol> {
        self.starts.get(field).map(|&o| self.line_col(o))
    }

    /// The position of the `column`-th character (1-based) inside the string value of
    /// `field`, when it is a one-line string without escapes before that column.
    pub fn in_string(&self, field: &str, column: usize) -> Option<LineCol> {
        let &start = self.strings.get(field)?;
        let at = self.line_col(start);
        Some(LineCol {
            line: at.line,
            col: at.col + column.checked_sub(1)?,
        })
    }

    /// The position of `field`, or of its nearest enclosing field that has one.
    pub fn find(&self, field: &str) -> Option<LineCol> {
        let mut f = field;
        loop {
            if let Some(&o) = self.starts.get(f) {
                return Some(self.line_col(o));
            }
            let cut = f.rfind(['.', '['])?;
            f = f.get(..cut)?;
        }
    }

    fn record(&mut self, path: &str, span: &Range<usize>) {
        self.starts.entry(path.to_string()).or_insert(span.start);
    }

    /// A one-line string whose raw text equals its value (no escapes), so characters
    /// of the value map one to one onto the file.
    fn record_string(&mut self, path: &str, span: &Range<usize>, src: &str, value: &str) {
        let Some(raw) = src.get(span.clone()) else {
            return;
        };
        let quoted = |q: char| raw.len() >= 2 && raw.starts_with(q) && raw.ends_with(q);
        if (quoted('"') || quoted('\'')) && raw.get(1..raw.len() - 1) == Some(value) {
            self.strings.insert(path.to_string(), span.start + 1);
        }
    }

    fn walk_table(&mut self, src: &str, prefix: &str, table: &DeTable<'_>) {
        for (k, v) in table.iter() {
            let path = if prefix.is_empty() {
                k.get_ref().to_string()
            } else {
                format!("{prefix}.{}", k.get_ref())
            };
            // The key's position reads best ("here is the field"); values may sit
            // on the next line for tables.
            self.record(&path, &k.span());
            if let DeValue::String(text) = v.get_ref() {
                self.record_string(&path, &v.span(), src, text);
            }
            self.walk_value(src, &path, v.get_ref());
        }
    }

    fn walk_value(&mut self, src: &str, path: &str, v: &DeValue<'_>) {
        match v {
            DeValue::Table(t) => self.walk_table(src, path, t),
            DeValue::Array(a) => {
                for (i, e) in a.iter().enumerate() {
                    let p = format!("{path}[{i}]");
                    self.record(&p, &e.span());
                    self.walk_value(src, &p, e.get_ref());
                }
            }
            _ => {}
        }
    }
}

/// A mission with where it came from, for validation and relative file paths.
#[derive(Debug, Clone)]
pub struct MissionFile {
    pub path: PathBuf,
    pub mission: Mission,
    pub locations: Locations,
}

impl MissionFile {
    /// The folder that relative paths in the mission (`file = ...`) are taken from.
    pub fn base_dir(&self) -> PathBuf {
        self.path
            .parent()
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."))
    }

    /// A problem at `field`, located in the file.
    pub fn problem(&self, field: &str, message: impl Into<String>) -> Problem {
        Problem {
            field: field.to_string(),
            at: self.locations.find(field),
            message: message.into(),
        }
    }
}

/// Read and parse a mission file (no validation beyond the schema).
pub fn load_mission_file(path: &Path) -> Result<MissionFile, MissionError> {
    let src = std::fs::read_to_string(path).map_err(|error| MissionError::Io {
        path: path.to_path_buf(),
        error,
    })?;
    parse_mission(path, &src)
}

/// Read and parse a mission file.
pub fn load_mission(path: &Path) -> Result<Mission, MissionError> {
    load_mission_file(path).map(|f| f.mission)
}

/// Parse mission text; `path` is only used in messages and for relative paths.
pub fn parse_mission(path: &Path, src: &str) -> Result<MissionFile, MissionError> {
    let mut locations = Locations::new(src);
    let parse_err = |problem| MissionError::Parse {
        path: path.to_path_buf(),
        problem,
    };
    let root = DeTable::parse(src).map_err(|e| {
        let at = e.span().map(|s| locations.line_col(s.start));
        parse_err(Problem {
            field: String::new(),
            at,
            message: format!("not valid TOML: {}", e.message().trim_end()),
        })
    })?;
    locations.walk_table(src, "", root.get_ref());
    let de = toml::de::Deserializer::from(root);
    let ctx = chart_context(src);
    let parsed: Result<Mission, _> =
        crate::schema::with_chart_context(ctx, || serde_path_to_error::deserialize(de));
    let mut mission: Mission = parsed.map_err(|e| {
        let mut field = e.path().to_string();
        if field == "." {
            field.clear();
        }
        let inner = e.inner();
        let message = inner.message().trim_end().to_string();
        let mut message = message.as_str();
        // Tagged tables report their inner field in the message; join it on.
        if let Some(inner_field) = backticked_after(message, "at ") {
            field = join(&field, &inner_field);
            let cut = "at `".len() + inner_field.len() + "`: ".len();
            message = message.get(cut..).unwrap_or(message);
        }
        // serde reports a missing or unknown key at its table; name the key itself.
        for lead in ["missing field ", "unknown field "] {
            if let Some(name) = backticked_after(message, lead)
                && !field.ends_with(&name)
            {
                field = join(&field, &name);
            }
        }
        let message = message.to_string();
        // The field's own position is the most precise when we have it.
        let at = locations
            .find_exact(&field)
            .or_else(|| inner.span().map(|s| locations.line_col(s.start)))
            .or_else(|| locations.find(&field));
        parse_err(Problem {
            field,
            at,
            message: explain(&message),
        })
    })?;
    mission.base_dir = Some(
        path.parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map_or_else(|| std::path::PathBuf::from("."), Path::to_path_buf),
    );
    let mut file = MissionFile {
        path: path.to_path_buf(),
        mission,
        locations,
    };
    let problems = resolve_chart_areas(&mut file);
    super::tasks::resolve(&mut file.mission);
    if !problems.is_empty() {
        return Err(MissionError::Invalid {
            path: path.to_path_buf(),
            problems,
        });
    }
    Ok(file)
}

/// `world.origin` and the workspace's (x, y) extent as the file gives them, for chart
/// positions read with the rest of the mission (a malformed origin is left out here and
/// reported where it is).
fn chart_context(src: &str) -> crate::schema::ChartContext {
    let doc: toml::Table = toml::from_str(src).unwrap_or_default();
    let world = doc.get("world").and_then(toml::Value::as_table);
    let num = |v: Option<&toml::Value>| {
        v.and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
    };
    let origin = world
        .and_then(|w| w.get("origin"))
        .and_then(toml::Value::as_table)
        .and_then(|o| {
            Some(crate::schema::Origin {
                lat: num(o.get("lat"))?,
                lon: num(o.get("lon"))?,
            })
        })
        .filter(|o| o.lat.is_finite() && o.lat.abs() <= 90.0 && o.lon.is_finite());
    let range = |key: &str| -> Option<[f64; 2]> {
        let a = world?.get(key)?.as_array()?;
        match a.as_slice() {
            [lo, hi] => Some([num(Some(lo))?, num(Some(hi))?]),
            _ => None,
        }
    };
    crate::schema::ChartContext {
        origin,
        world_xy_m: range("x").zip(range("y")),
    }
}

/// Maps areas given in latitude/longitude into the local frame and appends the
/// polygons of `[[area_files]]`, so that everything after the loader sees only local
/// boxes. Every problem found is returned.
fn resolve_chart_areas(file: &mut MissionFile) -> Vec<Problem> {
    let mut problems = Vec::new();
    let origin = file.mission.world.as_ref().and_then(|w| w.origin.clone());
    let needs_origin = "needs world.origin = { lat, lon } to be placed in the local frame";
    let mut resolved = Vec::new();
    for (name, a) in &file.mission.areas {
        let Some(g) = a.geo else { continue };
        let field = format!("areas.{name}");
        let Some(o) = &origin else {
            problems
                .push(file.problem(&field, format!("a latitude/longitude area {needs_origin}")));
            continue;
        };
        match crate::import::geo_box_to_local(o, g.lat_deg, g.lon_deg, g.depth_m) {
            Ok((min, max)) => resolved.push((name.clone(), min, max)),
            Err(e) => problems.push(file.problem(&field, e)),
        }
    }
    for (name, min, max) in resolved {
        if let Some(a) = file.mission.areas.get_mut(&name) {
            a.min = min;
            a.max = max;
        }
    }
    let base = file.base_dir();
    let specs = file.mission.area_files.clone();
    for (i, spec) in specs.iter().enumerate() {
        let field = format!("area_files[{i}]");
        let Some(o) = &origin else {
            problems.push(file.problem(&field, format!("a GeoJSON area file {needs_origin}")));
            continue;
        };
        let at = base.join(&spec.file);
        let areas = match crate::import::areas_from_geojson(&at, o, spec.depth) {
            Ok(a) => a,
            Err(e) => {
                problems.push(file.problem(&format!("{field}.file"), e.to_string()));
                continue;
            }
        };
        for crate::import::geojson_areas::GeoJsonArea {
            name,
            min,
            max,
            polygon,
            warnings,
        } in areas
        {
            if file.mission.areas.contains_key(&name) {
                problems.push(file.problem(
                    &field,
                    format!(
                        "{}: area `{name}` is already named earlier in the mission; \
                         expected unique area names",
                        at.display()
                    ),
                ));
                continue;
            }
            file.mission.warnings.extend(warnings);
            let spec = match polygon {
                Some(p) => crate::mission::AreaSpec::polygon(p, [min[2], max[2]]),
                None => crate::mission::AreaSpec::local(min, max),
            };
            file.mission.areas.insert(name, spec);
        }
    }
    problems
}

fn join(prefix: &str, name: &str) -> String {
    if prefix.is_empty() {
        name.to_string()
    } else {
        format!("{prefix}.{name}")
    }
}

fn backticked_after(message: &str, lead: &str) -> Option<String> {
    let rest = message.strip_prefix(lead)?.strip_prefix('`')?;
    let end = rest.find('`')?;
    rest.get(..end).map(str::to_string)
}

/// Say what serde's terse messages mean for someone editing the file.
fn explain(message: &str) -> String {
    if message.starts_with("missing field ") {
        format!("{message}: this key is required here (docs/mission-format.md lists every key)")
    } else if message.starts_with("unknown field ") {
        format!("{message} (check the spelling; docs/mission-format.md lists every key)")
    } else {
        message.to_string()
    }
}

#[cfg(test)]
mod chart_position_tests {
    use super::*;
    use crate::geo::{LocalFrame, Origin};
    use crate::schema::ObstacleSpec;

    const STARTER: &str = include_str!("../../../missions/starter.toml");
    const O: Origin = Origin {
        lat: 36.85,
        lon: -75.98,
    };

    fn geo(x: f64, y: f64) -> (f64, f64) {
        LocalFrame::new(&O).to_geo(x, y)
    }

    /// The starter with `line_start` (a line's beginning) replaced by `with`.
    fn starter_with(line_start: &str, with: &str) -> String {
        let mut hit = false;
        let out: Vec<String> = STARTER
            .lines()
            .map(|l| {
                if l.starts_with(line_start) {
                    hit = true;
                    with.to_string()
                } else {
                    l.to_string()
                }
            })
            .collect();
        assert!(hit, "no line starts with {line_start}");
        out.join("\n")
    }

    fn parse(src: &str) -> Result<MissionFile, MissionError> {
        parse_mission(Path::new("chart.toml"), src)
    }

    #[test]
    fn start_recovery_and_obstacles_from_the_chart_land_where_their_metres_do() {
        let (slat, slon) = geo(60.0, 60.0);
        let (rlat, rlon) = geo(60.0, 100.0);
        let (clat, clon) = geo(500.0, 520.0);
        let (alat, alon) = geo(720.0, 200.0);
        let (blat, blon) = geo(780.0, 260.0);
        let src = starter_with(
            "start = ",
            &format!(
                "start = {{ lat = {slat}, lon = {slon}, depth = 0.0, heading = 45.0 }}\n\
                 recovery = {{ lat = {rlat}, lon = {rlon} }}"
            ),
        );
        let src = src
            .replace(
                "center = [500.0, 520.0, 105.0]",
                &format!("center = {{ lat = {clat}, lon = {clon}, depth = 105.0 }}"),
            )
            .replace(
                "min = [720.0, 200.0, 0.0]\nmax = [780.0, 260.0, 200.0]",
                &format!(
                    "min = {{ lat = {alat}, lon = {alon}, depth = 0.0 }}\n\
                     max = {{ lat = {blat}, lon = {blon}, depth = 200.0 }}"
                ),
            );
        let m = parse(&src).unwrap().mission;
        let v = m.vehicle.as_ref().unwrap();
        assert!((v.start.x - 60.0).abs() < 1e-6 && (v.start.y - 60.0).abs() < 1e-6);
        assert_eq!((v.start.depth, v.start.heading), (0.0, 45.0));
        let r = v.recovery.as_ref().unwrap();
        assert!(
            (r.x - 60.0).abs() < 1e-6 && (r.y - 100.0).abs() < 1e-6,
            "{r:?}"
        );
        let w = m.world.as_ref().unwrap();
        let ObstacleSpec::Sphere { center, radius } = &w.obstacles[0] else {
            panic!("{:?}", w.obstacles[0])
        };
        assert!((center[0] - 500.0).abs() < 1e-6 && (center[1] - 520.0).abs() < 1e-6);
        assert_eq!((center[2], *radius), (105.0, 60.0));
        let ObstacleSpec::Box { min, max } = &w.obstacles[1] else {
            panic!("{:?}", w.obstacles[1])
        };
        // The bounding box of the chart box's outline: it contains the metre box, and
        // exceeds it only by the meridian convergence over 60 m (millimetres).
        for (got, want, outward) in [
            (min[0], 720.0, -1.0),
            (min[1], 200.0, -1.0),
            (max[0], 780.0, 1.0),
            (max[1], 260.0, 1.0),
        ] {
            let d = (got - want) * outward;
            assert!((-1e-6..0.05).contains(&d), "{got} vs {want}");
        }
        assert_eq!((min[2], max[2]), (0.0, 200.0));
    }

    #[test]
    fn chart_positions_without_an_origin_say_to_set_it() {
        let src = starter_with("origin = ", "").replace(
            "start = { x = 60.0, y = 60.0,",
            "start = { lat = 36.8506, lon = -75.9793,",
        );
        let e = parse(&src).unwrap_err().to_string();
        assert!(e.contains("vehicle.start"), "{e}");
        assert!(e.contains("world.origin"), "{e}");
        let src = starter_with("origin = ", "").replace(
            "center = [500.0, 520.0, 105.0]",
            "center = { lat = 36.8547, lon = -75.9744, depth = 105.0 }",
        );
        let e = parse(&src).unwrap_err().to_string();
        assert!(e.contains("world.obstacles[0].center"), "{e}");
        assert!(e.contains("set world.origin"), "{e}");
    }

    #[test]
    fn swapped_lat_and_lon_are_named() {
        // As written on the other side of the globe, swapped at the origin.
        let src = STARTER.replace(
            "start = { x = 60.0, y = 60.0,",
            "start = { lat = -75.9793, lon = 36.8506,",
        );
        let e = parse(&src).unwrap_err().to_string();
        assert!(
            e.contains("vehicle.start") && e.contains("look swapped"),
            "{e}"
        );
        // |lat| > 90 with |lon| within it: plainly swapped.
        let sydney = crate::schema::ChartContext {
            origin: Some(Origin {
                lat: -33.9,
                lon: 151.2,
            }),
            world_xy_m: None,
        };
        let e = crate::schema::chart_point_to_local(&sydney, 151.21, -33.9).unwrap_err();
        assert!(
            e.contains("beyond ±90") && e.contains("look swapped"),
            "{e}"
        );
        // Both within ±90: the point as written lands far away, swapped it lands inside
        // the workspace.
        let o = Origin {
            lat: 10.0,
            lon: 10.3,
        };
        let ctx = crate::schema::ChartContext {
            origin: Some(o.clone()),
            world_xy_m: Some(([-5000.0, 5000.0], [-5000.0, 5000.0])),
        };
        let e = crate::schema::chart_point_to_local(&ctx, 10.29, 10.0).unwrap_err();
        assert!(
            e.contains("look swapped") && e.contains("outside the workspace"),
            "{e}"
        );
        let (lat, lon) = LocalFrame::new(&o).to_geo(100.0, 200.0);
        let (x, y) = crate::schema::chart_point_to_local(&ctx, lat, lon).unwrap();
        assert!((x - 100.0).abs() < 1e-6 && (y - 200.0).abs() < 1e-6);
        // Far away either way: no swap claimed, but the distance is said.
        let e = crate::schema::chart_point_to_local(&ctx, -40.0, 150.0).unwrap_err();
        assert!(
            e.contains("km from world.origin") && !e.contains("swapped"),
            "{e}"
        );
        // Swapped and far from the origin without a workspace to compare with.
        let ctx = crate::schema::ChartContext {
            origin: Some(Origin {
                lat: 36.85,
                lon: 20.0,
            }),
            world_xy_m: None,
        };
        let e = crate::schema::chart_point_to_local(&ctx, 20.0, 36.85).unwrap_err();
        assert!(e.contains("look swapped"), "{e}");
    }

    #[test]
    fn a_mix_of_forms_is_refused() {
        let src = STARTER.replace(
            "start = { x = 60.0, y = 60.0,",
            "start = { x = 60.0, lat = 36.85,",
        );
        let e = parse(&src).unwrap_err().to_string();
        assert!(
            e.contains("vehicle.start") && e.contains("not a mix"),
            "{e}"
        );
        let src = STARTER.replace(
            "max = [780.0, 260.0, 200.0]",
            "max = { lat = 36.852, lon = -75.971, depth = 200.0 }",
        );
        let e = parse(&src).unwrap_err().to_string();
        assert!(
            e.contains("world.obstacles[1]") && e.contains("one of each"),
            "{e}"
        );
        let src = STARTER.replace(
            "center = [500.0, 520.0, 105.0]",
            "center = [500.0, 520.0, 105.0, 7.0]",
        );
        let e = parse(&src).unwrap_err().to_string();
        assert!(
            e.contains("world.obstacles[0].center") && e.contains("invalid length 4"),
            "{e}"
        );
    }
}
