//! Guided targets from the wire: SET_POSITION_TARGET_LOCAL_NED / GLOBAL_INT with ArduCopter's
//! type-mask rules, MISSION_ITEM with current = 2, and global positions to local NED.

use super::*;

impl MavlinkVehicle {
    /// NED target for a global position in `frame` (lat/lon in degrees, altitude in m).
    pub(super) fn global_to_ned(
        &self,
        frame: MavFrame,
        lat: f64,
        lon: f64,
        alt: f64,
        v: &SimVehicle,
    ) -> Result<Vector3<f64>, Refusal> {
        let ap = v.autopilot();
        let home_alt = ap.home_geo().alt_m;
        let amsl = match frame {
            MavFrame::MAV_FRAME_GLOBAL | MavFrame::MAV_FRAME_GLOBAL_INT => alt,
            MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT
            | MavFrame::MAV_FRAME_GLOBAL_RELATIVE_ALT_INT => home_alt + alt,
            other => {
                return Err(Refusal(format!(
                    "Global target: frame {other:?} not supported"
                )));
            }
        };
        let g = GeoPoint {
            lat_deg: lat,
            lon_deg: lon,
            alt_m: amsl,
        };
        if !g.is_valid() {
            return Err(Refusal("Global target: invalid location".into()));
        }
        // lat = lon = 0 means "keep the current horizontal position" (ArduPilot's convention).
        let mut ned = ap.frame().to_ned(&g);
        if lat == 0.0 && lon == 0.0 {
            let here = v.estimate().position;
            ned.x = here.x;
            ned.y = here.y;
        }
        Ok(ned)
    }

    pub(super) fn guided_mission_item(
        &self,
        frame: MavFrame,
        lat: f64,
        lon: f64,
        alt: f64,
        v: &mut SimVehicle,
    ) -> Result<(), Refusal> {
        if v.autopilot().mode() != FlightMode::Guided {
            return Err(Refusal("Guided go-to: not in GUIDED".into()));
        }
        let target = self.global_to_ned(frame, lat, lon, alt, v)?;
        let landed = v.is_landed();
        v.autopilot_mut().goto(target, None, landed)
    }

    pub(super) fn local_target(
        &self,
        t: &SET_POSITION_TARGET_LOCAL_NED_DATA,
        v: &mut SimVehicle,
    ) -> Result<(), Refusal> {
        let estimate = v.estimate();
        let heading_now = estimate.heading();
        let pos = Vector3::new(t.x as f64, t.y as f64, t.z as f64);
        let vel = Vector3::new(t.vx as f64, t.vy as f64, t.vz as f64);
        let (pos, vel) = match t.coordinate_frame {
            MavFrame::MAV_FRAME_LOCAL_NED => (pos, vel),
            MavFrame::MAV_FRAME_LOCAL_OFFSET_NED => (estimate.position + pos, vel),
            MavFrame::MAV_FRAME_BODY_NED | MavFrame::MAV_FRAME_BODY_OFFSET_NED => {
                let r = Rotation3::from_axis_angle(&Vector3::z_axis(), heading_now);
                (estimate.position + r * pos, r * vel)
            }
            other => {
                return Err(Refusal(format!(
                    "Position target: frame {other:?} not supported"
                )));
            }
        };
        self.apply_target(t.type_mask.bits(), pos, vel, t.yaw, t.yaw_rate, v)
    }

    pub(super) fn global_target(
        &self,
        t: &SET_POSITION_TARGET_GLOBAL_INT_DATA,
        v: &mut SimVehicle,
    ) -> Result<(), Refusal> {
        let mask = t.type_mask.bits();
        let pos = if mask & 0x7 == 0 {
            self.global_to_ned(
                t.coordinate_frame,
                t.lat_int as f64 * 1e-7,
                t.lon_int as f64 * 1e-7,
                t.alt as f64,
                v,
            )?
        } else {
            Vector3::zeros()
        };
        let vel = Vector3::new(t.vx as f64, t.vy as f64, t.vz as f64);
        self.apply_target(mask, pos, vel, t.yaw, t.yaw_rate, v)
    }

    /// Applies a position/velocity target with ArduCopter's type-mask rules.
    pub(super) fn apply_target(
        &self,
        mask: u16,
        pos: Vector3<f64>,
        vel: Vector3<f64>,
        yaw: f32,
        yaw_rate: f32,
        v: &mut SimVehicle,
    ) -> Result<(), Refusal> {
        let use_pos = match mask & 0x7 {
            0 => true,
            0x7 => false,
            _ => {
                return Err(Refusal(format!(
                    "Position target: type mask {mask:#06x} ignores only part of the position"
                )));
            }
        };
        let use_vel = match mask & 0x38 {
            0 => true,
            0x38 => false,
            _ => {
                return Err(Refusal(format!(
                    "Position target: type mask {mask:#06x} ignores only part of the velocity"
                )));
            }
        };
        if !use_pos && !use_vel {
            return Err(Refusal(format!(
                "Position target: type mask {mask:#06x} sets neither position nor velocity"
            )));
        }
        let heading = (mask & 0x400 == 0).then_some(yaw as f64);
        let rate = (mask & 0x800 == 0).then_some(yaw_rate as f64);
        for x in [heading, rate].into_iter().flatten() {
            if !x.is_finite() {
                return Err(Refusal("Position target: yaw is not a number".into()));
            }
        }
        let (now, landed) = (v.time(), v.is_landed());
        let ap = v.autopilot_mut();
        match (use_pos, use_vel) {
            (true, false) => ap.goto(pos, heading, landed),
            (false, true) => {
                let yaw = heading
                    .map(YawTarget::Heading)
                    .or(rate.map(YawTarget::Rate));
                ap.fly_velocity(vel, yaw, now, landed)
            }
            _ => ap.fly_position_velocity(pos, vel, heading, landed),
        }
    }
}
