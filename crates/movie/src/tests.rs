//! Parts joined are the movie one encoder writes for the whole sequence, byte for byte (the
//! gif and png crates' own writers are the oracle); a damaged part is an error naming it.

use std::path::{Path, PathBuf};

use crate::apng::{ApngJoin, apng_part, join_apng};
use crate::gif::{GifJoin, gif_delay, gif_part, join_gif};
use crate::{GreyFrame, MovieJoin, MovieKind, TekTally};

fn frames(n: usize) -> Vec<GreyFrame> {
    (0..n)
        .map(|f| {
            let levels: Vec<u8> = (0..15).map(|i| ((i * 37 + f * 91) % 256) as u8).collect();
            GreyFrame::zoomed(5, 3, &levels, 2)
        })
        .collect()
}

/// The whole GIF as one gif encoder writes it.
fn whole_gif(frames: &[GreyFrame], fps: u16) -> Vec<u8> {
    let palette: Vec<u8> = (0..=255u8).flat_map(|g| [g, g, g]).collect();
    let mut out = Vec::new();
    {
        let (w, h) = (frames[0].width as u16, frames[0].height as u16);
        let mut e = gif::Encoder::new(&mut out, w, h, &palette).unwrap();
        e.set_repeat(gif::Repeat::Infinite).unwrap();
        for (n, f) in frames.iter().enumerate() {
            e.write_frame(&gif::Frame {
                delay: gif_delay(n, fps),
                width: w,
                height: h,
                buffer: std::borrow::Cow::Borrowed(&f.pixels),
                ..Default::default()
            })
            .unwrap();
        }
    }
    out
}

/// The whole APNG as one png writer writes it.
fn whole_apng(frames: &[GreyFrame], fps: u16) -> Vec<u8> {
    let mut out = Vec::new();
    let mut e = png::Encoder::new(&mut out, frames[0].width as u32, frames[0].height as u32);
    e.set_color(png::ColorType::Grayscale);
    e.set_depth(png::BitDepth::Eight);
    e.set_animated(frames.len() as u32, 0).unwrap();
    e.set_frame_delay(1, fps).unwrap();
    let mut w = e.write_header().unwrap();
    for f in frames {
        w.write_image_data(&f.pixels).unwrap();
    }
    w.finish().unwrap();
    out
}

#[test]
fn one_frame_parts_join_to_the_whole_gif_and_apng() {
    let path = Path::new("m");
    for fps in [16, 7] {
        let frames = frames(5);
        let mut gif_out = Vec::new();
        let mut gif = GifJoin::default();
        let mut apng_out = Vec::new();
        let mut apng = ApngJoin::new(5);
        for (n, f) in frames.iter().enumerate() {
            gif.push("part", &gif_part(n, fps, f, path).unwrap(), &mut gif_out)
                .unwrap();
            apng.push("part", &apng_part(fps, f, path).unwrap(), &mut apng_out)
                .unwrap();
        }
        gif.finish(&mut gif_out).unwrap();
        apng.finish(&mut apng_out).unwrap();
        assert!(gif_out == whole_gif(&frames, fps), "GIF at {fps} frames/s");
        assert!(
            apng_out == whole_apng(&frames, fps),
            "APNG at {fps} frames/s"
        );
    }
}

#[test]
fn multi_frame_part_files_assemble_to_the_whole_movie() {
    let frames = frames(5);
    let names: Vec<PathBuf> = ["a", "b"].iter().map(PathBuf::from).collect();
    // parts 0..2 and 2..5, each as its own run would write it
    let gif_parts = vec![
        join_frames_gif(&frames, 0..2),
        join_frames_gif(&frames, 2..5),
    ];
    assert_eq!(
        join_gif(&names, &gif_parts).unwrap(),
        whole_gif(&frames, 16)
    );
    let apng_parts = vec![whole_apng(&frames[..2], 16), whole_apng(&frames[2..], 16)];
    assert_eq!(
        join_apng(&names, &apng_parts).unwrap(),
        whole_apng(&frames, 16)
    );
    let kind = MovieKind::Apng;
    assert_eq!(
        crate::join::assemble(&kind, &names, &apng_parts).unwrap(),
        whole_apng(&frames, 16)
    );
    let tek = crate::join::assemble(
        &MovieKind::Tek,
        &names,
        &[b"\x1b\x0cA".to_vec(), b"B".to_vec()],
    )
    .unwrap();
    assert_eq!(tek, b"\x1b\x0cAB");
}

/// Frames `range` of the movie as one GIF part (the delays those of the whole movie).
fn join_frames_gif(frames: &[GreyFrame], range: std::ops::Range<usize>) -> Vec<u8> {
    let mut out = Vec::new();
    let mut join = GifJoin::default();
    for n in range {
        join.push(
            "f",
            &gif_part(n, 16, &frames[n], Path::new("m")).unwrap(),
            &mut out,
        )
        .unwrap();
    }
    join.finish(&mut out).unwrap();
    out
}

#[test]
fn gif_delays_keep_the_mean_rate_exact() {
    for fps in [1u16, 3, 7, 16, 24, 30, 60, 100] {
        let total: u64 = (0..97).map(|n| u64::from(gif_delay(n, fps))).sum();
        assert_eq!(
            total,
            (100.0 * 97.0 / f64::from(fps)).round() as u64,
            "{fps}"
        );
    }
    assert_eq!(gif_delay(0, 16), 6);
    assert_eq!(gif_delay(1, 16), 7);
}

#[test]
fn damaged_or_mismatched_parts_are_errors_that_name_them() {
    let frames = frames(2);
    let path = Path::new("m");
    let gif = gif_part(0, 16, &frames[0], path).unwrap();
    let mut out = Vec::new();
    let cut = GifJoin::default()
        .push("p.gif", &gif[..gif.len() - 1], &mut out)
        .unwrap_err()
        .to_string();
    assert!(
        cut.starts_with("p.gif: byte offset ") && cut.contains("cut short"),
        "{cut}"
    );
    let e = GifJoin::default()
        .push("x.gif", b"PNG..........", &mut out)
        .unwrap_err()
        .to_string();
    assert_eq!(e, "x.gif: not a GIF (expected GIF89a at byte 0)");
    let other = gif_part(1, 16, &GreyFrame::zoomed(1, 1, &[3], 1), path).unwrap();
    let mut join = GifJoin::default();
    join.push("a", &gif, &mut out).unwrap();
    let e = join.push("b", &other, &mut out).unwrap_err().to_string();
    assert!(e.starts_with("b: its GIF header"), "{e}");

    let apng = apng_part(16, &frames[0], path).unwrap();
    let mut bad = apng.clone();
    let last = bad.len() - 13; // inside the chunk before IEND
    bad[last] ^= 0xFF;
    let e = ApngJoin::new(1)
        .push("q.png", &bad, &mut Vec::new())
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("q.png: byte offset ") && e.contains("CRC mismatch"),
        "{e}"
    );
    let mut join = ApngJoin::new(2);
    join.push("one", &apng, &mut Vec::new()).unwrap();
    let e = join.finish(&mut Vec::new()).unwrap_err().to_string();
    assert_eq!(e, "the parts hold 1 frames but their acTL chunks count 2");
}

#[test]
fn tek_parts_concatenate_and_count() {
    let mut join = MovieJoin::new(&MovieKind::Tek, 2).unwrap();
    let mut out = Vec::new();
    join.push("0", b"\x1b\x0cone", 3, &mut out).unwrap();
    join.push("1", b"\x1b\x0ctwo!", 4, &mut out).unwrap();
    assert_eq!(
        join.finish(&mut out).unwrap(),
        Some(TekTally {
            bytes: 11,
            commands: 7
        })
    );
    assert_eq!(out, b"\x1b\x0cone\x1b\x0ctwo!");
    assert!(MovieJoin::new(&MovieKind::Pngs(("f".into(), 3, ".png".into())), 2).is_none());
}

#[test]
fn palette_frames_keep_their_indices_and_colours_in_gif_and_apng() {
    let path = Path::new("m");
    let palette: Vec<[u8; 3]> = (0..=255u8).map(|i| [i, 255 - i, i / 2]).collect();
    let frames: Vec<GreyFrame> = frames(3)
        .into_iter()
        .map(|f| f.with_palette(&palette))
        .collect();
    // GIF: the joined parts decode to the frames' indices under the palette
    let parts: Vec<Vec<u8>> = frames
        .iter()
        .enumerate()
        .map(|(n, f)| gif_part(n, 10, f, path).unwrap())
        .collect();
    let names: Vec<PathBuf> = (0..3).map(|n| PathBuf::from(format!("{n}"))).collect();
    let gif = join_gif(&names, &parts).unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::Indexed);
    let mut d = options.read_info(gif.as_slice()).unwrap();
    assert_eq!(d.global_palette().unwrap(), palette.concat().as_slice());
    for f in &frames {
        let got = d.read_next_frame().unwrap().unwrap();
        assert_eq!(&got.buffer[..], &f.pixels[..]);
    }
    // APNG: an indexed PNG with the palette; every frame's pixels are its indices
    let parts: Vec<Vec<u8>> = frames
        .iter()
        .map(|f| apng_part(10, f, path).unwrap())
        .collect();
    let apng = join_apng(&names, &parts).unwrap();
    let mut reader = png::Decoder::new(std::io::Cursor::new(apng))
        .read_info()
        .unwrap();
    assert_eq!(reader.info().color_type, png::ColorType::Indexed);
    assert_eq!(
        reader.info().palette.as_deref().unwrap(),
        palette.concat().as_slice()
    );
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    for f in &frames {
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(&buf[..info.buffer_size()], &f.pixels[..]);
    }
}
