//! Emulator throughput: pixels/s for full-screen RASTER WRITE (8 and 4 bits per pixel) and
//! RUNLENGTH WRITE streams, commands/s for a vector stream. Baseline in the same run: filling the
//! 1280 × 1024 index buffer with `memset` (`slice::fill`), the memory-bandwidth floor.
//!
//! `cargo bench -p tek4115 --bench emulator -- --warm-up-time 1 --measurement-time 3`

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;
use tek4115::emulator::Emulator;
use tek4115::{Command, Encoder, EncoderOptions, Xy};

const W: usize = 1280;
const H: usize = 1024;

fn pack(values: &[u8], bpp: u32) -> Vec<u8> {
    let mut out = Vec::with_capacity((values.len() * bpp as usize).div_ceil(6));
    let (mut acc, mut n) = (0u32, 0u32);
    for &v in values {
        acc = acc << bpp | u32::from(v) & ((1 << bpp) - 1);
        n += bpp;
        while n >= 6 {
            n -= 6;
            out.push(0x20 + (acc >> n & 0x3F) as u8);
        }
        acc &= (1 << n) - 1;
    }
    if n > 0 {
        out.push(0x20 + (acc << (6 - n) & 0x3F) as u8);
    }
    out
}

/// A full-screen image as RASTER WRITE commands of one row each (ZB/SEED style).
fn raster_stream(bpp: u32) -> Vec<Command> {
    let mut cmds = vec![
        Command::BeginPixelOperations {
            surface: -1,
            alu_mode: 11,
            bits_per_pixel: bpp as i16,
        },
        Command::SetPixelViewport {
            first: Xy::new(0, 1023),
            second: Xy::new(1279, 0),
        },
    ];
    let mask = (1u32 << bpp) - 1;
    for r in 0..H {
        let row: Vec<u8> = (0..W)
            .map(|c| ((r * 7 + c * 3) as u32 & mask) as u8)
            .collect();
        cmds.push(Command::RasterWrite {
            pixel_count: W as i16,
            packed: pack(&row, bpp),
        });
    }
    cmds
}

/// A full-screen image of 3-pixel runs (the report's display units), 50 runs per command.
fn runlength_stream() -> Vec<Command> {
    let mut cmds = vec![
        Command::BeginPixelOperations {
            surface: -1,
            alu_mode: 11,
            bits_per_pixel: 8,
        },
        Command::SetPixelViewport {
            first: Xy::new(0, 1023),
            second: Xy::new(1279, 0),
        },
    ];
    let codes: Vec<i16> = (0..W * H / 3)
        .map(|i| (3 << 8 | (i % 200)) as i16)
        .collect();
    for chunk in codes.chunks(50) {
        cmds.push(Command::RunlengthWrite(chunk.to_vec()));
    }
    cmds
}

/// 20 000 short DRAWs across the screen (mesh-like).
fn vector_stream() -> Vec<Command> {
    let mut cmds = vec![Command::Move(Xy::new(0, 0))];
    for i in 0..20_000u32 {
        let x = (i * 97 % 4096) as u16;
        let y = (i * 61 % 3277) as u16;
        cmds.push(Command::Draw(Xy::new(x, y)));
    }
    cmds
}

fn run(cmds: &[Command]) -> Emulator {
    let mut emu = Emulator::new();
    for c in cmds {
        emu.execute(c).expect("non-strict emulation does not fail");
    }
    emu
}

fn benches(c: &mut Criterion) {
    let mut g = c.benchmark_group("emulator");
    g.sample_size(10);
    g.throughput(Throughput::Elements((W * H) as u64));
    g.bench_function("baseline_fill_1280x1024", |b| {
        let mut buf = vec![0u8; W * H];
        let mut v = 0u8;
        b.iter(|| {
            v = v.wrapping_add(1);
            buf.fill(v);
            black_box(&buf);
        })
    });
    for bpp in [8u32, 4, 1] {
        let cmds = raster_stream(bpp);
        g.bench_function(format!("raster_write_{bpp}bpp_full_screen_pixels"), |b| {
            b.iter(|| black_box(run(&cmds)))
        });
    }
    let cmds = runlength_stream();
    g.bench_function("runlength_write_8bpp_full_screen_pixels", |b| {
        b.iter(|| black_box(run(&cmds)))
    });
    let cmds = vector_stream();
    g.throughput(Throughput::Elements(cmds.len() as u64));
    g.bench_function("draw_commands", |b| b.iter(|| black_box(run(&cmds))));
    g.finish();

    // what `tunnelvis view` does: bytes → decoder → emulator, on a full-screen 8-bpp raster
    let mut g = c.benchmark_group("view");
    g.sample_size(10);
    let mut bytes = Vec::new();
    {
        let mut enc = Encoder::new(&mut bytes, EncoderOptions::compact());
        for c in raster_stream(8) {
            enc.command(&c).expect("encodes");
        }
        enc.finish().expect("flushes");
    }
    g.throughput(Throughput::Elements((W * H) as u64));
    g.bench_function(
        format!(
            "decode_and_emulate_raster_8bpp_{}_bytes_pixels",
            bytes.len()
        ),
        |b| {
            b.iter(|| {
                let mut emu = Emulator::new();
                emu.run_stream(&bytes).expect("lenient");
                black_box(emu)
            })
        },
    );
    g.throughput(Throughput::Bytes(bytes.len() as u64));
    g.bench_function("decode_and_emulate_raster_8bpp_bytes", |b| {
        b.iter(|| {
            let mut emu = Emulator::new();
            emu.run_stream(&bytes).expect("lenient");
            black_box(emu)
        })
    });
    g.finish();
}

criterion_group!(emulator, benches);
criterion_main!(emulator);
