//! End-to-end tests of the picture options of issue 24 (`tunnelvis volume --window`,
//! `--exposure`): the acceptance tests that can fail, and the error of every flag that does not
//! apply.

use crate::common::{Scratch, data, tunnelvis};

/// A 24×20×30 field of small integers with an obstacle block, as raw f32 with `background`
/// added to every non-obstacle sample.
fn field(background: f32) -> Vec<u8> {
    let (nx, ny, nz) = (24usize, 20usize, 30usize);
    let mut bytes = Vec::with_capacity(nx * ny * nz * 4);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let solid = (8..12).contains(&i) && (8..12).contains(&j) && k >= 20;
                let v = if solid {
                    f32::INFINITY
                } else {
                    ((i * 7 + j * 3 + k * 5) % 13) as f32 + background
                };
                bytes.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
    bytes
}

#[test]
fn a_window_removes_a_constant_background_bit_for_bit() {
    let dir = Scratch::new("window-background");
    let plain = dir.write("plain.raw", &field(0.0));
    let shifted = dir.write("shifted.raw", &field(100.0));
    let (a, b) = (dir.path("a.png"), dir.path("b.png"));
    let raw = ["--dims", "24,20,30"];
    // the field alone at scale 1, and the field + 100 under the window 100:116 at scale 16:
    // D′ = f/16, N = ⌊16·f/16⌋ = f
    let out = tunnelvis(
        None,
        &[&["volume", &plain, "-o", a.to_str().unwrap()], &raw[..]].concat(),
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    let args = [
        &["volume", &shifted, "-o", b.to_str().unwrap()][..],
        &raw[..],
        &["--window", "100:116", "--density-scale", "16"][..],
    ]
    .concat();
    let out = tunnelvis(None, &args, None);
    assert!(out.ok, "{}", out.stderr);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // without the window the background shows: the pictures differ
    let c = dir.path("c.png");
    let out = tunnelvis(
        None,
        &[&["volume", &shifted, "-o", c.to_str().unwrap()], &raw[..]].concat(),
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&c).unwrap());
}

#[test]
fn auto_window_and_exposure_print_flags_that_reproduce_the_run() {
    let dir = Scratch::new("window-auto");
    let grid = data("combustor/combxyz.bin");
    let q = data("combustor/combq.bin");
    let (grid, q) = (grid.to_str().unwrap(), q.to_str().unwrap());
    let auto = dir.path("auto.png");
    let out = tunnelvis(
        None,
        &[
            "volume",
            grid,
            "--q",
            q,
            "--window",
            "auto",
            "--exposure",
            "auto",
            "-o",
            auto.to_str().unwrap(),
        ],
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    let line = out
        .stderr
        .lines()
        .find_map(|l| l.strip_prefix("picture: "))
        .unwrap_or_else(|| panic!("no picture line in {}", out.stderr));
    // the combustor's background (about 0.2) is the window's LO
    let lo: f64 = line
        .split_whitespace()
        .nth(1)
        .and_then(|w| w.split(':').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    assert!((0.19..0.25).contains(&lo), "{line}");
    // the auto picture is well exposed: no warning
    assert!(!out.stderr.contains("warning"), "{}", out.stderr);
    // the printed flags give the same picture
    let again = dir.path("again.png");
    let mut args = vec!["volume", grid, "--q", q, "-o", again.to_str().unwrap()];
    args.extend(line.split_whitespace());
    let out = tunnelvis(None, &args, None);
    assert!(out.ok, "{}", out.stderr);
    assert_eq!(
        std::fs::read(&auto).unwrap(),
        std::fs::read(&again).unwrap()
    );
}

#[test]
fn a_hazy_render_warns_and_names_the_flags() {
    let dir = Scratch::new("window-warn");
    let grid = data("combustor/combxyz.bin");
    let q = data("combustor/combq.bin");
    let png = dir.path("haze.png");
    let out = tunnelvis(
        None,
        &[
            "volume",
            grid.to_str().unwrap(),
            "--q",
            q.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
        ],
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    assert!(
        out.stderr.contains("warning: the picture uses only")
            && out.stderr.contains("--window auto and --exposure auto"),
        "{}",
        out.stderr
    );
    let out = tunnelvis(
        None,
        &[
            "volume",
            grid.to_str().unwrap(),
            "--q",
            q.to_str().unwrap(),
            "-o",
            png.to_str().unwrap(),
            "--density-scale",
            "5000",
        ],
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    assert!(
        out.stderr
            .contains("of the display units are saturated white"),
        "{}",
        out.stderr
    );
}

#[test]
fn picture_flags_that_do_not_apply_are_errors() {
    let dir = Scratch::new("window-errors");
    let png = dir.path("x.png");
    let png = png.to_str().unwrap();
    let cases: [(&[&str], &str); 5] = [
        (
            &[
                "volume",
                "--synthetic",
                "sphere",
                "--size",
                "16",
                "--window",
                "0.7:0.2",
                "-o",
                png,
            ],
            "LO < HI",
        ),
        (
            &[
                "volume",
                "--synthetic",
                "sphere",
                "--size",
                "16",
                "--window",
                "x",
                "-o",
                png,
            ],
            "LO:HI",
        ),
        (
            &[
                "volume",
                "--synthetic",
                "sphere",
                "--size",
                "16",
                "--exposure",
                "auto",
                "--density-scale",
                "3",
                "-o",
                png,
            ],
            "cannot be used with",
        ),
        (
            &[
                "volume",
                "--synthetic",
                "sphere",
                "--size",
                "16",
                "--window",
                "auto",
                "--mpi",
                "-o",
                png,
            ],
            "--mpi", // "not available under --mpi" in an MPI build
        ),
        (
            &[
                "animate",
                "--synthetic",
                "sphere",
                "--size",
                "16",
                "--frames",
                "0..2",
                "--exposure",
                "auto",
                "-o",
                png,
            ],
            "per picture",
        ),
    ];
    for (args, expect) in cases {
        let out = tunnelvis(None, args, None);
        assert!(!out.ok, "{args:?} should fail");
        assert!(out.stderr.contains(expect), "{args:?}: {}", out.stderr);
    }
}

/// `volume --synthetic sphere --size 24` with `extra` flags, written to `out`.
fn sphere(out: &std::path::Path, extra: &[&str]) -> crate::common::Outcome {
    let args = [
        &[
            "volume",
            "--synthetic",
            "sphere",
            "--size",
            "24",
            "-o",
            out.to_str().unwrap(),
        ][..],
        extra,
    ]
    .concat();
    let outcome = tunnelvis(None, &args, None);
    assert!(outcome.ok, "{args:?}: {}", outcome.stderr);
    outcome
}

#[test]
fn a_palette_colours_the_grey_levels_and_nothing_else() {
    let dir = Scratch::new("palette");
    let (grey, colour) = (dir.path("grey.png"), dir.path("viridis.png"));
    sphere(&grey, &[]);
    sphere(&colour, &["--palette", "viridis"]);
    let grey = crate::common::grey(&grey);
    let colour = crate::common::rgb(&colour);
    assert_eq!(grey.dimensions(), colour.dimensions());
    let v = scene::palette::Palette::by_name("viridis").unwrap();
    for (g, c) in grey.pixels().zip(colour.pixels()) {
        let want = v.at(f64::from(g.0[0]) / 255.0);
        assert_eq!(c.0, [want.r, want.g, want.b]);
    }
}

#[test]
fn palette_and_annotations_in_tek_emulate_to_the_screen_png() {
    let dir = Scratch::new("annotated-tek");
    let decorated: [&[&str]; 4] = [
        &["--palette", "diverging"],
        &[
            "--palette",
            "viridis",
            "--colorbar",
            "--title",
            "Plume past a sphere",
        ],
        &["--axes"],
        &[
            "--axes",
            "--rotate",
            "35,25",
            "--colorbar",
            "--palette",
            "viridis",
        ],
    ];
    for (n, flags) in decorated.iter().enumerate() {
        let (tek, png) = (dir.path(&format!("{n}.tek")), dir.path(&format!("{n}.png")));
        let machine = ["--color-coordinates", "machine"];
        sphere(&tek, &[flags, &machine[..]].concat());
        sphere(&png, &[flags, &machine[..], &["--screen"][..]].concat());
        let emulated = tek4115::emulator::render_stream(&std::fs::read(&tek).unwrap()).unwrap();
        assert!(
            emulated == crate::common::rgb(&png),
            "{flags:?}: the emulated screen differs"
        );
    }
    // the annotated viewport PNG is the screen cut to the picture and its annotations
    let (cut, screen) = (dir.path("cut.png"), dir.path("1.png"));
    sphere(&cut, decorated[1]);
    let (cut, screen) = (crate::common::rgb(&cut), crate::common::rgb(&screen));
    assert!(cut.width() > 24 * 3 + volume::annotate::BAR_GAP + volume::annotate::BAR_WIDTH);
    // where the block sits: the layout of the same annotations for a blank 24×24 picture
    let blank = volume::display::DisplayImage {
        width: 24,
        height: 24,
        intensity: vec![0.0; 24 * 24],
        rgb: None,
    };
    let annotations = volume::annotate::Annotations {
        palette: scene::palette::Palette::by_name("viridis"),
        title: Some("Plume past a sphere".into()),
        colorbar: Some(volume::annotate::ColorBar {
            label: "grey level".into(),
            lo: 0.0,
            hi: 255.0,
        }),
        axes: None,
    };
    let (_, block) = volume::annotate::annotated_scene(&blank, 3, &annotations).unwrap();
    let [x, y, w, h] = volume::annotate::crop_box(block);
    assert_eq!(cut.dimensions(), (w, h));
    assert!(
        image::imageops::crop_imm(&screen, x, y, w, h).to_image() == cut,
        "the cut PNG is not the screen's block"
    );
}

#[test]
fn drawing_flags_that_do_not_apply_are_errors() {
    let dir = Scratch::new("palette-errors");
    let png = dir.path("x.png");
    let png = png.to_str().unwrap();
    let gif = dir.path("x.gif");
    let gif = gif.to_str().unwrap();
    let s = ["--synthetic", "sphere", "--size", "16"];
    let cases: [(Vec<&str>, &str); 7] = [
        (
            [&["volume"][..], &s, &["--axes", "--bits", "16", "-o", png]].concat(),
            "8-bit RGB",
        ),
        (
            [
                &["volume"][..],
                &s,
                &["--axes", "--placement", "lower-left", "-o", png],
            ]
            .concat(),
            "always centred",
        ),
        (
            [
                &["animate"][..],
                &s,
                &["--frames", "0..2", "--axes", "--bits", "16", "-o", gif],
            ]
            .concat(),
            "8-bit RGB",
        ),
        (
            [&["volume"][..], &s, &["--palette", "jet", "-o", png]].concat(),
            "diverging, viridis, grey",
        ),
        (
            [
                &["volume"][..],
                &s,
                &["--palette", "grey", "--bits", "16", "-o", png],
            ]
            .concat(),
            "8-bit RGB",
        ),
        (
            [
                &["volume"][..],
                &s,
                &["--colorbar", "--placement", "lower-left", "-o", png],
            ]
            .concat(),
            "always centred",
        ),
        (
            [&["volume"][..], &s, &["--title", "Grüße", "-o", png]].concat(),
            "printable ASCII",
        ),
    ];
    for (args, expect) in cases {
        let out = tunnelvis(None, &args, None);
        assert!(!out.ok, "{args:?} should fail");
        assert!(out.stderr.contains(expect), "{args:?}: {}", out.stderr);
    }
    // a picture too large for the screen with its colour bar fails before rendering
    let out = tunnelvis(
        None,
        &[
            &["volume"][..],
            &s,
            &["--colorbar", "--zoom", "63", "-o", png],
        ]
        .concat(),
        None,
    );
    assert!(!out.ok && out.stderr.contains("screen"), "{}", out.stderr);
}

#[test]
fn axes_outline_the_axis_view_and_leave_the_picture_alone() {
    let dir = Scratch::new("axes");
    let (plain, boxed) = (dir.path("plain.png"), dir.path("axes.png"));
    sphere(&plain, &["--screen"]);
    sphere(&boxed, &["--screen", "--axes"]);
    let (plain, boxed) = (crate::common::rgb(&plain), crate::common::rgb(&boxed));
    // the plain picture: 24×24 units of 3 px, centred; find it on the screen
    let (w, h) = plain.dimensions();
    // the box's picture: the same raster somewhere else on the page (the block is wider with
    // the labels); locate the outline: the ink rectangle 72×72 px around the raster
    let white = [255, 255, 255];
    let mut outline = None;
    'search: for y in 0..h - 72 {
        for x in 0..w - 72 {
            let row = (x..x + 72).all(|u| boxed.get_pixel(u, y).0 == white);
            let col = (y..y + 72).all(|v| boxed.get_pixel(x, v).0 == white);
            if row && col {
                outline = Some((x, y));
                break 'search;
            }
        }
    }
    let (bx, by) = outline.expect("an ink outline of the 72-px picture");
    // inside the outline, the picture is the plain one: the box's edges lie on the raster's
    // left column and bottom row and just outside its top and right (edges at whole pixels)
    let centred = ((w - 72) / 2, (h - 72) / 2);
    for dy in 0..71 {
        for dx in 1..72 {
            assert_eq!(
                boxed.get_pixel(bx + dx, by + 1 + dy),
                plain.get_pixel(centred.0 + dx, centred.1 + dy),
                "picture pixel ({dx}, {dy}) changed"
            );
        }
    }
    // ticks and labels outside the picture: ink left of and below the outline
    assert!((0..by + 72).any(|y| (0..bx).any(|x| boxed.get_pixel(x, y).0 == white)));
    assert!((by + 73..h).any(|y| (bx..bx + 72).any(|x| boxed.get_pixel(x, y).0 == white)));
}

/// Raw f32 bytes of the linear field 0.5 + 0.25·i + 0.125·j + 2·k on nodes spaced `1/factor`.
fn linear_field(n: (usize, usize, usize), factor: usize) -> Vec<u8> {
    let f = factor as f64;
    let mut bytes = Vec::new();
    for k in 0..n.2 {
        for j in 0..n.1 {
            for i in 0..n.0 {
                let v = 0.5 + 0.25 * (i as f64 / f) + 0.125 * (j as f64 / f) + 2.0 * (k as f64 / f);
                bytes.extend_from_slice(&(v as f32).to_le_bytes());
            }
        }
    }
    bytes
}

#[test]
fn upsampling_a_linear_field_renders_the_fine_field_exactly() {
    let dir = Scratch::new("upsample");
    let coarse = dir.write("coarse.raw", &linear_field((9, 7, 5), 1));
    let fine = dir.write("fine.raw", &linear_field((33, 25, 17), 4));
    let (a, b) = (dir.path("a.png"), dir.path("b.png"));
    let model = ["--fractional-planes", "--density-scale", "3"];
    let out = tunnelvis(
        None,
        &[
            &[
                "volume",
                &coarse,
                "--dims",
                "9,7,5",
                "--upsample",
                "4",
                "-o",
                a.to_str().unwrap(),
            ][..],
            &model,
        ]
        .concat(),
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    assert!(out.stderr.contains("volume 33×25×17"), "{}", out.stderr);
    let out = tunnelvis(
        None,
        &[
            &[
                "volume",
                &fine,
                "--dims",
                "33,25,17",
                "-o",
                b.to_str().unwrap(),
            ][..],
            &model,
        ]
        .concat(),
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn resample_applies_to_lattices_too() {
    let dir = Scratch::new("resample-lattice");
    let png = dir.path("k.png");
    let kitchen = data("kitchen.vtk");
    let out = tunnelvis(
        None,
        &[
            "volume",
            kitchen.to_str().unwrap(),
            "--clamp-negative",
            "--array",
            "c1",
            "--obstacle-array",
            "vpor",
            "--solid-value",
            "0",
            "--density-scale",
            "60",
            "--resample",
            "56,48,34",
            "-o",
            png.to_str().unwrap(),
        ],
        None,
    );
    assert!(out.ok, "{}", out.stderr);
    assert!(
        out.stderr
            .contains("resampled the 28×24×17 lattice onto 56×48×34")
            && out.stderr.contains("volume 56×48×34"),
        "{}",
        out.stderr
    );
}

/// `--normals` (issue 24): smooth is the default in turned and lit views, facets in the
/// report's axis-aligned view (bit for bit the report's picture); `--normals smooth` there
/// renders by rays at rotation 0; the two differ only on obstacle pixels.
#[test]
fn normals_default_to_smooth_in_turned_and_lit_views_and_to_facets_in_the_report_view() {
    let dir = Scratch::new("normals");
    let read = |name: &str| std::fs::read(dir.path(name)).unwrap();
    let cases: [(&str, &[&str]); 3] = [
        ("turned", &["--rotate", "35,25"]),
        ("lit", &["--rotate", "20,10", "--light", "1,0.3,-0.2"]),
        ("report", &[]),
    ];
    for (name, view) in cases {
        let default = format!("{name}.png");
        sphere(&dir.path(&default), view);
        for normals in ["smooth", "facets"] {
            let file = format!("{name}-{normals}.png");
            sphere(&dir.path(&file), &[view, &["--normals", normals]].concat());
        }
        let expect = if name == "report" { "facets" } else { "smooth" };
        let other = if name == "report" { "smooth" } else { "facets" };
        assert!(
            read(&default) == read(&format!("{name}-{expect}.png")),
            "{name}"
        );
        let (a, b) = (
            crate::common::grey(&dir.path(&default)),
            crate::common::grey(&dir.path(&format!("{name}-{other}.png"))),
        );
        assert_eq!(a.dimensions(), b.dimensions(), "{name}");
        let differ = a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count();
        // the sphere covers about 8 % of the picture; the smoke is the same
        assert!(differ > 20, "{name}: {differ} pixels differ");
        assert!(
            differ * 10 < (a.width() * a.height()) as usize,
            "{name}: {differ}"
        );
    }
    // smooth in the report's view is the ray-marched view at rotation 0 with smooth normals
    sphere(
        &dir.path("rays.png"),
        &[
            "--rotate",
            "0,0",
            "--method",
            "exact",
            "--normals",
            "smooth",
        ],
    );
    assert!(read("rays.png") == read("report-smooth.png"));
    // a bad value is named
    let out = tunnelvis(
        None,
        &["volume", "--synthetic", "sphere", "--normals", "gouraud"],
        None,
    );
    assert!(!out.ok && out.stderr.contains("gouraud"), "{}", out.stderr);
}
