//! `tunnelvis contour` end to end (issue 9 acceptance): the map-only pixel contract on an
//! analytic grid, the emulator's screen of the `.tek` against the direct render (indices exact,
//! RGB within the RGB-percent rounding), the transcript of a small map (insta), the SVG parsed as
//! XML, `-o -`, and the bad-input errors.

use std::path::Path;

use scene::palette::{DIVERGING, GREY};

use crate::common::{Scratch, tunnelvis};

/// RGB 0–100 colour maps carry 101 levels per component: a 0..255 component read back from the
/// terminal's map may differ by one level of 255 (`tek4115::color_mode`).
const RGB_PERCENT_LEVEL_TOLERANCE: u8 = 1;

/// Values this close to a level boundary may classify either way after floating-point
/// rounding of the pixel centre and the bilinear form; the contract is checked away from them.
const BOUNDARY_GUARD: f64 = 1e-9;

fn onera() -> String {
    format!(
        "{}/../../fixtures/data/onera_m6_test2308_cp.csv",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn rgb(path: &Path) -> image::RgbImage {
    image::open(path).expect("png").to_rgb8()
}

/// A grid CSV of `f` on `nx × ny` nodes over `[0, 2] × [-1, 1]`, rows shuffled (y fastest).
fn analytic_grid(nx: usize, ny: usize, f: impl Fn(f64, f64) -> f64) -> String {
    let mut s = String::from("x,y,pressure\n");
    for i in 0..nx {
        for j in 0..ny {
            let x = 2.0 * i as f64 / (nx - 1) as f64;
            let y = -1.0 + 2.0 * j as f64 / (ny - 1) as f64;
            s.push_str(&format!("{x},{y},{}\n", f(x, y)));
        }
    }
    s
}

#[test]
fn map_only_pixels_follow_the_centre_contract() {
    let dir = Scratch::new("map-only");
    // a bilinear field: the fine grid reproduces it exactly, so the expected value at a pixel
    // centre is the formula itself (an independent computation)
    let f = |x: f64, y: f64| 0.7 * x - 1.3 * y + 0.4 * x * y;
    let g = dir.write("g.csv", analytic_grid(5, 4, f).as_bytes());
    let out = dir.path("m.png");
    let (w, h, k) = (61u32, 37u32, 7usize);
    let r = tunnelvis(
        None,
        &[
            "contour",
            &g,
            "--map-only",
            "--size",
            "61x37",
            "--levels",
            "7",
            "--palette",
            "grey",
            "-o",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert!(r.ok, "{}", r.stderr);
    let img = rgb(&out);
    assert_eq!(img.dimensions(), (w, h));
    let (xmin, xmax, ymin, ymax) = (0.0, 2.0, -1.0, 1.0);
    let centre = |c: u32, r: u32| {
        (
            xmin + (f64::from(c) + 0.5) / f64::from(w) * (xmax - xmin),
            ymax - (f64::from(r) + 0.5) / f64::from(h) * (ymax - ymin),
        )
    };
    // the levels span the range of the values drawn
    let vals: Vec<f64> = (0..h)
        .flat_map(|r| (0..w).map(move |c| (c, r)))
        .map(|(c, r)| {
            let (x, y) = centre(c, r);
            f(x, y)
        })
        .collect();
    let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let colours = GREY.sample(k);
    let mut checked = 0;
    for r in 0..h {
        for c in 0..w {
            let z = vals[(r * w + c) as usize];
            let t = (z - lo) / (hi - lo) * k as f64;
            if (t - t.round()).abs() < BOUNDARY_GUARD * k as f64 {
                continue;
            }
            let l = (t.floor() as usize).min(k - 1);
            let want = colours[l];
            assert_eq!(
                img.get_pixel(c, r).0,
                [want.r, want.g, want.b],
                "pixel ({c}, {r}) z = {z}"
            );
            checked += 1;
        }
    }
    assert!(checked > (w * h) as usize * 9 / 10);
}

#[test]
fn no_data_outside_the_data_and_distinct_colour() {
    let dir = Scratch::new("no-data");
    // a NaN node: the cells around it have no value
    let mut text = analytic_grid(5, 5, |x, y| x + y);
    text = text.replacen("1,0,1\n", "1,0,NaN\n", 1);
    let g = dir.write("g.csv", text.as_bytes());
    let out = dir.path("m.png");
    let r = tunnelvis(
        None,
        &[
            "contour",
            &g,
            "--map-only",
            "--size",
            "40x40",
            "-o",
            out.to_str().unwrap(),
        ],
        None,
    );
    assert!(r.ok, "{}", r.stderr);
    let img = rgb(&out);
    // pixel at the NaN node (x = 1, y = 0): centre of the image
    let nd = img.get_pixel(20, 20).0;
    let levels = DIVERGING.sample(16);
    assert!(levels.iter().all(|c| [c.r, c.g, c.b] != nd), "{nd:?}");
    assert_ne!(img.get_pixel(2, 2).0, nd);
}

#[test]
fn emulator_screen_equals_the_direct_render() {
    emulator_screen_equals_the_direct_render_with("emulator", &[]);
}

/// The same with value labels on the iso-lines (rotated stroke text, cut lines).
#[test]
fn labelled_isolines_emulator_screen_equals_the_direct_render() {
    let stderr =
        emulator_screen_equals_the_direct_render_with("emulator-labels", &["--isoline-labels"]);
    let labels: usize = stderr
        .split(" labels → ")
        .next()
        .and_then(|s| s.rsplit(", ").next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no label count: {stderr}"));
    assert!(labels >= 5, "{stderr}");
}

/// Render the ONERA planform map (with `extra` flags) as PNG and as `.tek`, emulate the stream
/// and compare; the `.tek` run's stderr.
fn emulator_screen_equals_the_direct_render_with(name: &str, extra: &[&str]) -> String {
    let dir = Scratch::new(name);
    let (png, tek, screen) = (dir.path("m.png"), dir.path("m.tek"), dir.path("s.png"));
    let base = [
        "contour",
        &onera(),
        "--z",
        "cp",
        "--filter",
        "surface=upper",
        "--planform",
        "--isolines",
        "--taps",
        "--nx",
        "21",
        "--ny",
        "21",
        "--factor",
        "4",
        "--size",
        "400x400",
    ]
    .map(String::from);
    let run = |out: &Path| {
        let mut a: Vec<&str> = base.iter().map(String::as_str).collect();
        a.extend(extra);
        a.extend(["-o", out.to_str().unwrap()]);
        let r = tunnelvis(None, &a, None);
        assert!(r.ok, "{}", r.stderr);
        r.stderr
    };
    run(&png);
    let msg = run(&tek);
    assert!(
        msg.contains("stream: ") && msg.contains(" s at 9600 baud"),
        "{msg}"
    );
    let r = tunnelvis(
        None,
        &[
            "view",
            tek.to_str().unwrap(),
            "-o",
            screen.to_str().unwrap(),
            "--strict",
        ],
        None,
    );
    assert!(r.ok, "{}", r.stderr);
    let (a, b) = (rgb(&png), rgb(&screen));
    assert_eq!(a.dimensions(), b.dimensions());
    let worst = a
        .as_raw()
        .iter()
        .zip(b.as_raw())
        .map(|(p, q)| p.abs_diff(*q))
        .max()
        .unwrap_or(0);
    assert!(
        worst <= RGB_PERCENT_LEVEL_TOLERANCE,
        "channel off by {worst}"
    );
    // indices: every distinct direct colour maps to one emulated colour and back
    let mut pairs = std::collections::HashMap::new();
    for (p, q) in a.pixels().zip(b.pixels()) {
        let prev = pairs.insert(p.0, q.0);
        assert!(
            prev.is_none() || prev == Some(q.0),
            "{:?} → two colours",
            p.0
        );
    }
    let mut back = std::collections::HashSet::new();
    assert!(
        pairs.values().all(|q| back.insert(*q)),
        "two colours merged"
    );
    msg
}

#[test]
fn small_map_transcript() {
    let dir = Scratch::new("transcript");
    let g = dir.write("g.csv", analytic_grid(4, 3, |x, y| x * x - y).as_bytes());
    let tek = dir.path("m.tek");
    let r = tunnelvis(
        None,
        &[
            "contour",
            &g,
            "--size",
            "48x32",
            "--levels",
            "4",
            "--isolines",
            "--title",
            "P",
            "-o",
            tek.to_str().unwrap(),
        ],
        None,
    );
    assert!(r.ok, "{}", r.stderr);
    let t = tunnelvis(
        None,
        &["transcript", tek.to_str().unwrap(), "--max-values", "6"],
        None,
    );
    assert!(t.ok, "{}", t.stderr);
    insta::assert_snapshot!("contour_small_map", t.stdout);
}

#[test]
fn svg_is_well_formed_xml_with_the_map_and_text() {
    let dir = Scratch::new("svg");
    for (name, extra) in [("e.svg", None), ("c.svg", Some("--svg-cells"))] {
        let out = dir.path(name);
        let mut a = vec![
            "contour".to_string(),
            onera(),
            "--z".into(),
            "cp".into(),
            "--filter".into(),
            "surface=upper".into(),
            "--nx".into(),
            "15".into(),
            "--ny".into(),
            "15".into(),
            "--factor".into(),
            "2".into(),
            "--size".into(),
            "120x90".into(),
            "--isolines".into(),
            "--title".into(),
            "Cp <upper> & more".into(),
            "-o".into(),
            out.display().to_string(),
        ];
        a.extend(extra.map(String::from));
        let r = tunnelvis(
            None,
            &a.iter().map(String::as_str).collect::<Vec<_>>(),
            None,
        );
        assert!(r.ok, "{}", r.stderr);
        let text = std::fs::read_to_string(&out).unwrap();
        let doc = roxmltree::Document::parse(&text).expect("well-formed XML");
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        let count = |tag: &str| root.descendants().filter(|n| n.has_tag_name(tag)).count();
        assert!(count("polyline") > 10, "{name}: iso-lines, ticks and frame");
        assert!(
            root.descendants()
                .any(|n| n.has_tag_name("text") && n.text() == Some("Cp <upper> & more")),
            "{name}: title"
        );
        if extra.is_some() {
            assert!(count("rect") > 90, "{name}: cell runs");
            assert_eq!(count("image"), 0);
        } else {
            assert_eq!(count("image"), 2, "{name}: map and colour bar");
        }
    }
}

#[test]
fn stream_to_standard_output() {
    let dir = Scratch::new("stdout");
    let g = dir.write("g.csv", analytic_grid(3, 3, |x, y| x - y).as_bytes());
    let r = tunnelvis(None, &["contour", &g, "--size", "30x30", "-o", "-"], None);
    assert!(r.ok, "{}", r.stderr);
    assert!(r.stdout.starts_with("\u{1b}%!0"), "a 4115 stream on stdout");
    assert!(r.stderr.contains("stream: "), "{}", r.stderr);
}

#[test]
fn bad_input_names_the_file_line_or_flag() {
    let dir = Scratch::new("bad");
    let g = dir.write("g.csv", analytic_grid(3, 3, |x, y| x + y).as_bytes());
    let irregular = dir.write(
        "irregular.csv",
        b"x,y,cp\n0,0,1\n1,0,2\n0,1,3\n1,1,4\n0.5,1.25,5\n",
    );
    let png = dir.path("m.png").display().to_string();
    let svg = dir.path("m.svg").display().to_string();
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec![irregular.as_str(), "-o", &png], "irregular.csv:6:"),
        (
            vec![irregular.as_str(), "--input", "grid", "-o", &png],
            "not form a complete regular lattice",
        ),
        (vec![g.as_str(), "--range", "1:1", "-o", &png], "--range"),
        (vec![g.as_str(), "--range=2:-1", "-o", &png], "empty"),
        (vec![g.as_str(), "--levels", "0", "-o", &png], "--levels 0"),
        (
            vec![g.as_str(), "--levels", "254", "-o", &png],
            "at most 253",
        ),
        (
            vec![g.as_str(), "--palette", "rainbow", "-o", &png],
            "--palette",
        ),
        (vec![g.as_str(), "--map-only", "-o", &svg], "--map-only"),
        (
            vec![g.as_str(), "--map-only", "--planform", "-o", &png],
            "--planform",
        ),
        (vec![g.as_str(), "--planform", "-o", &png], "--planform"),
        (
            vec![g.as_str(), "--map-only", "--isoline-labels", "-o", &png],
            "--isoline-labels",
        ),
        (
            vec![g.as_str(), "--levels-at", "1,0.5", "-o", &png],
            "--levels-at",
        ),
        (vec![g.as_str(), "--size", "0x10", "-o", &png], "--size"),
        (vec![g.as_str(), "-o", "m.jpg"], "m.jpg"),
    ];
    for (args, want) in cases {
        let mut a = vec!["contour"];
        a.extend(args.iter().copied());
        let r = tunnelvis(None, &a, None);
        assert!(!r.ok, "{a:?} succeeded");
        assert!(r.stderr.contains(want), "{a:?}: {}", r.stderr);
        assert!(!r.stderr.contains("panicked"), "{}", r.stderr);
    }
    assert!(!dir.path("m.png").exists(), "nothing written on error");
}

#[test]
fn emulator_indices_equal_the_scene_render_exactly() {
    // the ONERA taps through the libraries (as `contour` composes them): Akima, ×4, planform map
    // with iso-lines, taps and a no-data swatch; encode, emulate, compare colour indices
    use interp::{AkimaInterpolant, AkimaOptions, ColumnSpec, RowFilter, linspace};
    let path = onera();
    let filter = [RowFilter::parse("surface=upper").unwrap()];
    let read = |z: &str| {
        let spec = ColumnSpec {
            z: z.into(),
            ..ColumnSpec::default()
        };
        interp::csv::read_samples_csv(Path::new(&path), &spec, &filter).unwrap()
    };
    let cp = read("cp");
    let (coarse, _) = AkimaInterpolant::new(&cp, AkimaOptions::default())
        .unwrap()
        .grid(linspace(0.0, 0.98611, 25), linspace(0.2, 0.99, 25))
        .unwrap();
    let fine = interp::refine(&coarse, 4, 4).unwrap();
    let (xp, ys, ch) = (
        read("x_planform_m"),
        read("y_span_m"),
        read("local_chord_m"),
    );
    let taps: Vec<interp::planform::PlanformTap> = (0..cp.len())
        .map(|k| interp::planform::PlanformTap {
            x_over_c: cp.points()[k].x,
            eta: cp.points()[k].y,
            x_planform: xp.points()[k].z,
            y_span: ys.points()[k].z,
            local_chord: ch.points()[k].z,
        })
        .collect();
    let opts = contour::ContourOptions {
        levels: contour::LevelChoice::Count(12),
        range: None,
        palette: scene::palette::VIRIDIS,
        size: (500, 480),
        isolines: true,
        isoline_labels: false,
        taps: cp.points().iter().map(|p| (p.x, p.y)).collect(),
        planform: Some(interp::planform::Planform::fit(&taps).unwrap()),
        title: "Cp".into(),
        x_label: "x".into(),
        y_label: "y".into(),
    };
    // plain, and with iso-line labels (turned stroke text, lines cut under it)
    for labels in [false, true] {
        let opts = contour::ContourOptions {
            isoline_labels: labels,
            ..opts.clone()
        };
        let map = contour::contour_map(&fine, &opts).unwrap();
        assert!(map.no_data_units() > 0 && map.isoline_count > 10);
        assert_eq!(map.labels.len() > 5, labels, "{} labels", map.labels.len());
        let mut bytes = Vec::new();
        tek4115::encode_scene(
            &map.scene,
            &tek4115::SceneEncodeOptions::default(),
            &mut bytes,
        )
        .unwrap();
        let mut emu =
            tek4115::emulator::Emulator::with_options(tek4115::emulator::EmulatorOptions {
                strict: true,
                ..Default::default()
            });
        emu.run_stream(&bytes).unwrap();
        let direct = map.scene.render_indices();
        let got = emu.screen_indices();
        let differing = direct.iter().zip(got).filter(|(a, b)| a != b).count();
        assert_eq!(
            differing, 0,
            "labels {labels}: {differing} pixels differ in colour index"
        );
    }
}
