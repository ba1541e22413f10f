//! Job values: the flags of a subcommand, checked and turned into library options, that the
//! commands run — in one process or, behind the `mpi` feature, over the ranks of a job. A job
//! module imports the library crates and [`crate::output`], never a subcommand or a driver, so
//! `cmd` and `mpi` both use it and never each other's code.

pub mod method;
pub mod movie;
pub mod picture;
pub mod volume;
