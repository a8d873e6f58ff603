//! Geodetic ↔ local NED around home, as ArduPilot does it (a locally flat Earth: metres per
//! degree of latitude constant, of longitude scaled by cos(latitude)). Good to centimetres
//! within the few kilometres a multirotor flies.

use nalgebra::Vector3;

/// m per degree of latitude (ArduPilot's LOCATION_SCALING_FACTOR).
const METRES_PER_DEGREE: f64 = 111_318.84502145034;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GeoPoint {
    pub lat_deg: f64,
    pub lon_deg: f64,
    /// Above mean sea level, m.
    pub alt_m: f64,
}

impl GeoPoint {
    pub fn is_valid(&self) -> bool {
        self.lat_deg.is_finite()
            && self.lon_deg.is_finite()
            && self.alt_m.is_finite()
            && self.lat_deg.abs() <= 90.0
            && self.lon_deg.abs() <= 180.0
    }
}

/// The local NED frame whose origin is `origin` (home on the ground).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LocalFrame {
    pub origin: GeoPoint,
}

impl LocalFrame {
    fn lon_scale(&self) -> f64 {
        self.origin.lat_deg.to_radians().cos().max(0.01)
    }

    pub fn to_ned(&self, p: &GeoPoint) -> Vector3<f64> {
        Vector3::new(
            (p.lat_deg - self.origin.lat_deg) * METRES_PER_DEGREE,
            (p.lon_deg - self.origin.lon_deg) * METRES_PER_DEGREE * self.lon_scale(),
            self.origin.alt_m - p.alt_m,
        )
    }

    pub fn to_geo(&self, ned: &Vector3<f64>) -> GeoPoint {
        GeoPoint {
            lat_deg: self.origin.lat_deg + ned.x / METRES_PER_DEGREE,
            lon_deg: self.origin.lon_deg + ned.y / (METRES_PER_DEGREE * self.lon_scale()),
            alt_m: self.origin.alt_m - ned.z,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_scale() {
        let f = LocalFrame {
            origin: GeoPoint {
                lat_deg: -35.363261,
                lon_deg: 149.16523,
                alt_m: 584.0,
            },
        };
        let ned = Vector3::new(120.5, -40.25, -32.0);
        let g = f.to_geo(&ned);
        assert!((f.to_ned(&g) - ned).norm() < 1e-6);
        assert!((g.alt_m - 616.0).abs() < 1e-9);
        // 1e-5 degrees of latitude is about 1.113 m.
        let north = f.to_ned(&GeoPoint {
            lat_deg: -35.363251,
            ..f.origin
        });
        assert!((north.x - 1.1132).abs() < 1e-3);
    }
}
