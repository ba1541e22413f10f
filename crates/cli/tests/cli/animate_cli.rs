//! End-to-end tests of issue 12 from the command line: `volume` with the Ch. 5.2 flags and
//! `animate` (Ch. 5.3): inputs in natural order, frames identical to single renders, slices
//! reassembled byte for byte, peak memory independent of the frame count.

use crate::common::{Scratch, tunnelvis};

/// A 12×10×8 f32 raw frame whose densities depend on `t` (and an obstacle block).
fn frame_bytes(t: usize) -> Vec<u8> {
    let (nx, ny, nz) = (12, 10, 8);
    let mut out = Vec::with_capacity(nx * ny * nz * 4);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let d = if (4..7).contains(&i) && (3..6).contains(&j) && (2..5).contains(&k) {
                    f32::INFINITY
                } else {
                    ((i + 2 * j + 3 * k + 5 * t) % 9) as f32 * 4.0
                };
                out.extend_from_slice(&d.to_le_bytes());
            }
        }
    }
    out
}

const DIMS: &str = "12,10,8";

fn ok(dir: &Scratch, args: &[&str]) -> String {
    let out = tunnelvis(Some(&dir.0), args, None);
    assert!(out.ok, "tunnelvis {args:?} failed: {}", out.stderr);
    out.stderr
}

/// [`ok`] with `args` followed by the flags `more` that several runs share.
fn ok_with(dir: &Scratch, args: &[&str], more: &[&str]) -> String {
    ok(dir, &[args, more].concat())
}

fn read(dir: &Scratch, name: &str) -> Vec<u8> {
    std::fs::read(dir.path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn frames_come_in_natural_order_and_equal_single_volume_renders() {
    let dir = Scratch::new("natural");
    std::fs::create_dir_all(dir.path("in")).unwrap();
    // f2 must come before f10; written in a scrambled order
    let names = ["f10.raw", "f2.raw", "f1.raw", "f3.raw"];
    let times = [3, 1, 0, 2];
    for (n, t) in names.iter().zip(times) {
        std::fs::write(dir.path(&format!("in/{n}")), frame_bytes(t)).unwrap();
    }
    let view = [
        "--dims", DIMS, "--rotate", "30,20", "--light", "1,0.5,-1", "--zoom", "2",
    ];
    for input in ["in", "in/f*.raw"] {
        ok_with(&dir, &["animate", input, "-o", "out/%04d.png"], &view);
        for (place, name) in ["f1.raw", "f2.raw", "f3.raw", "f10.raw"].iter().enumerate() {
            let single = format!("single-{place}.png");
            let input_path = format!("in/{name}");
            ok_with(&dir, &["volume", &input_path, "-o", &single], &view);
            assert_eq!(
                read(&dir, &format!("out/{place:04}.png")),
                read(&dir, &single),
                "{input}: frame {place} is not the single render of {name}"
            );
        }
    }
    // a numbered pattern and a multi-frame raw file give the same frames
    for t in 0..4 {
        std::fs::write(dir.path(&format!("seq{t:03}.raw")), frame_bytes(t)).unwrap();
    }
    let packed: Vec<u8> = (0..4).flat_map(frame_bytes).collect();
    std::fs::write(dir.path("all.raw"), packed).unwrap();
    ok_with(
        &dir,
        &["animate", "seq%03d.raw", "-o", "pattern.gif"],
        &view,
    );
    ok_with(&dir, &["animate", "all.raw", "-o", "packed.gif"], &view);
    ok_with(&dir, &["animate", "in", "-o", "dir.gif"], &view);
    assert_eq!(read(&dir, "pattern.gif"), read(&dir, "packed.gif"));
    assert_eq!(read(&dir, "pattern.gif"), read(&dir, "dir.gif"));
}

/// The synthetic plume's frames (traced on from frame to frame) are the single renders of
/// `volume --synthetic --advance (f + 1)/F` (traced from the release), byte for byte, for the
/// whole movie and for a slice that starts in the middle, with an obstacle and a side light.
#[test]
fn synthetic_frames_equal_single_renders_at_their_times() {
    let dir = Scratch::new("synthetic");
    let frames = 5;
    let common = [
        "--synthetic",
        "cylinder",
        "--size",
        "40",
        "--light",
        "1,0.5,-1",
    ];
    ok_with(
        &dir,
        &["animate", "--frame-count", "5", "-o", "all/%02d.png"],
        &common,
    );
    ok_with(
        &dir,
        &[
            "animate",
            "--frame-count",
            "5",
            "--frames",
            "3..5",
            "-o",
            "part/%02d.png",
        ],
        &common,
    );
    for f in 0..frames {
        let advance = format!("{}", (f + 1) as f64 / frames as f64);
        let single = format!("single-{f}.png");
        ok_with(
            &dir,
            &["volume", "--advance", &advance, "-o", &single],
            &common,
        );
        let want = read(&dir, &single);
        assert_eq!(read(&dir, &format!("all/{f:02}.png")), want, "frame {f}");
        if f >= 3 {
            assert_eq!(
                read(&dir, &format!("part/{f:02}.png")),
                want,
                "slice frame {f}"
            );
        }
    }
    assert_ne!(read(&dir, "all/00.png"), read(&dir, "all/01.png"));
}

#[test]
fn slices_reassemble_to_the_whole_movie_byte_for_byte() {
    let dir = Scratch::new("slices");
    for t in 0..7 {
        std::fs::write(dir.path(&format!("f{t}.raw")), frame_bytes(t)).unwrap();
    }
    for ext in ["gif", "png", "tek"] {
        let whole = format!("whole.{ext}");
        ok(
            &dir,
            &[
                "animate", "f%d.raw", "--dims", DIMS, "--fps", "16", "-o", &whole,
            ],
        );
        let mut parts = Vec::new();
        for range in ["0..3", "3..4", "4.."] {
            let part = format!("part-{}.{ext}", range.replace("..", "-"));
            ok(
                &dir,
                &[
                    "animate", "f%d.raw", "--dims", DIMS, "--frames", range, "-o", &part,
                ],
            );
            parts.push(part);
        }
        let joined = format!("joined.{ext}");
        let mut args = vec!["animate", "--assemble"];
        args.extend(parts.iter().map(|s| s.as_str()));
        args.extend(["-o", &joined]);
        ok(&dir, &args);
        assert_eq!(
            read(&dir, &whole),
            read(&dir, &joined),
            "{ext}: parts do not join to the movie"
        );
    }
    // the .tek movie has one PAGE (ESC FF) before each frame
    let tek = read(&dir, "whole.tek");
    assert_eq!(tek.windows(2).filter(|w| w == &[0x1B, 0x0C]).count(), 7);
}

/// The GIF's frames (compressed on the frames' cores) decode to the grey levels of the same
/// frames written as PNG files, pixel for pixel.
#[test]
fn gif_frames_decode_to_the_frame_pngs() {
    let dir = Scratch::new("gif-decode");
    for t in 0..5 {
        std::fs::write(dir.path(&format!("f{t}.raw")), frame_bytes(t)).unwrap();
    }
    let common = ["--dims", DIMS, "--zoom", "2", "--rotate", "20,10"];
    ok_with(&dir, &["animate", "f%d.raw", "-o", "m.gif"], &common);
    ok_with(
        &dir,
        &["animate", "f%d.raw", "-o", "frames/%02d.png"],
        &common,
    );
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let gif_bytes = read(&dir, "m.gif");
    let mut decoder = options.read_info(gif_bytes.as_slice()).expect("a GIF");
    let mut decoded = 0;
    while let Some(frame) = decoder.read_next_frame().expect("a frame") {
        let png = image::load_from_memory(&read(&dir, &format!("frames/{decoded:02}.png")))
            .expect("a PNG")
            .to_rgb8();
        assert_eq!(
            (u32::from(frame.width), u32::from(frame.height)),
            png.dimensions()
        );
        for (index, pixel) in frame.buffer.iter().zip(png.pixels()) {
            // the palette is the 256 greys in order, so an index is its grey level
            assert_eq!([*index; 3], pixel.0, "frame {decoded}");
        }
        decoded += 1;
    }
    assert_eq!(decoded, 5);
}

#[test]
fn palette_and_annotated_frames_are_the_volume_pictures_in_gif_apng_and_tek() {
    let dir = Scratch::new("annotated-movie");
    for t in 0..3 {
        std::fs::write(dir.path(&format!("f{t}.raw")), frame_bytes(t)).unwrap();
    }
    let looks: [&[&str]; 4] = [
        &["--palette", "viridis"],
        &["--palette", "diverging", "--title", "plume", "--colorbar"],
        &["--axes"],
        &[
            "--axes",
            "--rotate",
            "30,20",
            "--palette",
            "viridis",
            "--colorbar",
        ],
    ];
    for (l, look) in looks.iter().enumerate() {
        let common = [&["--dims", DIMS, "--zoom", "3"][..], look].concat();
        ok_with(
            &dir,
            &["animate", "f%d.raw", "-o", &format!("m{l}.gif")],
            &common,
        );
        ok_with(
            &dir,
            &["animate", "f%d.raw", "-o", &format!("m{l}.png")],
            &common,
        );
        ok_with(
            &dir,
            &["animate", "f%d.raw", "-o", &format!("m{l}.tek")],
            &common,
        );
        let machine = ["--color-coordinates", "machine"];
        ok_with(
            &dir,
            &[
                "animate",
                "f%d.raw",
                "--frames",
                "0..1",
                "-o",
                &format!("t{l}.tek"),
            ],
            &[&common[..], &machine].concat(),
        );
        // each frame is `volume`'s viewport PNG of that file, colour for colour
        let mut options = gif::DecodeOptions::new();
        options.set_color_output(gif::ColorOutput::RGBA);
        let gif_bytes = read(&dir, &format!("m{l}.gif"));
        let mut decoder = options.read_info(gif_bytes.as_slice()).expect("a GIF");
        let apng = image::codecs::png::PngDecoder::new(std::io::Cursor::new(read(
            &dir,
            &format!("m{l}.png"),
        )))
        .unwrap()
        .apng()
        .unwrap();
        let apng: Vec<image::RgbaImage> = image::AnimationDecoder::into_frames(apng)
            .map(|f| f.unwrap().into_buffer())
            .collect();
        assert_eq!(apng.len(), 3);
        for (t, apng_frame) in apng.iter().enumerate() {
            let single = format!("v{l}_{t}.png");
            ok_with(
                &dir,
                &["volume", &format!("f{t}.raw"), "-o", &single],
                &common,
            );
            let want = image::load_from_memory(&read(&dir, &single))
                .unwrap()
                .to_rgb8();
            let frame = decoder.read_next_frame().unwrap().expect("a GIF frame");
            assert_eq!(
                (u32::from(frame.width), u32::from(frame.height)),
                want.dimensions()
            );
            for (got, px) in frame.buffer.chunks(4).zip(want.pixels()) {
                assert_eq!(&got[..3], &px.0[..], "{look:?} GIF frame {t}");
            }
            for (got, px) in apng_frame.pixels().zip(want.pixels()) {
                assert_eq!(&got.0[..3], &px.0[..], "{look:?} APNG frame {t}");
            }
        }
        // the .tek movie's pages are `volume`'s pages: its first page emulates to the screen
        // (`--frames 0..1`: the final screen is that page)
        let screen = format!("s{l}.png");
        ok_with(
            &dir,
            &["volume", "f0.raw", "--screen", "-o", &screen],
            &[&common[..], &machine].concat(),
        );
        let page = tek4115::emulator::render_stream(&read(&dir, &format!("t{l}.tek"))).unwrap();
        let want = image::load_from_memory(&read(&dir, &screen))
            .unwrap()
            .to_rgb8();
        assert!(page == want, "{look:?}: the first .tek page differs");
    }
}

#[test]
fn gif_and_apng_carry_the_frame_rate_and_loop_forever() {
    let dir = Scratch::new("rate");
    for t in 0..5 {
        std::fs::write(dir.path(&format!("f{t}.raw")), frame_bytes(t)).unwrap();
    }
    ok(&dir, &["animate", "f%d.raw", "--dims", DIMS, "-o", "m.gif"]);
    let gif = read(&dir, "m.gif");
    // NETSCAPE2.0 loop extension with count 0 (forever)
    let at = gif
        .windows(11)
        .position(|w| w == b"NETSCAPE2.0")
        .expect("loop extension");
    assert_eq!(&gif[at + 11..at + 16], &[3, 1, 0, 0, 0]);
    // delays at 16 fps: 6.25 cs on average → 6, 7, 6, 6, 6 (round(100·n/16) differences)
    let delays: Vec<u16> = gif
        .windows(4)
        .enumerate()
        .filter(|(_, w)| w[0] == 0x21 && w[1] == 0xF9 && w[2] == 4)
        .map(|(i, _)| u16::from_le_bytes([gif[i + 4], gif[i + 5]]))
        .collect();
    assert_eq!(delays, [6, 7, 6, 6, 6]);
    ok(
        &dir,
        &[
            "animate", "f%d.raw", "--dims", DIMS, "--fps", "10", "-o", "m.png",
        ],
    );
    let png = read(&dir, "m.png");
    let actl = png.windows(4).position(|w| w == b"acTL").expect("acTL");
    assert_eq!(
        &png[actl + 4..actl + 12],
        &[0, 0, 0, 5, 0, 0, 0, 0],
        "5 frames, loop forever"
    );
    let fctl = png.windows(4).position(|w| w == b"fcTL").expect("fcTL");
    assert_eq!(&png[fctl + 24..fctl + 28], &[0, 1, 0, 10], "delay 1/10 s");
}

#[test]
fn chapter_5_flags_on_volume() {
    let dir = Scratch::new("flags");
    let f = dir.write("f.raw", &frame_bytes(0));
    ok(&dir, &["volume", &f, "--dims", DIMS, "-o", "plain.png"]);
    ok(
        &dir,
        &[
            "volume", &f, "--dims", DIMS, "--rotate", "0,0", "--method", "exact", "-o", "zero.png",
        ],
    );
    ok(
        &dir,
        &[
            "volume",
            &f,
            "--dims",
            DIMS,
            "--view-dir",
            "0,0,-1",
            "--method",
            "nearest",
            "-o",
            "dir.png",
        ],
    );
    assert_eq!(read(&dir, "plain.png"), read(&dir, "zero.png"));
    assert_eq!(read(&dir, "plain.png"), read(&dir, "dir.png"));
    let bad = |args: &[&str], needle: &str| {
        let out = tunnelvis(Some(&dir.0), args, None);
        assert!(!out.ok, "{args:?} should fail");
        assert!(out.stderr.contains(needle), "{args:?}: {}", out.stderr);
    };
    bad(
        &[
            "volume",
            &f,
            "--dims",
            DIMS,
            "--rotate",
            "10,0",
            "--view-axis",
            "x",
            "-o",
            "x.png",
        ],
        "cannot be used with",
    );
    bad(
        &[
            "volume", &f, "--dims", DIMS, "--rotate", "10", "-o", "x.png",
        ],
        "YAW,PITCH",
    );
    bad(
        &[
            "volume", &f, "--dims", DIMS, "--light", "0,0,0", "-o", "x.png",
        ],
        "must not be zero",
    );
    bad(
        &[
            "volume", &f, "--dims", DIMS, "--light", "1,0,0", "--g", "1.5", "-o", "x.png",
        ],
        "−1 < g < 1",
    );
    bad(
        &["volume", &f, "--dims", DIMS, "--g", "0.3", "-o", "x.png"],
        "--light",
    );
    bad(
        &[
            "volume",
            &f,
            "--dims",
            DIMS,
            "--spacing",
            "file",
            "-o",
            "x.png",
        ],
        "raw file has no spacing",
    );
    bad(
        &[
            "animate", &f, "--dims", DIMS, "--frames", "3..9", "-o", "x.gif",
        ],
        "has 1 frames",
    );
    bad(
        &["animate", &f, "--dims", DIMS, "-o", "x.avi"],
        "unknown movie type",
    );
    // parts of different movies do not join
    let g = dir.write("g.raw", &frame_bytes(1));
    ok(&dir, &["animate", &f, "--dims", DIMS, "-o", "a.gif"]);
    ok(
        &dir,
        &["animate", &g, "--dims", DIMS, "--zoom", "2", "-o", "b.gif"],
    );
    bad(
        &["animate", "--assemble", "a.gif", "b.gif", "-o", "ab.gif"],
        "differs from the first part",
    );
}

fn peak_mib(stderr: &str) -> f64 {
    let at = stderr
        .find("peak memory ")
        .expect("peak memory in the summary")
        + "peak memory ".len();
    stderr[at..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

/// Peak memory of the 150³ × 20 synthetic movie rendered one frame at a time
/// (`RAYON_NUM_THREADS=1`, so the peaks of concurrent frames cannot coincide by chance): all 20
/// frames must need no more than the first 3, beyond allocator noise. A movie kept in memory would
/// add 17 frames of volume (13.5 MB each).
const MEMORY_SLACK_MIB: f64 = 8.0;

#[test]
fn peak_memory_does_not_grow_with_the_frame_count() {
    let dir = Scratch::new("memory");
    let run = |frames: &str, out: &str| {
        let result = std::process::Command::new(env!("CARGO_BIN_EXE_tunnelvis"))
            .current_dir(&dir.0)
            .env("RAYON_NUM_THREADS", "1")
            .args([
                "animate",
                "--synthetic",
                "sphere",
                "--size",
                "150",
                "--frame-count",
                "20",
                "--frames",
                frames,
                "-o",
                out,
            ])
            .output()
            .expect("run tunnelvis");
        let stderr = String::from_utf8_lossy(&result.stderr).into_owned();
        assert!(result.status.success(), "{stderr}");
        eprintln!("{stderr}");
        peak_mib(&stderr)
    };
    let few = run("0..3", "few.gif");
    let all = run("0..20", "all.gif");
    assert!(
        all <= few + MEMORY_SLACK_MIB,
        "peak {all} MiB for 20 frames vs {few} MiB for 3"
    );
}

/// Issue 24: `--label frame|time` captions each GIF frame in its top-left box and changes no
/// other pixel; the captions differ from frame to frame; outputs without captions refuse it.
#[test]
fn labels_caption_each_frame_in_its_corner_and_nothing_else() {
    let dir = Scratch::new("label");
    for t in 0..3 {
        std::fs::write(dir.path(&format!("f{t}.raw")), frame_bytes(t)).unwrap();
    }
    let common = ["--dims", DIMS, "--zoom", "12"];
    ok_with(&dir, &["animate", "f%d.raw", "-o", "plain.gif"], &common);
    for label in ["frame", "time"] {
        let name = format!("{label}.gif");
        ok_with(
            &dir,
            &["animate", "f%d.raw", "-o", &name, "--label", label],
            &common,
        );
        let frames = |file: &str| {
            let mut options = gif::DecodeOptions::new();
            options.set_color_output(gif::ColorOutput::Indexed);
            let bytes = read(&dir, file);
            let mut decoder = options.read_info(bytes.as_slice()).expect("a GIF");
            let mut out = Vec::new();
            while let Some(f) = decoder.read_next_frame().expect("a frame") {
                out.push((
                    usize::from(f.width),
                    usize::from(f.height),
                    f.buffer.to_vec(),
                ));
            }
            out
        };
        let (plain, labelled) = (frames("plain.gif"), frames(&name));
        assert_eq!(plain.len(), 3);
        assert_eq!(plain.len(), labelled.len());
        let h = movie::caption::caption_height(plain[0].1);
        let box_h = h + 2 * h.div_ceil(3) + 1;
        for ((w, _, a), (_, _, b)) in plain.iter().zip(&labelled) {
            let changed: Vec<usize> = (0..a.len()).filter(|&i| a[i] != b[i]).collect();
            assert!(
                changed.len() > 30,
                "{label}: {} pixels changed",
                changed.len()
            );
            assert!(
                changed.iter().all(|&i| i / w < box_h),
                "{label}: a pixel below the box"
            );
            assert!(
                b.iter().take(*w * box_h).any(|&p| p == 255),
                "{label}: no white ink"
            );
        }
        assert_ne!(
            labelled[0].2, labelled[1].2,
            "{label}: the captions are the same"
        );
    }
    // numbered PNG frames carry the GIF's frames, caption and all
    ok_with(
        &dir,
        &[
            "animate",
            "f%d.raw",
            "-o",
            "pngs/%02d.png",
            "--label",
            "frame",
        ],
        &common,
    );
    ok_with(
        &dir,
        &["animate", "f%d.raw", "-o", "p.gif", "--label", "frame"],
        &common,
    );
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let gif_bytes = read(&dir, "p.gif");
    let mut decoder = options.read_info(gif_bytes.as_slice()).expect("a GIF");
    for t in 0..3 {
        let frame = decoder.read_next_frame().unwrap().expect("a GIF frame");
        let png = image::load_from_memory(&read(&dir, &format!("pngs/{t:02}.png")))
            .unwrap()
            .to_luma8();
        assert_eq!(
            (u32::from(frame.width), u32::from(frame.height)),
            png.dimensions()
        );
        assert!(
            png.as_raw()[..] == frame.buffer[..],
            "numbered PNG {t} is not the GIF's frame"
        );
    }
    // a .tek movie's pages carry the caption as a panel and text: the emulated page differs
    // from the plain page only inside the caption's box at the picture's top-left corner
    let machine = ["--color-coordinates", "machine", "--frames", "1..2"];
    for (name, label) in [("plain.tek", None), ("label.tek", Some("frame"))] {
        let mut args = vec!["animate", "f%d.raw", "-o", name];
        args.extend(label.map(|l| ["--label", l]).into_iter().flatten());
        ok_with(&dir, &args, &[&common[..], &machine].concat());
    }
    let plain = tek4115::emulator::render_stream(&read(&dir, "plain.tek")).unwrap();
    let labelled = tek4115::emulator::render_stream(&read(&dir, "label.tek")).unwrap();
    // the picture's top-left pixel on the screen: the corner of the plain page's lit pixels
    let lit: Vec<(u32, u32)> = plain
        .enumerate_pixels()
        .filter(|(_, _, p)| p.0 != [0, 0, 0])
        .map(|(x, y, _)| (x, y))
        .collect();
    let x0 = lit
        .iter()
        .map(|p| p.0)
        .min()
        .expect("a picture on the page");
    let y0 = lit
        .iter()
        .map(|p| p.1)
        .min()
        .expect("a picture on the page");
    let (pw, ph) = (12 * 12, 10 * 12); // 12×10 display units at zoom 12
    let h = movie::caption::caption_height(ph) as u32;
    let box_h = h + 2 * h.div_ceil(3) + 1;
    let mut ink = 0;
    for (x, y, p) in labelled.enumerate_pixels() {
        if p != plain.get_pixel(x, y) {
            assert!(
                (x0..x0 + pw as u32).contains(&x) && (y0..y0 + box_h).contains(&y),
                "a changed pixel at ({x}, {y}) outside the caption box"
            );
            ink += usize::from(p.0 == [255, 255, 255]);
        }
    }
    assert!(ink > 30, "{ink} ink pixels in the .tek caption");
    let transcript = tunnelvis(Some(&dir.0), &["transcript", "label.tek"], None);
    assert!(
        transcript.ok && transcript.stdout.contains("frame 2/3"),
        "{}",
        transcript.stderr
    );
    let out = tunnelvis(
        Some(&dir.0),
        &[
            "animate", "f%d.raw", "--dims", DIMS, "-o", "s/%d.png", "--screen", "--label", "frame",
        ],
        None,
    );
    assert!(!out.ok && out.stderr.contains("--label"), "{}", out.stderr);
}
