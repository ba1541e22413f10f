//! The crate's error type: a part that is not what its movie needs (named, with the byte offset),
//! an output name that is no movie, or an encoder's failure.

use std::path::PathBuf;

/// Errors of the movie encoders and joins.
#[derive(Debug, thiserror::Error)]
pub enum MovieError {
    /// A part that cannot be joined (not a GIF or APNG, cut short, a CRC or header that differs
    /// …); the message names the part and the byte offset.
    #[error("{0}")]
    Part(String),
    /// An output name that names no movie kind.
    #[error("{0}")]
    Kind(String),
    /// A frame too large for its format.
    #[error("{path}: a {width}×{height} frame is too large for a GIF")]
    TooLarge {
        /// The movie.
        path: PathBuf,
        /// Pixels across.
        width: usize,
        /// Pixels down.
        height: usize,
    },
    /// Starting or finishing an encoder failed (the encoder's error follows in the chain).
    #[error("cannot write {path}")]
    Write {
        /// The movie.
        path: PathBuf,
        /// What failed.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    /// The GIF encoder failed.
    #[error(transparent)]
    Gif(#[from] gif::EncodingError),
    /// The PNG encoder failed.
    #[error(transparent)]
    Png(#[from] png::EncodingError),
    /// Writing the movie failed.
    #[error(transparent)]
    Io(#[from] std::io::Error),
}

impl MovieError {
    /// An encoder failure while writing `path`.
    pub fn write(
        path: &std::path::Path,
        source: impl std::error::Error + Send + Sync + 'static,
    ) -> Self {
        Self::Write {
            path: path.to_path_buf(),
            source: Box::new(source),
        }
    }
}
