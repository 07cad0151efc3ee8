//! The planner's error ([`PlanError`]): its own file so that every part of the planner can
//! return it without naming the module's root.

/// Errors of planning.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// A field of the mission is out of range.
    #[error("mission plan: `{field}` {reason}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The SCP could not be set up.
    #[error("mission plan: {0}")]
    Solver(String),
}
