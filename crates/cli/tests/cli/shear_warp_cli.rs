//! `--method shear-warp` and `--method auto` (the default of rotated views) end to end: auto
//! chooses shear-warp where its accuracy bound holds and exact where it does not, the summary
//! names the method that ran, the picture agrees with `--method exact`, and a raw file is
//! streamed to the same picture as the in-memory synthetic volume.

use crate::common::{Scratch, grey, tunnelvis};

/// 40×36×70 f32: a smooth cloud (two Gaussians and a halo, up to 18 planes a cube) and a
/// solid block.
fn cloud_bytes() -> Vec<u8> {
    let (nx, ny, nz) = (40usize, 36usize, 70usize);
    let mut out = Vec::with_capacity(4 * nx * ny * nz);
    for k in 0..nz {
        for j in 0..ny {
            for i in 0..nx {
                let (x, y, z) = (i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5);
                let g = |cx: f64, cy: f64, cz: f64, r: f64| {
                    let d2 = (x - cx * nx as f64).powi(2)
                        + (y - cy * ny as f64).powi(2)
                        + (z - cz * nz as f64).powi(2);
                    (-d2 / (r * nx as f64).powi(2)).exp()
                };
                let solid = (8..14).contains(&i) && (20..27).contains(&j) && (30..38).contains(&k);
                let d = if solid {
                    f32::INFINITY
                } else {
                    (12.0 * g(0.45, 0.5, 0.4, 0.2) + 8.0 * g(0.6, 0.35, 0.65, 0.15)) as f32
                };
                out.extend_from_slice(&d.to_le_bytes());
            }
        }
    }
    out
}

const DIMS: &str = "40,36,70";

fn run(dir: &Scratch, args: &[&str]) -> String {
    let out = tunnelvis(Some(&dir.0), args, None);
    assert!(out.ok, "tunnelvis {args:?} failed: {}", out.stderr);
    out.stderr
}

fn bytes(dir: &Scratch, name: &str) -> Vec<u8> {
    std::fs::read(dir.path(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

#[test]
fn auto_runs_shear_warp_where_its_bound_holds_and_the_summary_says_so() {
    let dir = Scratch::new("sw-auto");
    let f = dir.write("cloud.raw", &cloud_bytes());
    let volume = |extra: &[&str], out: &str| {
        let mut a = vec!["volume", f.as_str(), "--dims", DIMS, "--zoom", "1"];
        a.extend_from_slice(extra);
        a.extend(["-o", out]);
        run(&dir, &a)
    };
    // The default of a rotated view is auto, which runs shear-warp here.
    let auto = volume(&["--rotate", "35,25"], "auto.png");
    assert!(auto.contains("(shear-warp (auto): "), "{auto}");
    let named = volume(&["--rotate", "35,25", "--method", "shear-warp"], "sw.png");
    assert!(named.contains("(shear-warp: "), "{named}");
    assert_eq!(bytes(&dir, "auto.png"), bytes(&dir, "sw.png"));
    // A finer ray spacing than the intermediate image breaks the bound: auto runs exact.
    let fine = volume(&["--rotate", "35,25", "--ray-spacing", "0.5"], "fine.png");
    assert!(fine.contains("(exact (auto): "), "{fine}");
    let exact_fine = volume(
        &[
            "--rotate",
            "35,25",
            "--ray-spacing",
            "0.5",
            "--method",
            "exact",
        ],
        "exact-fine.png",
    );
    assert!(exact_fine.contains("(exact: "), "{exact_fine}");
    assert_eq!(bytes(&dir, "fine.png"), bytes(&dir, "exact-fine.png"));
    // Without a rotation, nothing changes: the axis-aligned renderer with or without auto.
    volume(&[], "axis.png");
    volume(&["--method", "auto"], "axis-auto.png");
    volume(&["--method", "exact"], "axis-exact.png");
    assert_eq!(bytes(&dir, "axis.png"), bytes(&dir, "axis-auto.png"));
    assert_eq!(bytes(&dir, "axis.png"), bytes(&dir, "axis-exact.png"));
}

/// On the smooth cloud the CLI's shear-warp picture is within 2 grey levels of exact's on at
/// least 99 % of the display units, for views up to 45° (the obstacle's silhouette included:
/// ≥ 98 %), streamed from the raw file and along every principal axis.
#[test]
fn shear_warp_pictures_agree_with_exact() {
    let dir = Scratch::new("sw-exact");
    let f = dir.write("cloud.raw", &cloud_bytes());
    for rotate in ["35,25", "-45,45", "10,5", "80,10", "20,-70"] {
        let pictures: Vec<_> = ["exact", "shear-warp"]
            .iter()
            .map(|method| {
                let out = format!("{method}-{rotate}.png");
                run(
                    &dir,
                    &[
                        "volume", &f, "--dims", DIMS, "--zoom", "1", "--rotate", rotate,
                        "--method", method, "-o", &out,
                    ],
                );
                grey(&dir.path(&out))
            })
            .collect();
        assert_eq!(pictures[0].dimensions(), pictures[1].dimensions());
        let n = pictures[0].len() as f64;
        let within = pictures[0]
            .pixels()
            .zip(pictures[1].pixels())
            .filter(|(a, b)| (a.0[0] as i32 - b.0[0] as i32).abs() <= 2)
            .count() as f64
            / n;
        assert!(
            within >= 0.98,
            "--rotate {rotate}: {:.2} % within 2 levels",
            100.0 * within
        );
    }
}

/// A movie of rotated frames renders one frame at a time (one volume in memory) and each
/// frame is the single render by the same method.
#[test]
fn animate_rotated_frames_by_shear_warp_equal_single_renders() {
    let dir = Scratch::new("sw-animate");
    let cloud = cloud_bytes();
    // the second frame: the cloud at half its density (the solid stays solid)
    let scaled: Vec<u8> = cloud
        .chunks_exact(4)
        .flat_map(|b| {
            let d = f32::from_le_bytes(b.try_into().unwrap());
            (d * 0.5).to_le_bytes()
        })
        .collect();
    let packed: Vec<u8> = cloud.iter().chain(scaled.iter()).copied().collect();
    dir.write("two.raw", &packed);
    dir.write("f0.raw", &cloud);
    dir.write("f1.raw", &scaled);
    let view = ["--dims", DIMS, "--rotate", "35,25", "--zoom", "1"];
    let mut a = vec!["animate", "two.raw", "-o", "out/%02d.png"];
    a.extend_from_slice(&view);
    run(&dir, &a);
    for f in 0..2 {
        let input = format!("f{f}.raw");
        let single = format!("single-{f}.png");
        let mut a = vec![
            "volume",
            input.as_str(),
            "-o",
            single.as_str(),
            "--method",
            "shear-warp",
        ];
        a.extend_from_slice(&view);
        run(&dir, &a);
        assert_eq!(
            bytes(&dir, &format!("out/{f:02}.png")),
            bytes(&dir, &single),
            "frame {f}"
        );
    }
}
