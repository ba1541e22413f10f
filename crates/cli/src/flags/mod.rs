//! Flag groups, each declared once and flattened into the subcommands that take it, with the
//! conversion of its values into the library crates' options.
//!
//! | group | flags | used by |
//! |---|---|---|
//! | [`raw`] | `--dims`, `--type`, `--endian` | `volume`, `animate`, `convert`, `info` |
//! | [`picture`] | `--window`, `--exposure`, `--palette`, `--colorbar`, `--title` (issue 24) | `volume`, `animate` |
//! | [`plot3d`] | `--q`, `--function`, `--block`, `--resample`, `--outside`, `--gamma`, `--plot3d-*` | `volume`, `animate`, `convert`, `info` |
//! | [`view`] | `--rotate`, `--view-dir`, `--method`, `--spacing`, `--ray-spacing`, `--oversample`, `--light`, `--phase`, `--g` | `volume`, `animate` |
//! | [`tek`] | `--color-coordinates`, `--runlength`, `--placement` | `volume`, `animate`, `mesh` |
//! | [`taps`] | `--x --y --z`, `--filter`, `--xrange --yrange`, `--method`, `--ncp`, `--nx --ny`, `--input`, `--factor` | `grid`, `contour`, `mesh` |
//! | [`serial`] | `--port`, `--baud`, `--flow`, `--data-bits`, `--parity`, `--stop-bits`, `--pace`, `--timeout` | `send`, `term`, every `.tek` writer |
//! | [`size`] | `--size WxH` | `contour`, `mesh` |
//!
//! [`negative`] turns clap's "unexpected argument '-5'" for a positive-only flag into a message
//! naming the flag (`main` uses it for every verb).

pub mod negative;
pub mod picture;
pub mod plot3d;
pub mod raw;
pub mod serial;
pub mod size;
pub mod taps;
pub mod tek;
pub mod view;
