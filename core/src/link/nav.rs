//! `nav` from the vehicle ([`NavMsg`]) and `helm` to it ([`HelmMsg`]).

use super::*;

/// Navigation from the vehicle: position, attitude, speed through water and the
/// altitude a DVL measures (seafloor depth minus vehicle depth).
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NavMsg {
    pub seq: u64,
    /// Simulated (vehicle) time since mission start, s.
    pub t_s: f32,
    pub x_m: f32,
    pub y_m: f32,
    pub depth_m: f32,
    pub heading_rad: f32,
    pub speed_mps: f32,
    pub altitude_m: f32,
    /// 1 when `altitude_m` holds a measurement (the DVL has bottom lock), else 0.
    pub altitude_valid: u32,
}

/// Validated navigation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Nav {
    pub seq: u64,
    pub state: VehicleState,
    pub altitude_m: Option<f32>,
}

impl NavMsg {
    pub fn new(seq: u64, s: &VehicleState, altitude_m: Option<f32>) -> Self {
        let alt = altitude_m.filter(|a| a.is_finite());
        NavMsg {
            seq,
            t_s: s.t_s,
            x_m: s.x_m,
            y_m: s.y_m,
            depth_m: s.depth_m,
            heading_rad: s.heading_rad,
            speed_mps: s.speed_mps,
            altitude_m: alt.unwrap_or(0.0),
            altitude_valid: u32::from(alt.is_some()),
        }
    }

    pub fn validate(&self) -> Result<Nav, LinkError> {
        let state = state(
            self.t_s,
            self.x_m,
            self.y_m,
            self.depth_m,
            self.heading_rad,
            self.speed_mps,
        )?;
        let altitude_m = match self.altitude_valid {
            0 => None,
            1 => Some(in_range("altitude_m", self.altitude_m, -100.0, 12_000.0)?),
            v => {
                return Err(LinkError::UnknownCode {
                    field: "altitude_valid",
                    value: v,
                });
            }
        };
        Ok(Nav {
            seq: self.seq,
            state,
            altitude_m,
        })
    }
}

wire_enum! {
    /// What the helm is steering for.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum HelmMode: u32 (code, from_code) {
        /// Following the mission plan.
        Mission = 0,
        /// The safe behaviour: no plan to follow, stale navigation or an abort.
        Safe = 1,
    }
}

/// A helm set-point from the vehicle computer.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct HelmMsg {
    pub seq: u64,
    /// The navigation message this set-point answers (lock-step simulation waits for it).
    pub nav_seq: u64,
    pub t_s: f32,
    pub heading_rad: f32,
    pub speed_mps: f32,
    pub depth_m: f32,
    /// [`HelmMode::code`].
    pub mode: u32,
    /// [`Mode::code`] of the vehicle computer when it sent this (what a trace records).
    pub vehicle_mode: u32,
}

/// A validated helm set-point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HelmCmd {
    pub seq: u64,
    pub nav_seq: u64,
    pub t_s: f32,
    pub helm: Helm,
    pub mode: HelmMode,
    pub vehicle_mode: Mode,
}

impl HelmMsg {
    pub fn new(seq: u64, nav_seq: u64, t_s: f32, helm: &Helm, mode: HelmMode) -> Self {
        HelmMsg {
            seq,
            nav_seq,
            t_s,
            heading_rad: helm.heading_rad,
            speed_mps: helm.speed_mps,
            depth_m: helm.depth_m,
            mode: mode.code(),
            vehicle_mode: Mode::Idle.code(),
        }
    }

    /// The same set-point, stamped with the vehicle computer's mode.
    pub fn with_vehicle_mode(self, m: Mode) -> Self {
        HelmMsg {
            vehicle_mode: m.code(),
            ..self
        }
    }

    pub fn validate(&self) -> Result<HelmCmd, LinkError> {
        let mode = HelmMode::from_code(self.mode).ok_or(LinkError::UnknownCode {
            field: "mode",
            value: self.mode,
        })?;
        Ok(HelmCmd {
            seq: self.seq,
            nav_seq: self.nav_seq,
            t_s: in_range("t_s", self.t_s, 0.0, f32::MAX)?,
            helm: Helm {
                heading_rad: heading("heading_rad", self.heading_rad)?,
                speed_mps: in_range("speed_mps", self.speed_mps, 0.0, SPEED_RANGE_MPS.1)?,
                depth_m: in_range("depth_m", self.depth_m, DEPTH_RANGE_M.0, DEPTH_RANGE_M.1)?,
            },
            mode,
            vehicle_mode: Mode::from_code(self.vehicle_mode).ok_or(LinkError::UnknownCode {
                field: "vehicle_mode",
                value: self.vehicle_mode,
            })?,
        })
    }
}
