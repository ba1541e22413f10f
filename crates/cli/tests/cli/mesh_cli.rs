//! `tunnelvis mesh` end to end: the CSV contract of issue 10 §5 (header, view coordinates
//! before any fit, shortest round-trip floats, one row per maximal visible piece of a grid-line
//! segment, no diagonals), `.tek` to standard output with the stream summaries of both line
//! kinds, transcript snapshots of a small mesh with both line kinds, emulator screen = direct
//! render, and clear errors.

use std::path::Path;

use image::RgbImage;

use crate::common::{Scratch, tunnelvis};

/// A small grid CSV (4 × 3 nodes, a bump) with one missing node.
const SMALL_GRID: &str = "x,y,z\n0,0,0\n1,0,0.5\n2,0,0.2\n3,0,0\n\
0,1,0.3\n1,1,1.5\n2,1,1\n3,1,NaN\n0,2,0\n1,2,0.4\n2,2,0.6\n3,2,0\n";

/// Largest channel difference after a colour goes through RGB percent (0–100) and back.
const PERCENT_QUANTISATION: u8 = 2;

fn load(path: &Path) -> RgbImage {
    image::open(path).expect("PNG").to_rgb8()
}

#[test]
fn csv_of_a_flat_plane_has_every_grid_segment_in_view_coordinates() {
    let dir = Scratch::new("flat");
    // a tilted plane, 3 × 2 nodes: every segment visible from above
    let input = dir.write(
        "plane.csv",
        b"x,y,z\n0,0,0\n0.5,0,0.1\n1,0,0.2\n0,1,0.3\n0.5,1,0.4\n1,1,0.5\n",
    );
    let out = dir.path("m.csv");
    let o = tunnelvis(
        None,
        &[
            "mesh",
            &input,
            "-o",
            out.to_str().unwrap(),
            "--azimuth",
            "-40",
            "--elevation",
            "35",
            "--exaggerate",
            "2",
        ],
        None,
    );
    assert!(o.ok, "{}", o.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("u0,v0,u1,v1"));
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|f| f.parse().expect("float")).collect())
        .collect();
    // 2 + 2 x-direction segments, 3 y-direction segments; no diagonal
    assert_eq!(rows.len(), 7);
    let (t, p) = ((-40f64).to_radians(), 35f64.to_radians());
    let uv = |x: f64, y: f64, z: f64| {
        let z = 2.0 * z;
        let u = -t.sin() * x + t.cos() * y;
        let v = -p.sin() * t.cos() * x - p.sin() * t.sin() * y + p.cos() * z;
        (u, v)
    };
    let nodes = [
        (0.0, 0.0, 0.0),
        (0.5, 0.0, 0.1),
        (1.0, 0.0, 0.2),
        (0.0, 1.0, 0.3),
        (0.5, 1.0, 0.4),
        (1.0, 1.0, 0.5),
    ];
    let expected = [(0, 1), (1, 2), (3, 4), (4, 5), (0, 3), (1, 4), (2, 5)];
    for (row, &(a, b)) in rows.iter().zip(expected.iter()) {
        let (na, nb) = (nodes[a], nodes[b]);
        let (u0, v0) = uv(na.0, na.1, na.2);
        let (u1, v1) = uv(nb.0, nb.1, nb.2);
        for (got, want) in row.iter().zip([u0, v0, u1, v1]) {
            assert!(
                (got - want).abs() < 1e-12,
                "{row:?} vs {:?}",
                (u0, v0, u1, v1)
            );
        }
    }
    // shortest round-trip: every field prints back to itself
    for l in text.lines().skip(1) {
        for f in l.split(',') {
            let v: f64 = f.parse().unwrap();
            assert_eq!(format!("{v}"), f);
        }
    }
}

#[test]
fn csv_rows_are_visible_pieces_and_a_hidden_line_is_cut() {
    let dir = Scratch::new("cut");
    // a wall in front of a low back row, seen from low elevation along x
    let input = dir.write(
        "wall.csv",
        b"x,y,z\n0,0,0\n0,1,0\n0,2,0\n1,0,0\n1,1,0\n1,2,0\n2,0,0\n2,1,5\n2,2,0\n",
    );
    let out = dir.path("m.csv");
    let o = tunnelvis(
        None,
        &[
            "mesh",
            &input,
            "-o",
            out.to_str().unwrap(),
            "--azimuth",
            "0",
            "--elevation",
            "5",
        ],
        None,
    );
    assert!(o.ok, "{}", o.stderr);
    let text = std::fs::read_to_string(&out).unwrap();
    let n = text.lines().count() - 1;
    // 12 grid segments; the spike at (2, 1) hides parts of the lines behind it
    assert!(n >= 1 && n != 12, "{text}");
}

#[test]
fn tek_to_standard_output_with_both_summaries() {
    let dir = Scratch::new("stdout");
    let input = dir.write("g.csv", SMALL_GRID.as_bytes());
    let o = tunnelvis(None, &["mesh", &input, "-o", "-"], None);
    assert!(o.ok, "{}", o.stderr);
    assert!(o.stdout.starts_with('\u{1b}'), "a .tek stream on stdout");
    assert!(o.stderr.contains("stream: "), "{}", o.stderr);
    assert!(
        o.stderr.contains("hardware lines: stream: "),
        "{}",
        o.stderr
    );
    assert!(
        o.stderr.contains("software lines: stream: "),
        "{}",
        o.stderr
    );
    assert!(o.stderr.contains("at 9600 baud") && o.stderr.contains("at 38400 baud"));
}

fn transcript(tek: &Path) -> String {
    let o = tunnelvis(
        None,
        &["transcript", "--max-values", "6", tek.to_str().unwrap()],
        None,
    );
    assert!(o.ok, "{}", o.stderr);
    o.stdout
}

#[test]
fn transcripts_of_a_small_mesh_with_both_line_kinds() {
    let dir = Scratch::new("snap");
    let input = dir.write("g.csv", SMALL_GRID.as_bytes());
    for lines in ["hardware", "software"] {
        let tek = dir.path(&format!("{lines}.tek"));
        let o = tunnelvis(
            None,
            &[
                "mesh",
                &input,
                "-o",
                tek.to_str().unwrap(),
                "--lines",
                lines,
                "--size",
                "160x128",
            ],
            None,
        );
        assert!(o.ok, "{}", o.stderr);
        insta::assert_snapshot!(format!("mesh_small_{lines}"), transcript(&tek));
    }
}

/// Lit (non-background) pixels of an image.
fn lit(img: &RgbImage) -> Vec<(i64, i64)> {
    img.enumerate_pixels()
        .filter(|(_, _, p)| p.0 != [0, 0, 0])
        .map(|(x, y, _)| (i64::from(x), i64::from(y)))
        .collect()
}

#[test]
fn emulator_screen_equals_the_direct_render() {
    let dir = Scratch::new("emu");
    let input = dir.write("g.csv", SMALL_GRID.as_bytes());
    // without and with the axes box (edges, tick marks, labels)
    for (lines, axes) in [
        ("hardware", false),
        ("software", false),
        ("hardware", true),
        ("software", true),
    ] {
        let (tek, png, emu) = (dir.path("m.tek"), dir.path("m.png"), dir.path("emu.png"));
        for out in [&tek, &png] {
            let mut args = vec![
                "mesh",
                &input,
                "-o",
                out.to_str().unwrap(),
                "--lines",
                lines,
                "--factor",
                "3",
                "--elevation",
                "-20",
            ];
            if axes {
                args.push("--axes");
            }
            let o = tunnelvis(None, &args, None);
            assert!(o.ok, "{}", o.stderr);
        }
        let o = tunnelvis(
            None,
            &["view", tek.to_str().unwrap(), "-o", emu.to_str().unwrap()],
            None,
        );
        assert!(o.ok, "{}", o.stderr);
        let (direct, emulated) = (load(&png), load(&emu));
        assert_eq!(direct.dimensions(), emulated.dimensions());
        if lines == "software" {
            // the same pixels, sent one by one: the same lit pixels, colours equal up to the
            // RGB-percent colour map's quantisation (255/100 per level, half a level each way)
            assert_eq!(
                lit(&direct),
                lit(&emulated),
                "software lines: other pixels lit"
            );
            for (p, q) in direct.pixels().zip(emulated.pixels()) {
                for k in 0..3 {
                    assert!(
                        p.0[k].abs_diff(q.0[k]) <= PERCENT_QUANTISATION,
                        "{p:?} vs {q:?}"
                    );
                }
            }
        } else {
            // end points snapped to terminal addresses: the same pixels
            assert!(
                direct == emulated,
                "hardware lines: emulator differs from the direct render"
            );
            // (and in any case every lit pixel within one pixel of the other's)
            let (a, b) = (lit(&direct), lit(&emulated));
            assert!(a.len() > 500);
            let near = |set: &[(i64, i64)], img: &RgbImage| {
                set.iter().all(|&(x, y)| {
                    (-1..=1).any(|dx| {
                        (-1..=1).any(|dy| {
                            let (u, v) = (x + dx, y + dy);
                            u >= 0
                                && v >= 0
                                && u < i64::from(img.width())
                                && v < i64::from(img.height())
                                && img.get_pixel(u as u32, v as u32).0 != [0, 0, 0]
                        })
                    })
                })
            };
            assert!(
                near(&a, &emulated) && near(&b, &direct),
                "hardware lines differ by more than a pixel"
            );
        }
    }
}

#[test]
fn bad_input_and_outputs_are_named() {
    let dir = Scratch::new("bad");
    let o = tunnelvis(None, &["mesh", "no-such-grid.csv", "-o", "m.csv"], None);
    assert!(!o.ok);
    assert!(o.stderr.contains("no-such-grid.csv"), "{}", o.stderr);
    let input = dir.write("g.csv", SMALL_GRID.as_bytes());
    let o = tunnelvis(None, &["mesh", &input, "-o", "m.jpeg"], None);
    assert!(
        !o.ok && o.stderr.contains("unknown output type"),
        "{}",
        o.stderr
    );
    let bad = dir.write("bad.csv", b"x,y,z\n0,0,1\n1,0,oops\n");
    let o = tunnelvis(
        None,
        &["mesh", &bad, "-o", dir.path("m.csv").to_str().unwrap()],
        None,
    );
    assert!(!o.ok && o.stderr.contains("bad.csv"), "{}", o.stderr);
    let o = tunnelvis(
        None,
        &[
            "mesh",
            &input,
            "-o",
            dir.path("m.tek").to_str().unwrap(),
            "--size",
            "0x10",
        ],
        None,
    );
    assert!(!o.ok && o.stderr.contains("--size"), "{}", o.stderr);
    let o = tunnelvis(
        None,
        &[
            "mesh",
            &input,
            "-o",
            dir.path("m.tek").to_str().unwrap(),
            "--exaggerate",
            "0",
        ],
        None,
    );
    assert!(!o.ok && o.stderr.contains("exaggeration"), "{}", o.stderr);
    let o = tunnelvis(
        None,
        &[
            "mesh",
            &input,
            "-o",
            dir.path("m.csv").to_str().unwrap(),
            "--axes",
        ],
        None,
    );
    assert!(!o.ok && o.stderr.contains("--axes"), "{}", o.stderr);
    assert!(!dir.path("m.csv").exists());
}

#[test]
fn onera_taps_over_the_planform_as_svg_and_png_coloured_by_height() {
    let dir = Scratch::new("onera");
    let taps =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/data/onera_m6_test2308_cp.csv");
    let taps = taps.to_str().unwrap();
    let view = [
        "--z",
        "cp",
        "--filter",
        "surface=upper",
        "--nx",
        "11",
        "--ny",
        "8",
        "--negate",
        "--planform",
        "--exaggerate",
        "0.3",
        "--color-by",
        "z",
        "--elevation",
        "-30",
    ];
    let svg = dir.path("m.svg");
    let mut args = vec!["mesh", taps, "-o", svg.to_str().unwrap()];
    args.extend(view);
    let o = tunnelvis(None, &args, None);
    assert!(o.ok, "{}", o.stderr);
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(
        text.starts_with("<?xml") && text.contains("<polyline"),
        "vectors in the SVG"
    );
    // several colours of the palette
    let colours: std::collections::BTreeSet<&str> = text
        .split("stroke=\"")
        .skip(1)
        .filter_map(|s| s.split('"').next())
        .collect();
    assert!(colours.len() > 5, "{colours:?}");
    // factor 4 on taps: 11 × 8 → 41 × 29 nodes
    assert!(o.stderr.contains("41×29 grid"), "{}", o.stderr);
    let png = dir.path("m.png");
    let mut args = vec![
        "mesh",
        taps,
        "-o",
        png.to_str().unwrap(),
        "--lines",
        "software",
    ];
    args.extend(view);
    let o = tunnelvis(None, &args, None);
    assert!(o.ok, "{}", o.stderr);
    assert!(lit(&load(&png)).len() > 2000);
    // --planform needs taps, not a grid
    let grid = dir.write("g.csv", SMALL_GRID.as_bytes());
    let o = tunnelvis(
        None,
        &["mesh", &grid, "--planform", "-o", png.to_str().unwrap()],
        None,
    );
    assert!(!o.ok && o.stderr.contains("--planform"), "{}", o.stderr);
}
