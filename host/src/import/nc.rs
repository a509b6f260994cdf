//! Reading NetCDF (3 and 4) through the georust `netcdf` crate: coordinate variables,
//! CF packing attributes and dimension checks, every error naming file and variable.

use std::path::Path;

use netcdf::AttributeValue;

use super::ImportError;

pub(crate) fn open(path: &Path) -> Result<netcdf::File, ImportError> {
    if !path.exists() {
        return Err(ImportError::new(path, "", "file not found"));
    }
    netcdf::open(path).map_err(|e| {
        ImportError::new(
            path,
            "",
            format!("expected a NetCDF-3 or NetCDF-4 file: {e}"),
        )
    })
}

pub(crate) fn variable<'f>(
    path: &Path,
    file: &'f netcdf::File,
    name: &str,
) -> Result<netcdf::Variable<'f>, ImportError> {
    file.variable(name).ok_or_else(|| {
        let found: Vec<String> = file.variables().map(|v| v.name()).collect();
        ImportError::new(
            path,
            format!("variable `{name}`"),
            format!("expected in the file, found only ({})", found.join(", ")),
        )
    })
}

pub(crate) fn dim_names(var: &netcdf::Variable<'_>) -> Vec<String> {
    var.dimensions().iter().map(|d| d.name()).collect()
}

/// Checks that `var` has exactly the dimensions `want`, by name and in order.
pub(crate) fn expect_dims(
    path: &Path,
    var: &netcdf::Variable<'_>,
    want: &[&str],
) -> Result<Vec<usize>, ImportError> {
    let names = dim_names(var);
    if names != want {
        return Err(ImportError::new(
            path,
            format!("variable `{}`", var.name()),
            format!(
                "expected dimensions ({}), found ({})",
                want.join(", "),
                names.join(", ")
            ),
        ));
    }
    Ok(var.dimensions().iter().map(|d| d.len()).collect())
}

/// All values of `var` as f64 (the library converts from the stored type).
pub(crate) fn values_f64(path: &Path, var: &netcdf::Variable<'_>) -> Result<Vec<f64>, ImportError> {
    var.get_values::<f64, _>(..).map_err(|e| {
        ImportError::new(
            path,
            format!("variable `{}`", var.name()),
            format!("expected numeric values: {e}"),
        )
    })
}

/// A 1-D coordinate variable named after its dimension, as f64.
pub(crate) fn coordinate(
    path: &Path,
    file: &netcdf::File,
    name: &str,
) -> Result<Vec<f64>, ImportError> {
    let var = variable(path, file, name)?;
    expect_dims(path, &var, &[name])?;
    let v = values_f64(path, &var)?;
    let (scale, offset) = (
        attr_f64(path, &var, "scale_factor")?.unwrap_or(1.0),
        attr_f64(path, &var, "add_offset")?.unwrap_or(0.0),
    );
    Ok(v.into_iter().map(|x| x * scale + offset).collect())
}

/// Looks an attribute up by listing them: asking libnetcdf for a missing attribute of
/// a NetCDF-4 variable by name makes HDF5 print diagnostics to stderr.
fn attr_value(var: &netcdf::Variable<'_>, name: &str) -> Option<netcdf::Result<AttributeValue>> {
    var.attributes()
        .find(|a| a.name() == name)
        .map(|a| a.value())
}

/// A numeric attribute as f64 (the first element of an array attribute).
pub(crate) fn attr_f64(
    path: &Path,
    var: &netcdf::Variable<'_>,
    name: &str,
) -> Result<Option<f64>, ImportError> {
    let Some(value) = attr_value(var, name) else {
        return Ok(None);
    };
    let bad = |msg: String| {
        ImportError::new(
            path,
            format!("variable `{}` attribute `{name}`", var.name()),
            msg,
        )
    };
    let value = value.map_err(|e| bad(format!("unreadable: {e}")))?;
    let first = match value {
        AttributeValue::Uchars(v) => v.first().map(|&x| f64::from(x)),
        AttributeValue::Schars(v) => v.first().map(|&x| f64::from(x)),
        AttributeValue::Ushorts(v) => v.first().map(|&x| f64::from(x)),
        AttributeValue::Shorts(v) => v.first().map(|&x| f64::from(x)),
        AttributeValue::Uints(v) => v.first().map(|&x| f64::from(x)),
        AttributeValue::Ints(v) => v.first().map(|&x| f64::from(x)),
        AttributeValue::Ulonglongs(v) => v.first().map(|&x| x as f64),
        AttributeValue::Longlongs(v) => v.first().map(|&x| x as f64),
        AttributeValue::Floats(v) => v.first().map(|&x| f64::from(x)),
        AttributeValue::Doubles(v) => v.first().copied(),
        AttributeValue::Str(s) => return Err(bad(format!("expected a number, found \"{s}\""))),
        AttributeValue::Strs(_) => return Err(bad("expected a number, found strings".into())),
        scalar => Some(f64::try_from(scalar).map_err(|e| bad(format!("expected a number: {e}")))?),
    };
    first
        .map(Some)
        .ok_or_else(|| bad("expected a number, found an empty array".into()))
}

pub(crate) fn attr_string(var: &netcdf::Variable<'_>, name: &str) -> Option<String> {
    match attr_value(var, name)?.ok()? {
        AttributeValue::Str(s) => Some(s),
        AttributeValue::Strs(v) => v.into_iter().next(),
        _ => None,
    }
}

/// CF packing: `raw * scale_factor + add_offset`, NaN where raw equals `_FillValue`
/// or `missing_value` (compared on the packed value, as CF says) or is not finite.
pub(crate) fn unpack(
    path: &Path,
    var: &netcdf::Variable<'_>,
    raw: Vec<f64>,
) -> Result<Vec<f64>, ImportError> {
    let scale = attr_f64(path, var, "scale_factor")?.unwrap_or(1.0);
    let offset = attr_f64(path, var, "add_offset")?.unwrap_or(0.0);
    let fill = attr_f64(path, var, "_FillValue")?;
    let missing = attr_f64(path, var, "missing_value")?;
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
