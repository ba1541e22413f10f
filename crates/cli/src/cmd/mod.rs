//! One module per subcommand; each exports an `Args` struct (clap) and `run`.

pub mod animate;
pub mod contour;
pub mod convert;
pub mod demo;
pub mod grid;
pub mod info;
pub mod mesh;
pub mod refine;
pub mod send;
pub mod term;
pub mod transcript;
pub mod view;
pub mod volume;
