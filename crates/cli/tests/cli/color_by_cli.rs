//! End-to-end tests of issue 24's `tunnelvis volume --color-by ARRAY`: the smoke tinted by a
//! second scalar, α_c = α·p_c(C) per channel (`volume::tint`). Each test can fail: the tinted
//! channels against grey renders and a hand-computed column, C node on node with the density,
//! the `.tek` stream against the `--screen` PNG, and the errors.

use crate::common::{Scratch, data, tunnelvis};

/// Raw f32 little-endian bytes of `f(i, j, k)` on an `n` lattice.
fn raw(n: (usize, usize, usize), f: impl Fn(usize, usize, usize) -> f32) -> Vec<u8> {
    let mut bytes = Vec::with_capacity(n.0 * n.1 * n.2 * 4);
    for k in 0..n.2 {
        for j in 0..n.1 {
            for i in 0..n.0 {
                bytes.extend_from_slice(&f(i, j, k).to_le_bytes());
            }
        }
    }
    bytes
}

/// A 20×16×24 smoke field of integer densities with a solid block (+∞).
fn smoke(i: usize, j: usize, k: usize) -> f32 {
    if (6..10).contains(&i) && (5..9).contains(&j) && k >= 14 {
        f32::INFINITY
    } else {
        (((i * 7 + j * 3 + k * 5) % 11) * 20) as f32
    }
}

const DIMS: &str = "20,16,24";
const N: (usize, usize, usize) = (20, 16, 24);

fn run(args: &[&str]) -> crate::common::Outcome {
    let out = tunnelvis(None, args, None);
    assert!(out.ok, "{args:?}: {}", out.stderr);
    out
}

/// The palette colour of level q, each channel in [0, 1].
fn palette_channels(name: &str, t: f64) -> [f64; 3] {
    let c = scene::palette::Palette::by_name(name)
        .unwrap()
        .at((t * 255.0).round() / 255.0);
    [c.r, c.g, c.b].map(|v| f64::from(v) / 255.0)
}

#[test]
fn a_constant_array_tints_like_grey_renders_with_alpha_times_the_colour() {
    let dir = Scratch::new("colorby-constant");
    let density = dir.write("d.raw", &raw(N, smoke));
    // C = 3 everywhere, range 0:4: t = 0.75 of viridis
    let constant = dir.write("c.raw", &raw(N, |_, _, _| 3.0));
    let p = palette_channels("viridis", 0.75);
    for view in [&[][..], &["--rotate", "30,20"][..]] {
        let tinted = dir.path("tinted.png");
        let out = run(&[
            &[
                "volume",
                &density,
                "--dims",
                DIMS,
                "--color-by",
                &constant,
                "--color-range",
                "0:4",
                "--palette",
                "viridis",
                "-o",
                tinted.to_str().unwrap(),
            ][..],
            view,
        ]
        .concat());
        assert!(
            out.stderr
                .contains(&format!("picture: --color-by {constant} --color-range 0:4")),
            "{}",
            out.stderr
        );
        let tinted = crate::common::rgb(&tinted);
        let mut worst = 0u8;
        for (c, &pc) in p.iter().enumerate() {
            let grey = dir.path(&format!("grey{c}.png"));
            let alpha = format!("{}", 0.005 * pc);
            run(&[
                &[
                    "volume",
                    &density,
                    "--dims",
                    DIMS,
                    "--alpha",
                    &alpha,
                    "-o",
                    grey.to_str().unwrap(),
                ][..],
                view,
            ]
            .concat());
            let grey = crate::common::grey(&grey);
            assert_eq!(grey.dimensions(), tinted.dimensions());
            for (g, t) in grey.pixels().zip(tinted.pixels()) {
                worst = worst.max(g.0[0].abs_diff(t.0[c]));
            }
        }
        // the axis view is Eq. 3.1–3.3 with α_c exactly (to f32 rounding): within one level;
        // a turned view within α/(2 − α) relative per cube (0.25 %): within two levels
        let bound = if view.is_empty() { 1 } else { 2 };
        assert!(worst <= bound, "{view:?}: worst channel difference {worst}");
    }
}

#[test]
fn a_column_of_three_coloured_cubes_is_eq_3_per_channel() {
    let dir = Scratch::new("colorby-column");
    // a 2×2×3 volume: every column holds densities 5, 10, 20 with C = 0, 0.5, 1 (range 0:1),
    // diverging: blue, near-white, red
    let density = dir.write("d.raw", &raw((2, 2, 3), |_, _, k| [5.0, 10.0, 20.0][k]));
    let values = dir.write("c.raw", &raw((2, 2, 3), |_, _, k| [0.0, 0.5, 1.0][k]));
    let png = dir.path("column.png");
    run(&[
        "volume",
        &density,
        "--dims",
        "2,2,3",
        "--alpha",
        "0.05",
        "--color-by",
        &values,
        "--color-range",
        "0:1",
        "--zoom",
        "1",
        "-o",
        png.to_str().unwrap(),
    ]);
    let rgb = crate::common::rgb(&png);
    let alpha = 0.05;
    for c in 0..3 {
        let (mut reflected, mut transmitted) = (0.0f64, 1.0f64);
        for (n, t) in [(5.0, 0.0), (10.0, 0.5), (20.0, 1.0)] {
            let a = alpha * palette_channels("diverging", t)[c];
            // Eq. 3.2: Iᵣ = Iₜ·α·Σ_{p<N}(1−α)^{2p}; Eq. 3.3: Iₜ −= Iᵣ
            let r: f64 = (0..n as u32)
                .map(|p| a * (1.0 - a).powi(2 * p as i32))
                .sum();
            let ir = transmitted * r;
            reflected += ir;
            transmitted -= ir;
        }
        let want = (255.0 * reflected).round() as u8;
        for px in rgb.pixels() {
            assert_eq!(px.0[c], want, "channel {c}");
        }
    }
    // the three channels differ: the column is coloured
    let px = rgb.get_pixel(0, 0).0;
    assert!(px[0] != px[2], "{px:?}");
}

#[test]
fn upsampling_and_packing_keep_the_array_node_on_node() {
    let dir = Scratch::new("colorby-nodes");
    // linear fields are exact under trilinear upsampling: the coarse pair upsampled 2× is the
    // fine pair rendered directly
    let lin = |f: f64| {
        move |i: usize, j: usize, k: usize| {
            (3.0 + 2.0 * (i as f64 / f) + (j as f64 / f) + 4.0 * (k as f64 / f)) as f32
        }
    };
    let clin = |f: f64| {
        move |i: usize, j: usize, k: usize| {
            (-1.0 + 0.25 * (i as f64 / f) - 0.5 * (j as f64 / f) + 0.125 * (k as f64 / f)) as f32
        }
    };
    let (cn, fine) = ((9, 7, 5), (17, 13, 9));
    let d = dir.write("d.raw", &raw(cn, lin(1.0)));
    let c = dir.write("c.raw", &raw(cn, clin(1.0)));
    let df = dir.write("df.raw", &raw(fine, lin(2.0)));
    let cf = dir.write("cf.raw", &raw(fine, clin(2.0)));
    let (a, b) = (dir.path("a.png"), dir.path("b.png"));
    let model = ["--fractional-planes", "--color-range", "-4:1"];
    run(&[
        &[
            "volume",
            &d,
            "--dims",
            "9,7,5",
            "--color-by",
            &c,
            "--upsample",
            "2",
            "-o",
        ][..],
        &[a.to_str().unwrap()],
        &model,
    ]
    .concat());
    run(&[
        &["volume", &df, "--dims", "17,13,9", "--color-by", &cf, "-o"][..],
        &[b.to_str().unwrap()],
        &model,
    ]
    .concat());
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // packing 2×2×2 blocks of constant values is the packed lattice itself
    let block = |i: usize, j: usize, k: usize| ((i / 2 + 3 * (j / 2) + 5 * (k / 2)) % 7) as f32;
    let cblock = |i: usize, _j: usize, k: usize| -(((i / 2) * 2 + (k / 2)) as f32);
    let d = dir.write("pd.raw", &raw((8, 6, 4), |i, j, k| 10.0 * block(i, j, k)));
    let c = dir.write("pc.raw", &raw((8, 6, 4), cblock));
    let dp = dir.write(
        "ppd.raw",
        &raw((4, 3, 2), |i, j, k| 10.0 * block(2 * i, 2 * j, 2 * k)),
    );
    let cp = dir.write(
        "ppc.raw",
        &raw((4, 3, 2), |i, j, k| cblock(2 * i, 2 * j, 2 * k)),
    );
    run(&[
        &[
            "volume",
            &d,
            "--dims",
            "8,6,4",
            "--pack",
            "2",
            "--color-by",
            &c,
        ][..],
        &["--color-range", "-8:0", "-o", a.to_str().unwrap()],
    ]
    .concat());
    run(&[
        &["volume", &dp, "--dims", "4,3,2", "--color-by", &cp][..],
        &["--color-range", "-8:0", "-o", b.to_str().unwrap()],
    ]
    .concat());
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    // and the array matters: another array gives another picture
    run(&[
        &["volume", &dp, "--dims", "4,3,2", "--color-by", &dp][..],
        &["--color-range", "-8:0", "-o", b.to_str().unwrap()],
    ]
    .concat());
    assert_ne!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

/// The kitchen's pollutant c1 with its solid counter and hood.
fn kitchen() -> Vec<String> {
    [
        data("kitchen.vtk").to_str().unwrap(),
        "--array",
        "c1",
        "--obstacle-array",
        "vpor",
        "--solid-value",
        "0",
        "--clamp-negative",
        "--density-scale",
        "60",
    ]
    .map(String::from)
    .to_vec()
}

#[test]
fn tinted_tek_streams_emulate_to_the_screen_png() {
    let dir = Scratch::new("colorby-tek");
    let k = kitchen();
    let k: Vec<&str> = k.iter().map(String::as_str).collect();
    for flags in [
        &["--color-by", "u1"][..],
        &[
            "--color-by",
            "ke",
            "--colorbar",
            "--title",
            "kitchen",
            "--rotate",
            "30,20",
        ][..],
    ] {
        let (tek, png, view) = (dir.path("k.tek"), dir.path("k.png"), dir.path("v.png"));
        let machine = ["--color-coordinates", "machine"];
        let base = [&["volume"][..], &k, flags, &machine].concat();
        run(&[&base[..], &["-o", tek.to_str().unwrap()]].concat());
        run(&[&base[..], &["--screen", "-o", png.to_str().unwrap()]].concat());
        let emulated = tek4115::emulator::render_stream(&std::fs::read(&tek).unwrap()).unwrap();
        let screen = crate::common::rgb(&png);
        assert!(emulated == screen, "{flags:?}: the emulated screen differs");
        // the viewport PNG keeps full RGB: within the median cut's error of the screen's
        // picture, and with more colours than the map holds for the turned view
        run(&[&base[..], &["-o", view.to_str().unwrap()]].concat());
        let view = crate::common::rgb(&view);
        let distinct: std::collections::HashSet<[u8; 3]> = view.pixels().map(|p| p.0).collect();
        assert!(distinct.len() > 3, "{flags:?}: {} colours", distinct.len());
    }
}

#[test]
fn arrays_read_from_vtk_plot3d_and_raw_inputs() {
    let dir = Scratch::new("colorby-inputs");
    let out = dir.path("o.png");
    let o = out.to_str().unwrap();
    // PLOT3D: a Q variable as --array takes them, resampled as the density
    let xyz = data("combustor/combxyz.bin");
    let q = data("combustor/combq.bin");
    let r = run(&[
        "volume",
        xyz.to_str().unwrap(),
        "--q",
        q.to_str().unwrap(),
        "--window",
        "auto",
        "--exposure",
        "auto",
        "--color-by",
        "pressure",
        "-o",
        o,
    ]);
    assert!(
        r.stderr.contains("--color-by pressure --color-range "),
        "{}",
        r.stderr
    );
    // a .vti array
    let vti = data("hydrogen.vti");
    let r = tunnelvis(
        None,
        &[
            "volume",
            vti.to_str().unwrap(),
            "--color-by",
            "nope",
            "-o",
            o,
        ],
        None,
    );
    assert!(!r.ok && r.stderr.contains("nope"), "{}", r.stderr);
    // the kitchen: the range is C's min–max over the non-obstacle voxels, as reproducing flags
    let k = kitchen();
    let k: Vec<&str> = k.iter().map(String::as_str).collect();
    let r = run(&[&["volume"][..], &k, &["--color-by", "u1", "-o", o]].concat());
    let line = r
        .stderr
        .lines()
        .find(|l| l.starts_with("picture: "))
        .unwrap()
        .to_string();
    let first = std::fs::read(&out).unwrap();
    let flags: Vec<&str> = line.trim_start_matches("picture: ").split(' ').collect();
    let r2 = run(&[&["volume"][..], &k, &flags, &["-o", o]].concat());
    assert!(r2.stderr.contains(&line), "{}", r2.stderr);
    assert_eq!(first, std::fs::read(&out).unwrap());
}

#[test]
fn bad_arrays_and_unsupported_modes_are_clear_errors() {
    let dir = Scratch::new("colorby-errors");
    let out = dir.path("o.png");
    let o = out.to_str().unwrap();
    let k = kitchen();
    let k: Vec<&str> = k.iter().map(String::as_str).collect();
    let fails = |args: &[&str], want: &[&str]| {
        let r = tunnelvis(None, args, None);
        assert!(!r.ok, "{args:?} succeeded");
        for w in want {
            assert!(
                r.stderr.contains(w),
                "{args:?}: {:?} not in {}",
                w,
                r.stderr
            );
        }
        assert!(!out.exists(), "{args:?} wrote its output");
    };
    // an unknown array names the arrays the file has
    fails(
        &[&["volume"][..], &k, &["--color-by", "nope", "-o", o]].concat(),
        &["nope", "u1", "c11"],
    );
    // a second raw file of the wrong size says so
    let density = dir.write("d.raw", &raw(N, smoke));
    let short = dir.write("short.raw", &raw((20, 16, 23), |_, _, _| 1.0));
    fails(
        &[
            "volume",
            &density,
            "--dims",
            DIMS,
            "--color-by",
            &short,
            "-o",
            o,
        ],
        &["short.raw", "29440 bytes", "30720 bytes", "--dims"],
    );
    // the synthetic plume has no second array
    fails(
        &[
            "volume",
            "--synthetic",
            "sphere",
            "--size",
            "16",
            "--color-by",
            "x",
            "-o",
            o,
        ],
        &["--color-by x", "synthetic"],
    );
    // the modes that do not tint name what does
    fails(
        &[
            "volume",
            &density,
            "--dims",
            DIMS,
            "--color-by",
            &density,
            "--mpi",
            "-o",
            o,
        ],
        &["--color-by", "--mpi", "shear-warp"],
    );
    fails(
        &[
            "volume",
            &density,
            "--dims",
            DIMS,
            "--color-by",
            &density,
            "--return-attenuation",
            "-o",
            o,
        ],
        &["--return-attenuation", "--color-by"],
    );
    fails(
        &[
            "animate",
            &density,
            "--dims",
            DIMS,
            "--color-by",
            &density,
            "-o",
        ]
        .iter()
        .copied()
        .chain([dir.path("m.gif").to_str().unwrap()])
        .collect::<Vec<_>>(),
        &["--color-by", "animate", "tunnelvis volume"],
    );
    fails(
        &[
            "volume",
            &density,
            "--dims",
            DIMS,
            "--color-by",
            &density,
            "--bits",
            "16",
            "-o",
            o,
        ],
        &["--bits 16"],
    );
    // --color-range needs --color-by
    fails(
        &[
            "volume",
            &density,
            "--dims",
            DIMS,
            "--color-range",
            "0:1",
            "-o",
            o,
        ],
        &["--color-by"],
    );
}
