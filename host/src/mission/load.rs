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
    let mut mission: Mission = serde_path_to_error::deserialize(de).map_err(|e| {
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
    if !problems.is_empty() {
        return Err(MissionError::Invalid {
            path: path.to_path_buf(),
            problems,
        });
    }
    Ok(file)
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
        for (name, min, max, warnings) in areas {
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
            file.mission
                .areas
                .insert(name, crate::mission::AreaSpec::local(min, max));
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
