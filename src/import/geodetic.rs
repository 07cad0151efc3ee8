//! The geodetic origin of an imported or exported mission and the conversion of latitude and
//! longitude to the local NED frame and back ([`Origin::north_east`], [`Origin::lat_lon`]), by
//! `map_3d` (WGS84 ellipsoid, through earth-centred earth-fixed coordinates, as pymap3d and
//! MATLAB's `geodetic2ned`): no geodesy is written here, and `crate::export` converts with
//! this module.
//!
//! Only north and east come from the ellipsoid: both the point and the origin are taken at the
//! origin's height, so that the tangent plane's "down" axis, which drops below the sea surface
//! by `d^2 / 2R` with the distance `d` (0.8 mm at 100 m, 7.8 cm at 1 km), does not leak into the
//! depth. The depth comes from the mission's altitude (a pressure depth below the surface), see
//! [`super`].

use serde::Serialize;

/// The origin of the NED frame: a point on the sea surface.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Origin {
    /// Latitude (deg, WGS84), positive north.
    pub lat_deg: f64,
    /// Longitude (deg, WGS84), positive east.
    pub lon_deg: f64,
}

impl Origin {
    /// The origin at `lat_deg`, `lon_deg`; refused outside `[-90, 90] x [-180, 180]` degrees
    /// or at a pole (where north is undefined).
    pub fn new(lat_deg: f64, lon_deg: f64) -> Result<Self, String> {
        check_lat_lon(lat_deg, lon_deg)?;
        if lat_deg.abs() >= 89.9 {
            return Err(format!(
                "latitude {lat_deg} deg is within 0.1 deg of a pole, where NED is undefined"
            ));
        }
        Ok(Self { lat_deg, lon_deg })
    }

    /// North and east (m) of the point at `lat_deg`, `lon_deg` from the origin.
    pub fn north_east(&self, lat_deg: f64, lon_deg: f64) -> [f64; 2] {
        let (n, e, _) = map_3d::geodetic2ned(
            lat_deg.to_radians(),
            lon_deg.to_radians(),
            0.0,
            self.lat_deg.to_radians(),
            self.lon_deg.to_radians(),
            0.0,
            map_3d::Ellipsoid::WGS84,
        );
        [n, e]
    }

    /// Latitude and longitude (deg) of the point on the sea surface `north`, `east` (m) from
    /// the origin: [`Self::north_east`] inverted, by `map_3d`'s `ned2geodetic`. The point of
    /// `north_east` lies `d` below the tangent plane (the surface curves away from it), so the
    /// inverse is taken at that `d`, found from a first guess on the plane: the round trip
    /// `north_east(lat_lon(n, e))` returns `(n, e)` to a micrometre at 10 km.
    pub fn lat_lon(&self, north: f64, east: f64) -> [f64; 2] {
        if north == 0.0 && east == 0.0 {
            return [self.lat_deg, self.lon_deg];
        }
        let (lat0, lon0) = (self.lat_deg.to_radians(), self.lon_deg.to_radians());
        let wgs84 = map_3d::Ellipsoid::WGS84;
        let (mut lat, mut lon, _) = map_3d::ned2geodetic(north, east, 0.0, lat0, lon0, 0.0, wgs84);
        for _ in 0..2 {
            let (_, _, down) = map_3d::geodetic2ned(lat, lon, 0.0, lat0, lon0, 0.0, wgs84);
            (lat, lon, _) = map_3d::ned2geodetic(north, east, down, lat0, lon0, 0.0, wgs84);
        }
        [lat.to_degrees(), lon.to_degrees()]
    }
}

/// `Ok` for a finite latitude in `[-90, 90]` and longitude in `[-180, 180]` degrees.
pub fn check_lat_lon(lat_deg: f64, lon_deg: f64) -> Result<(), String> {
    if !(lat_deg.is_finite() && (-90.0..=90.0).contains(&lat_deg)) {
        return Err(format!("latitude {lat_deg} deg is outside [-90, 90]"));
    }
    if !(lon_deg.is_finite() && (-180.0..=180.0).contains(&lon_deg)) {
        return Err(format!("longitude {lon_deg} deg is outside [-180, 180]"));
    }
    Ok(())
}

/// Parse `LAT,LON` (degrees), e.g. `--origin 47.3977,8.5456`.
pub fn parse_origin(text: &str) -> Result<Origin, String> {
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("{text:?}: expected LAT,LON in degrees, e.g. 47.3977,8.5456"))?;
    match v.as_slice() {
        [lat, lon] => Origin::new(*lat, *lon),
        _ => Err(format!(
            "{text:?}: expected two numbers LAT,LON, got {}",
            v.len()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// WGS84 radii of curvature at `lat` (rad): meridian `M` and prime vertical `N`.
    fn radii(lat: f64) -> (f64, f64) {
        let a = 6_378_137.0;
        let f = 1.0 / 298.257_223_563;
        let e2 = f * (2.0 - f);
        let w = 1.0 - e2 * lat.sin().powi(2);
        (a * (1.0 - e2) / w.powf(1.5), a / w.sqrt())
    }

    #[test]
    fn small_offsets_match_the_radii_of_curvature() {
        // 100 m scale: arc length and tangent-plane coordinate differ by d^3 / (6 R^2), 4 um.
        for lat in [0.0, 35.0, 47.3977, -60.0] {
            let o = Origin::new(lat, 8.5).unwrap();
            let (m, n) = radii(f64::to_radians(lat));
            let dlat = 0.0009;
            let ne = o.north_east(lat + dlat, 8.5);
            assert!(
                (ne[0] - m * dlat.to_radians()).abs() < 1e-3,
                "{lat}: {ne:?}"
            );
            assert!(ne[1].abs() < 1e-6, "{lat}: {ne:?}");
            let dlon = 0.0012;
            let ne = o.north_east(lat, 8.5 + dlon);
            let east = n * f64::to_radians(lat).cos() * dlon.to_radians();
            assert!((ne[1] - east).abs() < 1e-3, "{lat}: {ne:?} vs {east}");
        }
    }

    #[test]
    fn lat_lon_inverts_north_east() {
        for (lat, lon) in [
            (0.0, 0.0),
            (60.3946, 5.3131),
            (-33.86, 151.21),
            (89.0, -179.5),
        ] {
            let o = Origin::new(lat, lon).unwrap();
            for (n, e) in [
                (0.0, 0.0),
                (190.0, -45.0),
                (-10_000.0, 7_000.0),
                (3.5, 10_000.0),
            ] {
                let ll = o.lat_lon(n, e);
                let back = o.north_east(ll[0], ll[1]);
                let err = (back[0] - n).hypot(back[1] - e);
                assert!(
                    err < 1e-6,
                    "({lat}, {lon}) + ({n}, {e}): {back:?}, {err:e} m"
                );
            }
        }
    }

    #[test]
    fn origins_are_checked_and_parsed() {
        assert_eq!(
            parse_origin("47.5, -122.25").unwrap(),
            Origin {
                lat_deg: 47.5,
                lon_deg: -122.25
            }
        );
        for bad in ["47.5", "a,b", "91,0", "0,181", "90,0", "1,2,3"] {
            assert!(parse_origin(bad).is_err(), "{bad}");
        }
    }
}
