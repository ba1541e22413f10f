//! The integration tests of `tunnelvis-contour`, one test binary (each module one idea):
//!
//! * [`classification`]: display units against an independent bilinear classification;
//! * [`isoline_labels`]: label counts, places, cuts and pixels on synthetic grids;
//! * [`upright`]: every label reads upright on the screen, as the sinks draw it;
//! * [`hostile`]: overflowing ranges and values, grids without area: errors;
//! * [`layout`]: the decorated page keeps equal empty bands above and below the drawing.

mod classification;
mod hostile;
mod isoline_labels;
mod layout;
mod upright;
