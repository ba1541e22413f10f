//! Job values: the flags of a subcommand, checked and turned into library options, that the
//! commands run — in one process or, behind the `mpi` feature, over the ranks of a job. A job
//! module imports the library crates and [`crate::output`], never a subcommand or a driver, so
//! `cmd` and `mpi` both use it and never each other's code. The picture itself is composed by
//! the library (`volume::job::PictureJob`); a job adds where the volume comes from, the
//! progress bar, the files and the `.tek` encoding.

pub mod movie;
pub mod volume;
