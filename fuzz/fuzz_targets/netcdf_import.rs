//! Any bytes given as a NetCDF file must import, through both NetCDF importers (GEBCO
//! bathymetry and HYCOM currents), to an error that names the input, or to a grid
//! whose sizes agree with its axes and whose values are finite.
//!
//! Input: the whole file. Seeds are the reference-written fixtures (NetCDF-3 CDF-1/2/5,
//! NetCDF-4 chunked and deflated).
#![no_main]

use auvplan::import::fuzz_netcdf_bytes;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let (floor, currents) = fuzz_netcdf_bytes(data);
    match floor {
        Ok(g) => {
            assert_eq!(g.values.len(), usize::from(g.nx) * usize::from(g.ny));
            assert!(g.values.iter().all(|v| v.is_finite()));
        }
        Err(e) => assert!(e.to_string().starts_with("<fuzz input>"), "{e}"),
    }
    match currents {
        Ok(c) => {
            let n = usize::from(c.nx) * usize::from(c.ny) * c.depths_m.len() * c.times_s.len();
            assert_eq!(c.u_raw.len(), n);
            assert_eq!(c.v_raw.len(), n);
            assert!(c.scale_mps.is_finite() && c.scale_mps > 0.0);
        }
        Err(e) => assert!(e.to_string().starts_with("<fuzz input>"), "{e}"),
    }
});
