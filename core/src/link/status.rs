//! `status` from the vehicle computer: its mode, error and cycle figures
//! ([`StatusMsg`]).

use super::*;

wire_enum! {
    /// The vehicle computer's mission mode.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Mode: u32 (code, from_code, name) {
        /// No mission loaded.
        Idle = 0 => "idle",
        /// A mission is loaded and a plan is being searched for.
        Planning = 1 => "planning",
        /// Following a plan.
        Executing = 2 => "executing",
        /// In the safe behaviour (stale navigation, no plan, a violated spec); see
        /// `last_error`.
        Safe = 3 => "safe",
        /// The mission's spec holds.
        Done = 4 => "done",
        /// Stopped by an abort command; in the safe behaviour until the next upload.
        Aborted = 5 => "aborted",
        /// No powered ascent is clear: thrusters stopped, rising on positive buoyancy.
        Float = 6 => "float",
    }
}

impl Mode {
    /// A mission is in progress: a plain upload is refused, a re-task is not.
    pub const fn is_active(self) -> bool {
        matches!(
            self,
            Mode::Planning | Mode::Executing | Mode::Safe | Mode::Float
        )
    }
}

wire_enum! {
    /// Why the vehicle computer is in its current mode, or the last thing that went
    /// wrong.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum StatusError: u32 (code, from_code, name) {
        None = 0 => "none",
        /// No navigation for longer than the stale limit.
        StaleNav = 1 => "stale navigation",
        /// A navigation message failed validation.
        BadNav = 2 => "invalid navigation message",
        /// The planner found no plan within its budget.
        NoPlan = 3 => "no plan found",
        /// The DFA reached its dead state: the spec can no longer hold.
        SpecViolated = 4 => "spec violated (dead DFA state)",
        /// The navigated position has a label outside the compiled alphabet.
        UnknownLabel = 5 => "label outside the compiled alphabet",
        /// The checkpoint could not be written.
        Storage = 6 => "checkpoint write failed",
        /// The endurance left would not cover the rest of the plan: tasks abandoned,
        /// the vehicle goes to recovery and surfaces.
        Endurance = 7 => "endurance: tasks abandoned, going to recovery",
    }
}

/// Progress of the vehicle computer, published every cycle.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct StatusMsg {
    pub seq: u64,
    /// Time of the last navigation the firmware used, s.
    pub t_s: f32,
    /// [`Mode::code`].
    pub mode: u32,
    /// The automaton state: the DFA's, or a composite's packed tuple (`u32::MAX` when
    /// the tuple is wider).
    pub dfa_state: u32,
    /// Transitions to acceptance from `dfa_state` (`u16::MAX` when unreachable).
    pub dfa_distance: u32,
    pub replans: u32,
    pub plan_steps: u32,
    pub step_index: u32,
    /// [`StatusError::code`].
    pub last_error: u32,
    /// CRC32 of the loaded tables file (0 when idle): which mission is running.
    pub mission_id: u32,
    pub uploads_accepted: u32,
    pub uploads_rejected: u32,
    /// Times the firmware started with this state directory's checkpoint.
    pub restarts: u32,
    /// Distance from the navigated position to the plan, m.
    pub cross_track_m: f32,
    /// Simulated seconds since the last navigation message.
    pub nav_age_s: f32,
    /// Vehicle time at which `mode` was entered, s (`done`: when the mission ended).
    pub mode_since_t_s: f32,
    /// Longest main-loop cycle so far in the firmware thread's own CPU time, s.
    pub cycle_cpu_max_s: f32,
}

/// A validated status.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Status {
    pub seq: u64,
    pub t_s: f32,
    pub mode: Mode,
    pub dfa_state: u32,
    pub dfa_distance: u32,
    pub replans: u32,
    pub plan_steps: u32,
    pub step_index: u32,
    pub last_error: StatusError,
    pub mission_id: u32,
    pub uploads_accepted: u32,
    pub uploads_rejected: u32,
    pub restarts: u32,
    pub cross_track_m: f32,
    pub nav_age_s: f32,
    pub mode_since_t_s: f32,
    pub cycle_cpu_max_s: f32,
}

impl StatusMsg {
    pub fn validate(&self) -> Result<Status, LinkError> {
        let mode = Mode::from_code(self.mode).ok_or(LinkError::UnknownCode {
            field: "mode",
            value: self.mode,
        })?;
        let last_error = StatusError::from_code(self.last_error).ok_or(LinkError::UnknownCode {
            field: "last_error",
            value: self.last_error,
        })?;
        Ok(Status {
            seq: self.seq,
            t_s: in_range("t_s", self.t_s, 0.0, f32::MAX)?,
            mode,
            dfa_state: self.dfa_state,
            dfa_distance: self.dfa_distance,
            replans: self.replans,
            plan_steps: self.plan_steps,
            step_index: self.step_index,
            last_error,
            mission_id: self.mission_id,
            uploads_accepted: self.uploads_accepted,
            uploads_rejected: self.uploads_rejected,
            restarts: self.restarts,
            cross_track_m: in_range("cross_track_m", self.cross_track_m, 0.0, f32::MAX)?,
            nav_age_s: in_range("nav_age_s", self.nav_age_s, 0.0, f32::MAX)?,
            mode_since_t_s: in_range("mode_since_t_s", self.mode_since_t_s, 0.0, f32::MAX)?,
            cycle_cpu_max_s: in_range("cycle_cpu_max_s", self.cycle_cpu_max_s, 0.0, f32::MAX)?,
        })
    }
}
