//! # testkit — helpers shared by the test suites of several tunnelvis crates
//!
//! Dev-only (`[dev-dependencies]` of the crates that use it, never a normal dependency).
//!
//! ## Golden files
//! A golden test renders a small picture and compares it **exactly** with a committed PNG. One
//! environment variable, [`BLESS_VARIABLE`] (`TUNNELVIS_BLESS`), switches every golden test of the
//! workspace from *compare* to *write*: the picture is written to the golden path (parent folders
//! created) and the test passes. Look at every blessed image before committing it.
//!
//! [`check_rgb`] and [`check_luma`] are that rule for 8-bit RGB and grey pictures; both panic with
//! the golden's path and the number of differing pixels when the comparison fails, and name the
//! bless variable when the golden is missing.

use image::{GrayImage, RgbImage};
use std::path::Path;

/// The one variable that re-blesses every golden image of the workspace.
pub const BLESS_VARIABLE: &str = "TUNNELVIS_BLESS";

/// True when [`BLESS_VARIABLE`] is set: golden checks write instead of compare.
pub fn blessing() -> bool {
    std::env::var_os(BLESS_VARIABLE).is_some()
}

/// Compare `actual` with the RGB golden PNG at `path`, pixel for pixel, or write it when
/// [`blessing`]. `name` labels the failure message.
///
/// # Panics
/// When the golden is missing or unreadable, its size differs, or any pixel differs (the message
/// gives the count and the path) — this is a test helper.
pub fn check_rgb(name: &str, path: &Path, actual: &RgbImage) {
    if blessing() {
        write_golden(path, |p| actual.save(p));
        return;
    }
    let golden = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with {BLESS_VARIABLE}=1)", path.display()))
        .to_rgb8();
    assert_eq!(golden.dimensions(), actual.dimensions(), "{name}: size");
    let diff = golden
        .pixels()
        .zip(actual.pixels())
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        diff,
        0,
        "{name}: {diff} pixels differ from {}",
        path.display()
    );
}

/// Compare `actual` with the grey golden PNG at `path`, pixel for pixel, or write it when
/// [`blessing`]. `name` labels the failure message.
///
/// # Panics
/// As [`check_rgb`].
pub fn check_luma(name: &str, path: &Path, actual: &GrayImage) {
    if blessing() {
        write_golden(path, |p| actual.save(p));
        return;
    }
    let golden = image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e} (bless with {BLESS_VARIABLE}=1)", path.display()))
        .to_luma8();
    assert_eq!(golden.dimensions(), actual.dimensions(), "{name}: size");
    let diff = golden
        .as_raw()
        .iter()
        .zip(actual.as_raw())
        .filter(|(a, b)| a != b)
        .count();
    assert_eq!(
        diff,
        0,
        "{name}: {diff} pixels differ from {}",
        path.display()
    );
}

fn write_golden(path: &Path, save: impl FnOnce(&Path) -> image::ImageResult<()>) {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent).unwrap_or_else(|e| panic!("{}: {e}", parent.display()));
    }
    save(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
}
