//! The host's command error: a message and the exit status its kind carries.

/// A failure with its exit status: 2 bad input, 1 no plan.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlanError {
    pub exit_code: u8,
    pub message: String,
}

impl PlanError {
    /// Bad input (a mission, tables, arguments): exit 2.
    pub fn input(message: impl Into<String>) -> Self {
        PlanError {
            exit_code: 2,
            message: message.into(),
        }
    }

    /// No plan (the spec or the search failed, not the input): exit 1.
    pub fn no_plan(message: impl Into<String>) -> Self {
        PlanError {
            exit_code: 1,
            message: message.into(),
        }
    }
}

impl std::fmt::Display for PlanError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for PlanError {}
