//! The `planner` section: search and improvement budgets, the seed, and the knobs of
//! class selection, target sampling and steering. Postcard, validated on decode.

use serde::{Deserialize, Serialize};

use crate::error::{DecodeError, DecodeErrorKind as K, Section};
use crate::le::{Full, Reader, Sink, SinkExt};
use crate::wire::wire_enum;

/// Planner settings; [`PlannerSettings::default`] is what `auvplan compile` writes
/// unless the mission's `[planner]` table says otherwise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PlannerSettings {
    /// Seed of the planner's random stream: same seed and tables, same plan.
    pub seed: u64,
    /// Search iterations before the planner gives up (`BudgetExhausted` until then).
    pub max_iterations: u32,
    /// Shortcut attempts on the first solution before it is reported.
    pub improve_iterations: u32,
    /// Most propagation steps of one tree extension.
    pub extend_steps: u16,
    /// A tree vertex is added every this many steps (and wherever the region or the
    /// DFA state changes).
    pub vertex_every_steps: u16,
    /// Abstract steps ahead on the class's shortest abstract path that the target is
    /// sampled at.
    pub lookahead_regions: u8,
    /// Target noise radius as a fraction of the distance to the target region's vertex.
    pub target_spread: f32,
    /// Probability of sampling the target in a random neighbour region instead.
    pub explore_prob: f32,
    /// Exponent of the heuristic in the class weight (see `tree`).
    pub greed: f32,
    /// An extension stops this close to its target; the recovery point counts as
    /// reached this close.
    pub reach_radius_m: f32,
    /// Probability that an extension runs at `max_speed` rather than `cruise_speed`.
    pub fast_prob: f32,
    /// Seconds ahead that the seafloor is looked at for depth tracking.
    pub depth_lookahead_s: f32,
    /// Largest current speed in the world's forecast (compiled from its grid nodes,
    /// which bound the interpolated field): the endurance lower bound uses it.
    pub max_current_mps: f32,
    /// How the tree is guided: [`GUIDE_CLASSES`] (equivalence classes, the paper) or
    /// [`GUIDE_LEAD`] (lead following, the prior work; see `lead`).
    pub guide: u8,
    /// Lead following: search iterations between lead recomputations.
    pub lead_every: u16,
    /// What the plan minimises: [`OBJECTIVE_TIME`] (the duration; extensions at
    /// `max_speed` or `cruise_speed` by `fast_prob`) or [`OBJECTIVE_ENERGY`] (the
    /// energy of the power model; each extension picks its speed from
    /// [`energy_speeds`]).
    pub objective: u8,
    /// How a plain tree extension moves the vehicle: [`EXTENSION_STEER`] (helm
    /// steering toward a sampled target, [`super::steer`]) or [`EXTENSION_RANDOM`]
    /// (the prior work's random controls, [`super::random_control`]). In process
    /// only, for comparison runs (`auvplan bench`): not in the tables (postcard skips
    /// it, so the planner section's bytes are as before), decoded as
    /// [`EXTENSION_STEER`].
    #[serde(skip)]
    pub extension: u8,
}

wire_enum! {
    /// How the tree is guided, as the `guide` byte carries it.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Guide: u8 (code, from_code) {
        /// Select equivalence classes by heuristic and selection count (the paper).
        Classes = 0,
        /// Follow a lead recomputed over adaptive abstract-state weights (prior work).
        Lead = 1,
    }
}

wire_enum! {
    /// What the plan minimises, as the `objective` byte carries it.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Objective: u8 (code, from_code) {
        /// The plan's duration.
        Time = 0,
        /// The plan's energy (`VehicleParams::step_energy_j` summed).
        Energy = 1,
    }
}

wire_enum! {
    /// How a plain tree extension moves the vehicle, as the `extension` byte says.
    #[derive(Debug, Clone, Copy, PartialEq, Eq)]
    pub enum Extension: u8 (code, from_code) {
        /// Helm steering toward a sampled target (crab, seafloor tracking).
        Steer = 0,
        /// A random control held for a random duration (Plaku 2012, Syclop).
        Random = 1,
    }
}

/// `extension`: steer toward a sampled target.
pub const EXTENSION_STEER: u8 = Extension::Steer.code();
/// `extension`: a random control for a random duration.
pub const EXTENSION_RANDOM: u8 = Extension::Random.code();

/// `objective`: minimise the duration.
pub const OBJECTIVE_TIME: u8 = Objective::Time.code();
/// `objective`: minimise the energy.
pub const OBJECTIVE_ENERGY: u8 = Objective::Energy.code();

/// Speeds an extension may run at under [`OBJECTIVE_ENERGY`], m/s: a fixed set from a
/// steerage speed (half way from `min_control_speed` to cruise: depth control and
/// some turn rate left) through cruise to `max_speed`. Cruise is listed twice, so it
/// is drawn twice as often: with the default power model it is the cheapest speed
/// in still water, and the others are for currents (faster into a head current).
pub fn energy_speeds(p: &crate::vehicle::VehicleParams) -> [f32; 6] {
    let c = p.cruise_speed_mps;
    let lo = 0.5 * (p.min_control_speed_mps + c);
    let up = (p.max_speed_mps - c).max(0.0);
    [lo, c, c, c + up / 3.0, c + 2.0 * up / 3.0, p.max_speed_mps]
}

/// The slowest speed of [`energy_speeds`]: the energy lower bound's slowest speed.
pub fn min_energy_speed_mps(p: &crate::vehicle::VehicleParams) -> f32 {
    0.5 * (p.min_control_speed_mps + p.cruise_speed_mps)
}

/// `guide`: select equivalence classes by heuristic and selection count.
pub const GUIDE_CLASSES: u8 = Guide::Classes.code();
/// `guide`: follow a lead recomputed over adaptive abstract-state weights.
pub const GUIDE_LEAD: u8 = Guide::Lead.code();

impl Default for PlannerSettings {
    fn default() -> Self {
        PlannerSettings {
            seed: 1,
            max_iterations: 200_000,
            improve_iterations: 100,
            extend_steps: 80,
            vertex_every_steps: 8,
            lookahead_regions: 2,
            target_spread: 0.3,
            explore_prob: 0.1,
            greed: 4.0,
            reach_radius_m: 3.0,
            fast_prob: 0.8,
            depth_lookahead_s: 10.0,
            max_current_mps: 0.0,
            guide: GUIDE_CLASSES,
            lead_every: 100,
            objective: OBJECTIVE_TIME,
            extension: EXTENSION_STEER,
        }
    }
}

impl PlannerSettings {
    /// Writes the section body.
    pub fn emit<S: Sink + ?Sized>(&self, sink: &mut S) -> Result<(), Full> {
        sink.postcard(self)
    }

    /// Decodes and validates a planner section body.
    pub fn decode(body: &[u8]) -> Result<Self, DecodeError> {
        let mut r = Reader::new(Section::Planner, body);
        let s: PlannerSettings = r.postcard("settings")?;
        r.finish()?;
        s.validate()?;
        Ok(s)
    }

    /// Checks every field's range.
    pub fn validate(&self) -> Result<(), DecodeError> {
        let e = |f, kind| Err(DecodeError::new(Section::Planner, f, kind));
        let range = |v: i64, min: i64, max: i64| K::OutOfRange { value: v, min, max };
        if self.extend_steps == 0 {
            return e("extend_steps", range(0, 1, u16::MAX as i64));
        }
        if self.vertex_every_steps == 0 {
            return e("vertex_every_steps", range(0, 1, u16::MAX as i64));
        }
        if Guide::from_code(self.guide).is_none() {
            return e("guide", range(self.guide as i64, 0, GUIDE_LEAD as i64));
        }
        if Objective::from_code(self.objective).is_none() {
            return e(
                "objective",
                range(self.objective as i64, 0, OBJECTIVE_ENERGY as i64),
            );
        }
        if Extension::from_code(self.extension).is_none() {
            return e(
                "extension",
                range(self.extension as i64, 0, EXTENSION_RANDOM as i64),
            );
        }
        if self.lead_every == 0 {
            return e("lead_every", range(0, 1, u16::MAX as i64));
        }
        if self.lookahead_regions == 0 {
            return e("lookahead_regions", range(0, 1, u8::MAX as i64));
        }
        let unit = [
            ("target_spread", self.target_spread),
            ("explore_prob", self.explore_prob),
            ("fast_prob", self.fast_prob),
        ];
        for (f, v) in unit {
            if !v.is_finite() {
                return e(f, K::NotFinite);
            }
            if !(0.0..=1.0).contains(&v) {
                return e(f, K::Inconsistent);
            }
        }
        let positive = [
            ("greed", self.greed),
            ("reach_radius_m", self.reach_radius_m),
            ("depth_lookahead_s", self.depth_lookahead_s),
        ];
        for (f, v) in positive {
            if !v.is_finite() {
                return e(f, K::NotFinite);
            }
            if v <= 0.0 || v > 1.0e6 {
                return e(f, K::Inconsistent);
            }
        }
        if !self.max_current_mps.is_finite() {
            return e("max_current_mps", K::NotFinite);
        }
        if !(0.0..=1.0e3).contains(&self.max_current_mps) {
            return e("max_current_mps", K::Inconsistent);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::le::SliceSink;

    fn emit(set: &PlannerSettings, buf: &mut [u8]) -> usize {
        let mut s = SliceSink::new(buf);
        set.emit(&mut s).unwrap();
        s.len
    }

    #[test]
    fn round_trips_and_rejects_bad_values() {
        let mut buf = [0u8; 128];
        let mut s = SliceSink::new(&mut buf);
        let set = PlannerSettings {
            seed: 42,
            ..Default::default()
        };
        set.emit(&mut s).unwrap();
        let n = s.len;
        assert_eq!(PlannerSettings::decode(&buf[..n]).unwrap(), set);
        let bad = PlannerSettings {
            explore_prob: 2.0,
            ..set
        };
        assert_eq!(bad.validate().unwrap_err().field, "explore_prob");
        let bad = PlannerSettings {
            greed: f32::NAN,
            ..set
        };
        assert_eq!(bad.validate().unwrap_err().field, "greed");
        assert!(PlannerSettings::decode(&buf[..n - 1]).is_err());
        let bad = PlannerSettings { guide: 2, ..set };
        assert_eq!(bad.validate().unwrap_err().field, "guide");
        let bad = PlannerSettings {
            objective: 2,
            ..set
        };
        assert_eq!(bad.validate().unwrap_err().field, "objective");
        let bad = PlannerSettings {
            lead_every: 0,
            ..set
        };
        assert_eq!(bad.validate().unwrap_err().field, "lead_every");
        let lead = PlannerSettings {
            guide: GUIDE_LEAD,
            ..set
        };
        let n = emit(&lead, &mut buf);
        assert_eq!(PlannerSettings::decode(&buf[..n]).unwrap(), lead);
        let bad = PlannerSettings {
            extension: 2,
            ..set
        };
        assert_eq!(bad.validate().unwrap_err().field, "extension");
    }

    #[test]
    fn the_extension_is_not_in_the_tables() {
        let (mut a, mut b) = ([0u8; 128], [0u8; 128]);
        let set = PlannerSettings::default();
        let random = PlannerSettings {
            extension: EXTENSION_RANDOM,
            ..set
        };
        let n = emit(&set, &mut a);
        let m = emit(&random, &mut b);
        assert_eq!((&a[..n], n), (&b[..m], m));
        let back = PlannerSettings::decode(&b[..n]).unwrap();
        assert_eq!((back.extension, back), (EXTENSION_STEER, set));
    }
}
