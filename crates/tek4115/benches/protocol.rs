//! Encoder and decoder throughput on two realistic streams, with a same-run baseline:
//!
//! * **raster**: a full-screen 1280×1024 image of 8-bit colour indices (a smooth radial field
//!   with fine noise, like the report's grey-scale particle renders) encoded by
//!   [`encode_scene`] with `RasterEncoding::Auto`;
//! * **vectors**: 100 000 segments as 1 000 polylines of 100 segments (a random walk, like a
//!   dense hidden-line mesh) through the compact encoder's GS runs.
//!
//! Each stream is encoded and decoded; the baseline copies and sums the same bytes (memory
//! bandwidth). Throughput is reported in bytes of the stream; commands/s follow from the
//! command counts printed at start-up.
//!
//! `cargo bench -p tek4115 --bench protocol -- --warm-up-time 1 --measurement-time 3`

use std::hint::black_box;

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use scene::{ColorMap, IndexedRaster, Primitive, Scene};
use tek4115::{Encoder, EncoderOptions, SceneEncodeOptions, Xy, decode, encode_scene};

fn raster_scene() -> Scene {
    let (w, h) = (1280u32, 1024u32);
    let mut px = Vec::with_capacity((w * h) as usize);
    let mut state: u32 = 0x1234_5678;
    for y in 0..h {
        for x in 0..w {
            let dx = f64::from(x) - 640.0;
            let dy = f64::from(y) - 512.0;
            let r = (dx * dx + dy * dy).sqrt();
            // xorshift noise of ±1 level on a quarter of the pixels
            state ^= state << 13;
            state ^= state >> 17;
            state ^= state << 5;
            let noise = if state.is_multiple_of(4) {
                (state >> 8) % 3
            } else {
                1
            } as i32
                - 1;
            let v = (255.0 - r * 0.3).clamp(0.0, 255.0) as i32 + noise;
            px.push(v.clamp(0, 255) as u8);
        }
    }
    let mut s = Scene::tek4115(ColorMap::grey_ramp(256).expect("256 greys"));
    s.items.push(Primitive::Raster(
        IndexedRaster::new(0, 0, w, h, 1, px).expect("raster"),
    ));
    s
}

fn walk() -> Vec<Vec<Xy>> {
    let mut state: u32 = 0x9E37_79B9;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 17;
        state ^= state << 5;
        state
    };
    (0..1000)
        .map(|_| {
            let (mut x, mut y) = ((next() % 4096) as i32, (next() % 3277) as i32);
            (0..=100)
                .map(|_| {
                    x = (x + (next() % 81) as i32 - 40).clamp(0, 4095);
                    y = (y + (next() % 81) as i32 - 40).clamp(0, 3276);
                    Xy::new(x as u16, y as u16)
                })
                .collect()
        })
        .collect()
}

fn encode_vectors(lines: &[Vec<Xy>], opts: EncoderOptions) -> Vec<u8> {
    let mut e = Encoder::new(Vec::with_capacity(1 << 20), opts);
    for l in lines {
        e.polyline(l).expect("polyline");
    }
    e.finish().expect("finish")
}

fn baseline(bytes: &[u8]) -> u64 {
    let copy = bytes.to_vec();
    copy.iter().map(|&b| u64::from(b)).sum()
}

fn benches(c: &mut Criterion) {
    let scene = raster_scene();
    let opts = SceneEncodeOptions::default();
    let mut raster = Vec::new();
    let stats = encode_scene(&scene, &opts, &mut raster).expect("encode");
    let raster_cmds = decode(&raster).len();
    let lines = walk();
    let vectors = encode_vectors(&lines, EncoderOptions::compact());
    let plain_vectors = encode_vectors(&lines, EncoderOptions::plain());
    let vector_cmds = decode(&vectors).len();
    eprintln!(
        "raster stream: {} bytes, {} commands ({} raster commands, {} pixels); \
         vector stream: {} bytes compact ({} commands), {} bytes plain, 100000 segments",
        raster.len(),
        raster_cmds,
        stats.raster_commands,
        stats.raster_pixels,
        vectors.len(),
        vector_cmds,
        plain_vectors.len()
    );

    let mut g = c.benchmark_group("raster_1280x1024");
    g.throughput(Throughput::Bytes(raster.len() as u64));
    g.bench_function("encode", |b| {
        b.iter(|| {
            let mut out = Vec::with_capacity(raster.len());
            encode_scene(black_box(&scene), &opts, &mut out).expect("encode");
            out
        })
    });
    g.bench_function("decode", |b| {
        b.iter(|| tek4115::decoder::iter(black_box(&raster)).count())
    });
    g.bench_function("baseline_copy_sum", |b| {
        b.iter(|| baseline(black_box(&raster)))
    });
    g.finish();

    let mut g = c.benchmark_group("vectors_100k_segments");
    g.throughput(Throughput::Bytes(vectors.len() as u64));
    g.bench_function("encode_compact", |b| {
        b.iter(|| encode_vectors(black_box(&lines), EncoderOptions::compact()))
    });
    g.bench_function("decode_compact", |b| {
        b.iter(|| tek4115::decoder::iter(black_box(&vectors)).count())
    });
    g.bench_function("baseline_copy_sum", |b| {
        b.iter(|| baseline(black_box(&vectors)))
    });
    g.finish();
}

criterion_group!(protocol, benches);
criterion_main!(protocol);
