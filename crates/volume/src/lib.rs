//! # volume — particle densities and solid obstacles (report Ch. 3–5). Being built: issue 5.
