//! The one local projection between latitude/longitude (WGS-84, degrees) and the
//! mission's local frame (x east, y north, metres about the mission origin), used by
//! every import and export; plus UTM, for MOOS-IvP's local frame.
//!
//! Local frame: a transverse Mercator on the WGS-84 ellipsoid, central meridian
//! through the origin, scale 1 on that meridian, false northing chosen so the origin
//! maps to (0, 0). It is conformal, so small shapes and angles keep; its scale error
//! is about x² / (2 R²): 0.3 ppm 5 km east or west of the origin (1.5 mm), 1.2 ppm at
//! 10 km, 31 ppm at 50 km; north-south there is none. Grid north turns from true north
//! by the meridian convergence, Δlon · sin(lat): 0.05° 5 km from the origin at 45°N.
//! The series are Krüger's to sixth order in n (Karney 2011), accurate to better than
//! a millimetre within 1000 km of the central meridian, far beyond any mission here.

use serde::{Deserialize, Serialize};

/// A mission's origin on the chart: latitude and longitude, degrees (WGS-84).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Origin {
    pub lat: f64,
    pub lon: f64,
}

const WGS84_A: f64 = 6_378_137.0;
const WGS84_F: f64 = 1.0 / 298.257_223_563;

/// Krüger series coefficients for the WGS-84 ellipsoid.
#[derive(Debug, Clone, Copy)]
struct Kruger {
    /// Rectifying radius A.
    a_rect: f64,
    e: f64,
    alpha: [f64; 6],
    beta: [f64; 6],
}

fn kruger() -> Kruger {
    let f = WGS84_F;
    let n = f / (2.0 - f);
    let (n2, n3, n4, n5, n6) = (n * n, n.powi(3), n.powi(4), n.powi(5), n.powi(6));
    let a_rect = WGS84_A / (1.0 + n) * (1.0 + n2 / 4.0 + n4 / 64.0 + n6 / 256.0);
    let alpha = [
        n / 2.0 - 2.0 * n2 / 3.0 + 5.0 * n3 / 16.0 + 41.0 * n4 / 180.0 - 127.0 * n5 / 288.0
            + 7891.0 * n6 / 37800.0,
        13.0 * n2 / 48.0 - 3.0 * n3 / 5.0 + 557.0 * n4 / 1440.0 + 281.0 * n5 / 630.0
            - 1_983_433.0 * n6 / 1_935_360.0,
        61.0 * n3 / 240.0 - 103.0 * n4 / 140.0
            + 15061.0 * n5 / 26880.0
            + 167_603.0 * n6 / 181_440.0,
        49561.0 * n4 / 161_280.0 - 179.0 * n5 / 168.0 + 6_601_661.0 * n6 / 7_257_600.0,
        34729.0 * n5 / 80640.0 - 3_418_889.0 * n6 / 1_995_840.0,
        212_378_941.0 * n6 / 319_334_400.0,
    ];
    let beta = [
        n / 2.0 - 2.0 * n2 / 3.0 + 37.0 * n3 / 96.0 - n4 / 360.0 - 81.0 * n5 / 512.0
            + 96199.0 * n6 / 604_800.0,
        n2 / 48.0 + n3 / 15.0 - 437.0 * n4 / 1440.0 + 46.0 * n5 / 105.0
            - 1_118_711.0 * n6 / 3_870_720.0,
        17.0 * n3 / 480.0 - 37.0 * n4 / 840.0 - 209.0 * n5 / 4480.0 + 5569.0 * n6 / 90720.0,
        4397.0 * n4 / 161_280.0 - 11.0 * n5 / 504.0 - 830_251.0 * n6 / 7_257_600.0,
        4583.0 * n5 / 161_280.0 - 108_847.0 * n6 / 3_991_680.0,
        20_648_693.0 * n6 / 638_668_800.0,
    ];
    Kruger {
        a_rect,
        e: (f * (2.0 - f)).sqrt(),
        alpha,
        beta,
    }
}

/// A transverse Mercator about `lon0_deg`, scale `k0` on it; (easting, northing) with
/// no false offsets (northing 0 at the equator).
#[derive(Debug, Clone, Copy)]
pub struct TransverseMercator {
    lon0_deg: f64,
    k0: f64,
    k: Kruger,
}

impl TransverseMercator {
    pub fn new(lon0_deg: f64, k0: f64) -> Self {
        TransverseMercator {
            lon0_deg,
            k0,
            k: kruger(),
        }
    }

    /// (lat, lon) degrees -> (easting, northing) metres.
    pub fn forward(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let e = self.k.e;
        let phi = lat_deg.to_radians();
        let lam = wrap_deg(lon_deg - self.lon0_deg).to_radians();
        let s = phi.sin();
        let t = (s.atanh() - e * (e * s).atanh()).sinh();
        let xi_p = t.atan2(lam.cos());
        let eta_p = (lam.sin() / (1.0 + t * t).sqrt()).atanh();
        let (mut xi, mut eta) = (xi_p, eta_p);
        for (j, a) in self.k.alpha.iter().enumerate() {
            let m = 2.0 * (j as f64 + 1.0);
            xi += a * (m * xi_p).sin() * (m * eta_p).cosh();
            eta += a * (m * xi_p).cos() * (m * eta_p).sinh();
        }
        (self.k0 * self.k.a_rect * eta, self.k0 * self.k.a_rect * xi)
    }

    /// (easting, northing) metres -> (lat, lon) degrees.
    pub fn inverse(&self, easting: f64, northing: f64) -> (f64, f64) {
        let e = self.k.e;
        let xi = northing / (self.k0 * self.k.a_rect);
        let eta = easting / (self.k0 * self.k.a_rect);
        let (mut xi_p, mut eta_p) = (xi, eta);
        for (j, b) in self.k.beta.iter().enumerate() {
            let m = 2.0 * (j as f64 + 1.0);
            xi_p -= b * (m * xi).sin() * (m * eta).cosh();
            eta_p -= b * (m * xi).cos() * (m * eta).sinh();
        }
        let tau_p = xi_p.sin() / (eta_p.sinh().powi(2) + xi_p.cos().powi(2)).sqrt();
        let lam = eta_p.sinh().atan2(xi_p.cos());
        // Conformal -> geodetic latitude by Newton's method on tau = tan(phi) (Karney).
        let e2 = e * e;
        let mut tau = tau_p;
        for _ in 0..8 {
            let sigma = (e * (e * tau / (1.0 + tau * tau).sqrt()).atanh()).sinh();
            let tau_i = tau * (1.0 + sigma * sigma).sqrt() - sigma * (1.0 + tau * tau).sqrt();
            let d = (tau_p - tau_i) * (1.0 + (1.0 - e2) * tau * tau)
                / ((1.0 - e2) * (1.0 + tau * tau).sqrt() * (1.0 + tau_i * tau_i).sqrt());
            tau += d;
            if d.abs() < 1e-14 {
                break;
            }
        }
        (
            tau.atan().to_degrees(),
            wrap_deg(self.lon0_deg + lam.to_degrees()),
        )
    }
}

/// Longitude folded into [-180, 180).
pub fn wrap_deg(lon: f64) -> f64 {
    (lon + 180.0).rem_euclid(360.0) - 180.0
}

/// The mission's local frame about its geographic origin.
#[derive(Debug, Clone, Copy)]
pub struct LocalFrame {
    origin: (f64, f64),
    tm: TransverseMercator,
    northing0: f64,
}

impl LocalFrame {
    pub fn new(origin: &Origin) -> Self {
        let tm = TransverseMercator::new(origin.lon, 1.0);
        let (_, northing0) = tm.forward(origin.lat, origin.lon);
        LocalFrame {
            origin: (origin.lat, origin.lon),
            tm,
            northing0,
        }
    }

    pub fn origin(&self) -> Origin {
        Origin {
            lat: self.origin.0,
            lon: self.origin.1,
        }
    }

    /// (lat, lon) degrees -> local (x east, y north) metres.
    pub fn to_local(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let (e, n) = self.tm.forward(lat_deg, lon_deg);
        (e, n - self.northing0)
    }

    /// Local (x, y) metres -> (lat, lon) degrees.
    pub fn to_geo(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        self.tm.inverse(x_m, y_m + self.northing0)
    }
}

/// UTM zone of a longitude (1..=60; the Norway/Svalbard exceptions are not applied,
/// as MOOS-IvP's geodesy does not apply them either).
pub fn utm_zone(lon_deg: f64) -> u8 {
    let z = ((wrap_deg(lon_deg) + 180.0) / 6.0).floor() as i64 + 1;
    z.clamp(1, 60) as u8
}

/// UTM in one zone: easting with the 500 km false easting, northing with the 10 000 km
/// false northing in the southern hemisphere.
#[derive(Debug, Clone, Copy)]
pub struct Utm {
    pub zone: u8,
    pub south: bool,
    tm: TransverseMercator,
}

impl Utm {
    pub fn new(zone: u8, south: bool) -> Self {
        let lon0 = f64::from(zone) * 6.0 - 183.0;
        Utm {
            zone,
            south,
            tm: TransverseMercator::new(lon0, 0.9996),
        }
    }

    pub fn forward(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let (e, n) = self.tm.forward(lat_deg, lon_deg);
        (e + 500_000.0, if self.south { n + 10_000_000.0 } else { n })
    }

    pub fn inverse(&self, easting: f64, northing: f64) -> (f64, f64) {
        let n = if self.south {
            northing - 10_000_000.0
        } else {
            northing
        };
        self.tm.inverse(easting - 500_000.0, n)
    }
}

/// MOOS-IvP's local frame (CMOOSGeodesy): UTM easting/northing in the origin's zone
/// minus the origin's own.
#[derive(Debug, Clone, Copy)]
pub struct MoosLocal {
    utm: Utm,
    e0: f64,
    n0: f64,
}

impl MoosLocal {
    pub fn new(origin: &Origin) -> Self {
        let utm = Utm::new(utm_zone(origin.lon), origin.lat < 0.0);
        let (e0, n0) = utm.forward(origin.lat, origin.lon);
        MoosLocal { utm, e0, n0 }
    }

    pub fn zone(&self) -> u8 {
        self.utm.zone
    }

    pub fn to_local(&self, lat_deg: f64, lon_deg: f64) -> (f64, f64) {
        let (e, n) = self.utm.forward(lat_deg, lon_deg);
        (e - self.e0, n - self.n0)
    }

    pub fn to_geo(&self, x_m: f64, y_m: f64) -> (f64, f64) {
        self.utm.inverse(x_m + self.e0, y_m + self.n0)
    }
}

/// Longitudes brought next to the origin's (handles 0..360 and the antimeridian).
pub fn unwrap_lon(lon: f64, origin_lon: f64) -> f64 {
    origin_lon + wrap_deg(lon - origin_lon)
}

/// Points sampled along each edge of a lat/lon box: parallels are curves in the local
/// frame (sagitta ~ x² tan(lat) / 2R, 2 m over ±5 km at 45°), so corners alone would
/// under-cover the box.
const EDGE_SAMPLES: usize = 16;

/// A lat/lon box (degrees) and depth range (m) -> local (`min`, `max`) as
/// [x, y, depth]: the bounding box of its projected outline.
pub fn geo_box_to_local(
    origin: &Origin,
    lat: [f64; 2],
    lon: [f64; 2],
    depth: [f64; 2],
) -> Result<([f64; 3], [f64; 3]), String> {
    for (name, r, lim) in [
        ("lat", lat, 90.0),
        ("lon", lon, 360.0),
        ("depth", depth, f64::INFINITY),
    ] {
        if !(r[0].is_finite() && r[1].is_finite() && r[0] <= r[1] && r[0] >= -lim && r[1] <= lim) {
            return Err(format!(
                "{name} = [{}, {}]: expected finite [min, max] with min <= max",
                r[0], r[1]
            ));
        }
    }
    let frame = LocalFrame::new(origin);
    let (lo0, lo1) = (
        unwrap_lon(lon[0], origin.lon),
        unwrap_lon(lon[1], origin.lon),
    );
    let lo1 = if lo1 < lo0 { lo1 + 360.0 } else { lo1 };
    let mut pts = Vec::with_capacity(4 * (EDGE_SAMPLES + 1));
    for s in 0..=EDGE_SAMPLES {
        let f = s as f64 / EDGE_SAMPLES as f64;
        let (la, lo) = (lat[0] + f * (lat[1] - lat[0]), lo0 + f * (lo1 - lo0));
        pts.extend([(lat[0], lo), (lat[1], lo), (la, lo0), (la, lo1)]);
    }
    let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for (la, lo) in pts {
        let (x, y) = frame.to_local(la, lo);
        min = [min[0].min(x), min[1].min(y)];
        max = [max[0].max(x), max[1].max(y)];
    }
    Ok(([min[0], min[1], depth[0]], [max[0], max[1], depth[1]]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utm_matches_published_points() {
        // Reference values computed with PROJ (+proj=utm +ellps=WGS84).
        let utm = Utm::new(18, false);
        let (e, n) = utm.forward(36.85, -75.98);
        assert!((e - 412_631.261_8).abs() < 0.001, "{e}");
        assert!((n - 4_078_680.723_4).abs() < 0.001, "{n}");
        let (e, n) = Utm::new(56, true).forward(-33.9, 151.2);
        assert!((e - 333_568.941).abs() < 0.001, "{e}");
        assert!((n - 6_247_473.336_8).abs() < 0.001, "{n}");
        assert_eq!(utm_zone(-75.98), 18);
        assert_eq!(utm_zone(3.0), 31);
        assert_eq!(utm_zone(179.99), 60);
        assert_eq!(utm_zone(-180.0), 1);
    }

    #[test]
    fn round_trips_are_sub_millimetre() {
        for &(lat, lon) in &[(36.85, -75.98), (-33.9, 151.2), (0.0, 0.0), (70.0, 20.0)] {
            let f = LocalFrame::new(&Origin { lat, lon });
            assert_eq!(f.to_local(lat, lon), (0.0, 0.0));
            for &(x, y) in &[(0.0, 0.0), (2000.0, -1500.0), (-20_000.0, 30_000.0)] {
                let (la, lo) = f.to_geo(x, y);
                let (x2, y2) = f.to_local(la, lo);
                assert!((x2 - x).abs() < 1e-6 && (y2 - y).abs() < 1e-6, "{x2} {y2}");
            }
            let m = MoosLocal::new(&Origin { lat, lon });
            let (la, lo) = m.to_geo(1234.0, -987.0);
            let (x, y) = m.to_local(la, lo);
            assert!((x - 1234.0).abs() < 1e-6 && (y + 987.0).abs() < 1e-6);
        }
    }

    #[test]
    fn local_frame_distances_match_the_ellipsoid() {
        // Reference values from PROJ (+proj=tmerc +k=1 +ellps=WGS84).
        let f = LocalFrame::new(&Origin {
            lat: 45.0,
            lon: 10.0,
        });
        let (x, y) = f.to_local(45.0 + 1.0 / 60.0, 10.0);
        assert!(x.abs() < 1e-9);
        assert!((y - 1852.199).abs() < 0.001, "{y}");
        let (x, y) = f.to_local(45.0, 10.0 + 1.0 / 60.0);
        assert!((x - 1314.1139).abs() < 0.001, "{x}");
        assert!((y - 0.1351).abs() < 0.001, "{y}");
    }

    proptest::proptest! {
        #[test]
        fn round_trip_anywhere(lat in -80.0f64..80.0, lon in -180.0f64..180.0,
                               x in -50_000.0f64..50_000.0, y in -50_000.0f64..50_000.0) {
            let f = LocalFrame::new(&Origin { lat, lon });
            let (la, lo) = f.to_geo(x, y);
            let (x2, y2) = f.to_local(la, lo);
            proptest::prop_assert!((x2 - x).abs() < 1e-5 && (y2 - y).abs() < 1e-5, "{} {}", x2 - x, y2 - y);
            let m = MoosLocal::new(&Origin { lat, lon });
            let (la, lo) = m.to_geo(x, y);
            let (x3, y3) = m.to_local(la, lo);
            proptest::prop_assert!((x3 - x).abs() < 1e-5 && (y3 - y).abs() < 1e-5);
        }
    }

    #[test]
    fn longitudes_wrap() {
        assert_eq!(wrap_deg(284.02), 284.02 - 360.0);
        let f = LocalFrame::new(&Origin {
            lat: 0.0,
            lon: 179.99,
        });
        let (x, _) = f.to_local(0.0, -179.99);
        assert!((x - 2226.3899).abs() < 0.001, "{x}");
    }
}
