//! The integration tests of `tunnelvis-mesh`, one test binary (each module one idea):
//!
//! * [`oracle`]: hidden lines against an independent ray-casting oracle;
//! * [`methods`]: every occluder search gives the same pieces, bit for bit;
//! * [`axes`]: the axes box, its ticks and labels;
//! * [`surfaces`]: the test surfaces and views they share.

mod axes;
mod methods;
mod oracle;
mod surfaces;
