//! One value outside what its option accepts.

use std::fmt;

/// One out-of-range value, named by its dotted field path.
#[derive(Clone, Debug, PartialEq)]
pub struct FieldProblem {
    /// Dotted field path, e.g. `allocation.lambda_start` or `leaves.colour[2]`.
    pub path: String,
    /// The offending value, as text.
    pub value: String,
    /// What was expected, e.g. `0 to 1`.
    pub expected: String,
}

impl fmt::Display for FieldProblem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} = {} is out of range (expected {})",
            self.path, self.value, self.expected
        )
    }
}
