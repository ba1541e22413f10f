//! `tunnelvis view IN.tek -o OUT.png`: the 4115B emulator ([`tek4115::emulator`]) — decode a
//! 4100-series stream, execute it on a 1280×1024, 8-plane screen and save what the terminal would
//! show. `-` reads standard input. A summary goes to stderr: bytes, transmission time at 9600 and
//! 38400 baud (`bytes × 10 / baud`), commands by kind, unknown and unmodelled commands, decode
//! errors with byte offsets.
//!
//! The stream is decoded as the terminal reads it (the lenient grammar: 8-bit bytes masked, xy
//! bytes read by their tags, ANSI/VT sequences ignored), and whatever needed that is reported as
//! a warning with its byte offset; decode errors and commands the emulator does not model are
//! counted and reported. With `--strict` the stream is decoded strictly and the first problem is
//! an error naming the file and byte offset.
//!
//! Alpha-mode text: a stream that uses no 4100-series command is a 4010/4014 program, and its
//! text is drawn at the graphics position, as on a 4115B set up for such programs; any other
//! stream sends it to the dialog area, drawn over the graphics while visible. `--dialog` and
//! `--no-dialog` force either.

use std::io::{self, Read};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use image::RgbImage;
use image::imageops::FilterType;
use tek4115::emulator::{DialogStart, Emulator, EmulatorOptions};

use crate::output::group::FileGroup;
use crate::output::{check_output, encode_png};

/// Arguments of `tunnelvis view`.
#[derive(clap::Args, Debug)]
pub struct ViewArgs {
    /// The .tek stream to show; `-` reads standard input.
    pub input: PathBuf,
    /// Where to save the final screen (PNG).
    #[arg(short, long, value_name = "OUT.png")]
    pub output: PathBuf,
    /// Also save every page as DIR/page-0001.png, … : each drawn screen erased by PAGE (or a
    /// full view clear), then the final screen.
    #[arg(long, value_name = "DIR")]
    pub pages: Option<PathBuf>,
    /// Scale the saved images by F, 0.01..=4 (e.g. 0.5 for 640×512, 4 for 5120×4096; integer
    /// factors enlarge pixel-exact).
    #[arg(long, value_name = "F", default_value_t = 1.0)]
    pub scale: f64,
    /// Decode strictly (no 8-bit bytes, xy bytes in order, no ANSI sequences) and fail on the
    /// first decode error or unknown/unmodelled command instead of reading it as the terminal
    /// does and counting it.
    #[arg(long)]
    pub strict: bool,
    /// Start with the dialog area disabled (as after ENABLE DIALOG AREA 0), so alpha-mode text is
    /// drawn on the graphics at the current position even in a stream of 4100-series commands.
    /// Without this flag or --dialog that happens only for 4010/4014 programs (streams that use
    /// no 4100-series command, e.g. gnuplot's `tek40xx` and `vttek`).
    #[arg(long, conflicts_with = "dialog")]
    pub no_dialog: bool,
    /// Start with the dialog area enabled, so alpha-mode text goes to the dialog area (drawn over
    /// the graphics while visible) even in a 4010/4014 program.
    #[arg(long)]
    pub dialog: bool,
    /// Do not print the summary.
    #[arg(long, short)]
    pub quiet: bool,
}

/// Smallest and largest accepted `--scale`: a 13 × 10 or a 5120 × 4096 image. The upper bound
/// keeps one scaled page at 63 MB and its resampling at about a second; 12.8 (16384 × 13107,
/// 644 MB per image) took minutes.
const SCALE_RANGE: std::ops::RangeInclusive<f64> = 0.01..=4.0;

/// Run `tunnelvis view`.
pub fn run(args: ViewArgs) -> anyhow::Result<()> {
    if !SCALE_RANGE.contains(&args.scale) {
        bail!(
            "--scale {} is outside {}..={}",
            args.scale,
            SCALE_RANGE.start(),
            SCALE_RANGE.end()
        );
    }
    if crate::output::extension(&args.output) != "png" {
        bail!(
            "{}: the emulator writes PNG screens; give a file name ending in .png",
            args.output.display()
        );
    }
    check_output(&args.output, &["png"], None)?;
    crate::output::inputs::check_not_inputs(&[&args.output], &[&args.input])?;
    if let Some(dir) = &args.pages {
        let name = args
            .input
            .file_name()
            .map(|n| n.to_string_lossy().into_owned());
        let in_pages = name.is_some_and(|n| n.starts_with("page-") && n.ends_with(".png"))
            && args.input.parent().is_some_and(|p| {
                let p = if p.as_os_str().is_empty() {
                    std::path::Path::new(".")
                } else {
                    p
                };
                crate::output::inputs::same_file(p, dir)
            });
        if in_pages {
            bail!(
                "{}: --pages {} would overwrite the input",
                args.input.display(),
                dir.display()
            );
        }
        FileGroup::check_page_folder(dir)?;
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create page folder {}", dir.display()))?;
    }
    // The screen and the pages are one output: each page is encoded to its temporary as it
    // completes (memory holds one page), and all are renamed into place at the end, so a
    // failed or killed run replaces none of them.
    let mut files = FileGroup::new();
    let (name, bytes) = read_input(&args.input)?;
    let options = EmulatorOptions {
        strict: args.strict,
        keep_pages: args.pages.is_some(),
        dialog_area_disabled: args.no_dialog,
    };
    let grammar = Emulator::with_options(options).grammar();
    let start = if args.no_dialog {
        DialogStart::Disabled
    } else if args.dialog {
        DialogStart::Enabled
    } else {
        DialogStart::for_stream(&bytes, grammar)
    };
    let mut emu = Emulator::with_dialog_start(options, start);
    let started = Instant::now();
    // Pages are written as they complete, so memory holds one page whatever the stream's
    // length (keeping them all took 1.3 MB per page).
    let mut pages_written = 0;
    let mut write_pages = |emu: &mut Emulator| -> anyhow::Result<()> {
        if let Some(dir) = &args.pages {
            for page in emu.take_pages() {
                pages_written += 1;
                save(
                    &page.to_rgb(),
                    args.scale,
                    &page_path(dir, pages_written),
                    &mut files,
                )?;
            }
        }
        Ok(())
    };
    emu.add_bytes(bytes.len());
    for item in tek4115::decoder::iter_with(&bytes, grammar) {
        emu.execute_decoded(item)
            .with_context(|| format!("{name}: emulation stopped (--strict)"))?;
        write_pages(&mut emu)?;
    }
    emu.set_offset(None);
    let elapsed = started.elapsed();

    save(&emu.screen_rgb(), args.scale, &args.output, &mut files)?;
    let mut pages = None;
    if let Some(dir) = &args.pages {
        let mut n = pages_written;
        if emu.screen_is_drawn() || n == 0 {
            n += 1;
            save(
                &emu.screen_rgb(),
                args.scale,
                &page_path(dir, n),
                &mut files,
            )?;
        }
        pages = Some((n, dir));
    }
    files.commit()?;
    if let Some((n, dir)) = pages
        && !args.quiet
    {
        eprintln!("{n} page(s) written to {}", dir.display());
    }
    if !args.quiet {
        let s = emu.summary();
        eprintln!("{name}: {s}");
        eprintln!(
            "emulated in {:.3} s ({:.1} Mbyte/s)",
            elapsed.as_secs_f64(),
            bytes.len() as f64 / elapsed.as_secs_f64().max(1e-9) / 1e6
        );
        eprintln!("screen saved to {}", args.output.display());
    }
    Ok(())
}

fn page_path(dir: &Path, n: usize) -> PathBuf {
    dir.join(format!("page-{n:04}.png"))
}

fn read_input(path: &Path) -> anyhow::Result<(String, Vec<u8>)> {
    if path.as_os_str() == "-" {
        let mut b = Vec::new();
        io::stdin()
            .lock()
            .read_to_end(&mut b)
            .context("cannot read standard input")?;
        Ok(("<stdin>".to_string(), b))
    } else {
        let name = path.display().to_string();
        let b = crate::output::inputs::read_file(path)?;
        Ok((name, b))
    }
}

/// Scale (nearest neighbour for whole enlargements, so pixels stay crisp; a triangle filter
/// otherwise, so one-pixel lines survive reduction) and write a PNG as a member of `files`
/// (renamed into place with the others).
fn save(img: &RgbImage, scale: f64, path: &Path, files: &mut FileGroup) -> anyhow::Result<()> {
    let scaled;
    let out = if scale == 1.0 {
        img
    } else {
        let w = ((f64::from(img.width()) * scale).round() as u32).max(1);
        let h = ((f64::from(img.height()) * scale).round() as u32).max(1);
        let filter = if scale >= 1.0 && scale.fract() == 0.0 {
            FilterType::Nearest
        } else {
            FilterType::Triangle
        };
        scaled = image::imageops::resize(img, w, h, filter);
        &scaled
    };
    let file = files.add(path)?;
    encode_png(out, file).with_context(|| format!("cannot write {}", path.display()))?;
    file.finish_writing()
}
