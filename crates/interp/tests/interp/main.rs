//! The integration tests of `interp`, one binary (modules by subject).

mod akima;
mod properties;
mod rbf;
mod shape_and_accuracy;
