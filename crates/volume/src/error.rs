//! The crate's error type: a file's error as the formats crate states it (the file, the
//! position and what was expected), or what is wrong with the rendering parameters or the
//! picture's size.

/// Errors of the renderer.
#[derive(Debug, thiserror::Error)]
pub enum VolumeError {
    /// Reading or adapting the volume failed (the file, its position and what was expected).
    #[error(transparent)]
    Format(#[from] formats::FormatError),
    /// The viewport PNG would be larger than [`crate::display::MAX_VIEWPORT_EDGE`] each way.
    #[error(
        "a {width}×{height} view at zoom {zoom} makes a PNG larger than {max}×{max} pixels (use a smaller --zoom or --pack)"
    )]
    ViewportTooLarge {
        /// Display units across.
        width: usize,
        /// Display units down.
        height: usize,
        /// Pixels per display unit.
        zoom: usize,
        /// The largest edge.
        max: usize,
    },
    /// PNG encoding or writing failed.
    #[error("PNG encoding failed: {0}")]
    Png(#[source] image::ImageError),
    /// Invalid rendering parameters.
    #[error(transparent)]
    Reading(#[from] crate::model::InvalidReading),
    /// The rendered view does not fit the screen at this zoom.
    #[error("a {width}×{height} view at zoom {zoom} needs {}×{} pixels; the screen is {screen_w}×{screen_h} (use a smaller --zoom or --pack)", width.saturating_mul(*zoom), height.saturating_mul(*zoom))]
    TooLarge {
        /// Display units across.
        width: usize,
        /// Display units down.
        height: usize,
        /// Pixels per display unit.
        zoom: usize,
        /// Screen width.
        screen_w: usize,
        /// Screen height.
        screen_h: usize,
    },
    /// A rotated view, light or phase function that cannot be used (Ch. 5.2).
    #[error("invalid view: {0}")]
    InvalidView(String),
    /// A picture option (issue 24: window, exposure, colour, annotations) that cannot be used.
    #[error("{0}")]
    Picture(String),
    /// A rotated / lit view's renderer refused the view (the cause says why).
    #[error("rotated view")]
    RotatedView(#[source] Box<VolumeError>),
    /// `--exposure auto` could not choose a density scale (the cause says why).
    #[error("--exposure auto")]
    Exposure(#[source] Box<VolumeError>),
}

impl VolumeError {
    /// `error` as the cause of a rotated view's failure ([`VolumeError::RotatedView`]).
    pub fn rotated_view(error: VolumeError) -> Self {
        Self::RotatedView(Box::new(error))
    }
}
