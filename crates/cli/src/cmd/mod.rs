//! One module per subcommand; each exports an `Args` struct (clap) and `run`.

pub mod convert;
pub mod demo;
pub mod grid;
pub mod info;
pub mod plot3d_input;
pub mod refine;
pub mod transcript;
pub mod view;
pub mod volume;
