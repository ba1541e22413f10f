//! Helpers shared by the modules of the tek4115 test suite: fixture paths, the one-unit-per-pixel
//! window, a strict emulator run, golden crops, picture masks compared within a distance, the
//! proptest case count, a temporary folder and the gnuplot runner.

use std::path::{Path, PathBuf};

use tek4115::emulator::{Emulator, EmulatorOptions};
use tek4115::{Command, Xy};

/// `fixtures/<sub>` of the workspace.
pub fn fixtures(sub: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(sub)
}

/// The bytes of `fixtures/<rel>`, or a panic naming the file.
pub fn fixture_bytes(rel: &str) -> Vec<u8> {
    let path = fixtures(rel);
    std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// A window of one terminal unit per pixel, so test coordinates are screen pixels.
pub fn pixel_window() -> Command {
    Command::SetWindow {
        lower_left: Xy::new(0, 0),
        upper_right: Xy::new(1279, 1023),
    }
}

/// An emulator in strict mode that has executed `cmds` (a failure names the command).
pub fn run_strict(cmds: &[Command]) -> Emulator {
    let mut emu = Emulator::with_options(EmulatorOptions {
        strict: true,
        ..Default::default()
    });
    for c in cmds {
        emu.execute(c).unwrap_or_else(|e| panic!("{c:?}: {e}"));
    }
    emu
}

/// Crop `w × h` pixels whose lower-left screen pixel is `(left, bottom)` and compare them with
/// the golden `fixtures/emulator/<name>.png` (or write it when blessing, `TUNNELVIS_BLESS=1`).
pub fn check_golden(name: &str, emu: &Emulator, left: u32, bottom: u32, w: u32, h: u32) {
    let screen = emu.screen_rgb();
    let top = 1024 - bottom - h;
    let crop = image::imageops::crop_imm(&screen, left, top, w, h).to_image();
    testkit::check_rgb(
        name,
        &fixtures("emulator").join(format!("{name}.png")),
        &crop,
    );
}

/// The proptest case count: `PROPTEST_CASES` from the environment when set (so CI can raise it
/// for one pass), else `default`.
pub fn cases(default: u32) -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|v| v.trim().parse().ok())
        .unwrap_or(default)
}

/// A fresh folder under the system temporary directory, removed when dropped.
pub struct TempDir(pub PathBuf);

impl TempDir {
    /// `tunnelvis-<tag>-<pid>`, created empty.
    pub fn new(tag: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("tunnelvis-{tag}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        Self(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Run `gnuplot` with `args` in `dir` (Debian `gnuplot-nox`); a failure shows gnuplot's stderr.
pub fn gnuplot(dir: &Path, args: &[&std::ffi::OsStr]) {
    let o = std::process::Command::new("gnuplot")
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run gnuplot (apt-get install gnuplot-nox)");
    assert!(
        o.status.success(),
        "gnuplot {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A mask of lit pixels, `mask[row][column]`.
pub type Mask = Vec<Vec<bool>>;

/// Lit pixels `(column, row)` of `a` with no lit pixel of `b` within Chebyshev distance `r`,
/// among those `keep` accepts.
pub fn unmatched(
    a: &[Vec<bool>],
    b: &[Vec<bool>],
    r: i64,
    keep: impl Fn(usize, usize) -> bool,
) -> Vec<(usize, usize)> {
    let lit = |x: i64, y: i64| {
        y >= 0
            && (y as usize) < b.len()
            && x >= 0
            && (x as usize) < b[y as usize].len()
            && b[y as usize][x as usize]
    };
    let mut out = Vec::new();
    for (y, row) in a.iter().enumerate() {
        for (x, &on) in row.iter().enumerate() {
            if on && keep(x, y) {
                let (xi, yi) = (x as i64, y as i64);
                if !(-r..=r).any(|dy| (-r..=r).any(|dx| lit(xi + dx, yi + dy))) {
                    out.push((x, y));
                }
            }
        }
    }
    out
}
