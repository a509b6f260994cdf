//! Reading NetCDF through the pure-Rust `netcdf-reader` crate (NetCDF-3 classic CDF-1/2/5
//! and NetCDF-4/HDF5 with chunking, deflate and shuffle): coordinate variables, CF
//! packing attributes and dimension checks, every error naming file and variable.
//!
//! This module is the only place that touches the reader, so swapping it stays local.

use std::path::{Path, PathBuf};

use netcdf_reader::{NcAttrValue, NcFile, NcVariable};

use super::ImportError;

/// Larger files are refused before they are read: a regional HYCOM or GEBCO subset
/// is a few MiB, a whole global product is not something to plan over.
pub(crate) const MAX_FILE_BYTES: u64 = 2 << 30;

/// An opened NetCDF file and its path, for errors.
pub(crate) struct NcSource {
    path: PathBuf,
    file: NcFile,
}

impl std::fmt::Debug for NcSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("NcSource")
            .field("path", &self.path)
            .field("format", &self.file.format())
            .finish()
    }
}

pub(crate) fn open(path: &Path) -> Result<NcSource, ImportError> {
    let meta = std::fs::metadata(path).map_err(|e| {
        if e.kind() == std::io::ErrorKind::NotFound {
            ImportError::new(path, "", "file not found")
        } else {
            ImportError::new(path, "", format!("unreadable: {e}"))
        }
    })?;
    if !meta.is_file() {
        return Err(ImportError::new(
            path,
            "",
            "expected a NetCDF file, found a directory or device",
        ));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(ImportError::new(
            path,
            "",
            format!(
                "expected a regional subset of at most {} MiB, found {} MiB",
                MAX_FILE_BYTES >> 20,
                meta.len() >> 20
            ),
        ));
    }
    let bytes =
        std::fs::read(path).map_err(|e| ImportError::new(path, "", format!("unreadable: {e}")))?;
    NcSource::from_bytes(path, bytes)
}

impl NcSource {
    /// Parses a whole file's bytes; `path` only names them in errors.
    pub(crate) fn from_bytes(path: &Path, bytes: Vec<u8>) -> Result<Self, ImportError> {
        if let Some(eof) = hdf5_end_of_file(&bytes)
            && (bytes.len() as u64) < eof
        {
            return Err(ImportError::new(
                path,
                "HDF5 superblock",
                format!(
                    "expected {eof} bytes (the superblock's end-of-file address), found {}: \
                     the file is truncated",
                    bytes.len()
                ),
            ));
        }
        let file = guarded(|| NcFile::from_vec(bytes))
            .and_then(|r| r.map_err(|e| e.to_string()))
            .map_err(|e| {
                ImportError::new(
                    path,
                    "",
                    format!("expected a NetCDF-3 or NetCDF-4 file: {e}"),
                )
            })?;
        Ok(NcSource {
            path: path.to_path_buf(),
            file,
        })
    }

    pub(crate) fn path(&self) -> &Path {
        &self.path
    }
}

/// The end-of-file address a NetCDF-4 (HDF5) file's superblock records, when the file
/// starts with one: the reader only follows the addresses it needs, so a file cut
/// short past them would read without complaint.
fn hdf5_end_of_file(bytes: &[u8]) -> Option<u64> {
    const SIGNATURE: &[u8; 8] = b"\x89HDF\r\n\x1a\n";
    if bytes.get(..8)? != SIGNATURE {
        return None;
    }
    let version = *bytes.get(8)?;
    // Size of offsets, and where the base and end-of-file addresses start.
    let (offset_size, base_at) = match version {
        0 => (*bytes.get(13)?, 24),
        1 => (*bytes.get(13)?, 28),
        2 | 3 => (*bytes.get(9)?, 12),
        _ => return None,
    };
    let n = usize::from(offset_size);
    if !(1..=8).contains(&n) {
        return None;
    }
    let read = |at: usize| -> Option<u64> {
        let b = bytes.get(at..at + n)?;
        Some(
            b.iter()
                .rev()
                .fold(0u64, |acc, &x| (acc << 8) | u64::from(x)),
        )
    };
    // v0/v1: base, free-space, end-of-file; v2/v3: base, extension, end-of-file.
    let base = read(base_at)?;
    base.checked_add(read(base_at + 2 * n)?)
}

/// The reader is third-party code over untrusted bytes: a panic inside it becomes an
/// error here rather than taking the command down.
fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .map_err(|_| "the reader failed on malformed data".to_string())
}

impl NcSource {
    fn error(&self, field: impl Into<String>, msg: impl Into<String>) -> ImportError {
        ImportError::new(&self.path, field, msg)
    }

    pub(crate) fn variable(&self, name: &str) -> Result<&NcVariable, ImportError> {
        self.file.variable(name).map_err(|_| {
            let found: Vec<String> = self
                .file
                .variables()
                .map(|vs| vs.iter().map(|v| v.name().to_string()).collect())
                .unwrap_or_default();
            self.error(
                format!("variable `{name}`"),
                format!("expected in the file, found only ({})", found.join(", ")),
            )
        })
    }

    /// Checks that `var` has exactly the dimensions `want`, by name and in order, and
    /// returns their lengths.
    pub(crate) fn expect_dims(
        &self,
        var: &NcVariable,
        want: &[&str],
    ) -> Result<Vec<usize>, ImportError> {
        let names: Vec<&str> = var.dimensions().iter().map(|d| d.name.as_str()).collect();
        if names != want {
            return Err(self.error(
                format!("variable `{}`", var.name()),
                format!(
                    "expected dimensions ({}), found ({})",
                    want.join(", "),
                    names.join(", ")
                ),
            ));
        }
        var.dimensions()
            .iter()
            .map(|d| {
                usize::try_from(d.size).map_err(|_| {
                    self.error(
                        format!("dimension `{}`", d.name),
                        format!("expected a length that fits in memory, found {}", d.size),
                    )
                })
            })
            .collect()
    }

    /// All values of `var` as f64 in row-major order (converted from the stored type).
    pub(crate) fn values_f64(&self, var: &NcVariable) -> Result<Vec<f64>, ImportError> {
        let bad = |msg: String| {
            self.error(
                format!("variable `{}`", var.name()),
                format!("expected numeric values: {msg}"),
            )
        };
        let array = guarded(|| self.file.read_variable_as_f64(var.name()))
            .map_err(bad)?
            .map_err(|e| bad(e.to_string()))?;
        Ok(array.iter().copied().collect())
    }

    /// A 1-D coordinate variable named after its dimension, as f64, CF-unpacked.
    pub(crate) fn coordinate(&self, name: &str) -> Result<Vec<f64>, ImportError> {
        let var = self.variable(name)?;
        self.expect_dims(var, &[name])?;
        let v = self.values_f64(var)?;
        let (scale, offset) = (
            self.attr_f64(var, "scale_factor")?.unwrap_or(1.0),
            self.attr_f64(var, "add_offset")?.unwrap_or(0.0),
        );
        Ok(v.into_iter().map(|x| x * scale + offset).collect())
    }

    /// A numeric attribute as f64 (the first element of an array attribute).
    pub(crate) fn attr_f64(
        &self,
        var: &NcVariable,
        name: &str,
    ) -> Result<Option<f64>, ImportError> {
        let Some(attr) = var.attribute(name) else {
            return Ok(None);
        };
        let bad =
            |msg: String| self.error(format!("variable `{}` attribute `{name}`", var.name()), msg);
        match &attr.value {
            NcAttrValue::Chars(s) => Err(bad(format!("expected a number, found \"{s}\""))),
            NcAttrValue::Strings(_) => Err(bad("expected a number, found strings".into())),
            NcAttrValue::UserDefined { .. } => {
                Err(bad("expected a number, found a user-defined type".into()))
            }
            v => v
                .as_f64()
                .map(Some)
                .ok_or_else(|| bad("expected a number, found an empty array".into())),
        }
    }

    /// A text attribute (`char` or a one-element `string` array).
    pub(crate) fn attr_string(var: &NcVariable, name: &str) -> Option<String> {
        match &var.attribute(name)?.value {
            NcAttrValue::Chars(s) => Some(s.trim_end_matches('\0').to_string()),
            NcAttrValue::Strings(v) => v.first().cloned(),
            _ => None,
        }
    }

    /// CF packing: `raw * scale_factor + add_offset`, NaN where raw equals `_FillValue`
    /// or `missing_value` (compared on the packed value, as CF says) or is not finite.
    pub(crate) fn unpack(&self, var: &NcVariable, raw: Vec<f64>) -> Result<Vec<f64>, ImportError> {
        let scale = self.attr_f64(var, "scale_factor")?.unwrap_or(1.0);
        let offset = self.attr_f64(var, "add_offset")?.unwrap_or(0.0);
        let fill = self.attr_f64(var, "_FillValue")?;
        let missing = self.attr_f64(var, "missing_value")?;
        Ok(raw
            .into_iter()
            .map(|r| {
                if !r.is_finite() || Some(r) == fill || Some(r) == missing {
                    f64::NAN
                } else {
                    r * scale + offset
                }
            })
            .collect())
    }
}
