//! Per-frame time of a rotated view by shear-warp with the volume already in memory — the
//! figure VTK's warm `Render()` gives for a loaded volume — for `tools/vtk_compare.py`
//! (issue 28), which prints it beside VTK's frames of the same run.
//!
//! ```text
//! cargo build --release -p tunnelvis-volume --example warm_frames
//! target/release/examples/warm_frames FILE.raw N [FRAMES [YAW PITCH]]
//! ```
//!
//! `FILE.raw` is an N³ float32 little-endian volume (+∞ = obstacle). The file is read once;
//! then FRAMES (default 5) renders at (YAW, PITCH) (default 35°, 25°) by
//! `volume::shear_warp::render_shear_warp`, the kernel `tunnelvis volume --method shear-warp`
//! runs on a volume in memory. One JSON line goes to standard output:
//! `{"read": s, "frames": [s, …], "samples": n}`.

use std::path::PathBuf;
use std::time::Instant;

use formats::raw::{RawFormat, SampleType, read_volume};
use formats::samples::Endian;
use volume::Dims;
use volume::rotated::{Method, RotatedOptions};
use volume::shear_warp::render_shear_warp;
use volume::view::{Rotation, ViewSetup};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = "usage: warm_frames FILE.raw N [FRAMES [YAW PITCH]]";
    let (Some(path), Some(n)) = (args.first(), args.get(1)) else {
        return Err(usage.into());
    };
    let n: usize = n.parse().map_err(|_| usage)?;
    let number = |i: usize, default: f64| -> Result<f64, String> {
        args.get(i).map_or(Ok(default), |s| {
            s.parse().map_err(|_| format!("{usage}: {s:?}"))
        })
    };
    let frames = number(2, 5.0)? as usize;
    let (yaw, pitch) = (number(3, 35.0)?, number(4, 25.0)?);

    let started = Instant::now();
    let format = RawFormat {
        sample: SampleType::F32,
        endian: Endian::Little,
        obstacle_sentinel: None,
        clamp_negative: false,
    };
    let volume = read_volume(&PathBuf::from(path), Dims::new(n, n, n)?, format)?;
    let read = started.elapsed().as_secs_f64();

    let options = RotatedOptions {
        view: ViewSetup {
            rotation: Rotation {
                yaw,
                pitch,
                roll: 0.0,
            },
            ..Default::default()
        },
        method: Method::ShearWarp,
        ..Default::default()
    };
    let mut times = Vec::with_capacity(frames);
    let mut samples = 0;
    for _ in 0..frames {
        let t = Instant::now();
        let (_, stats) = render_shear_warp(&volume, &options)?;
        times.push(t.elapsed().as_secs_f64());
        samples = stats.samples;
    }
    let list: Vec<String> = times.iter().map(|t| format!("{t:.4}")).collect();
    println!(
        "{{\"read\": {read:.4}, \"frames\": [{}], \"samples\": {samples}}}",
        list.join(", ")
    );
    Ok(())
}
