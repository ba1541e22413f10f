//! Errors of a distributed render: the renderer's, a message that could not be delivered, or a
//! message that is not what its phase expects (named with the rank it came from).

use super::comm::CommError;

/// Why a rank's part of a distributed render failed.
#[derive(Debug, thiserror::Error)]
pub enum DistributedError {
    /// Reading or rendering this rank's part failed.
    #[error(transparent)]
    Render(#[from] crate::VolumeError),
    /// A message could not be sent or received.
    #[error(transparent)]
    Comm(#[from] CommError),
    /// A message does not hold what its phase expects.
    #[error("{0}")]
    Malformed(String),
    /// A message from another rank, with what it was (the cause follows in the error chain).
    #[error("{what}")]
    From {
        /// Which message: "strips from rank 2", "the part of rank 3", …
        what: String,
        /// What was wrong with it.
        #[source]
        source: Box<DistributedError>,
    },
}

impl From<formats::FormatError> for DistributedError {
    fn from(e: formats::FormatError) -> Self {
        Self::Render(e.into())
    }
}

impl DistributedError {
    /// This error as the cause of a problem with `what` (a message of another rank).
    pub fn within(self, what: impl Into<String>) -> Self {
        Self::From {
            what: what.into(),
            source: Box::new(self),
        }
    }
}
