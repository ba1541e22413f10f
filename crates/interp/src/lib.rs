//! # interp — scattered pressure taps to fine grids (report Ch. 2.1–2.3). Being built: issue 4.
