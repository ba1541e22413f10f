//! One module per subcommand; each exports an `Args` struct (clap) and `run`.

pub mod animate;
pub mod demo;
pub mod grid;
pub mod refine;
pub mod transcript;
pub mod view;
pub mod volume;
pub mod volume_view;
