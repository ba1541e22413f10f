//! Fuzz the raw volume reader (`formats::raw`): the first four bytes choose the dimensions
//! (1–16 each), the sample type, byte order, sentinel and clamping, and whether the declared
//! length is the real one (else a file that shrinks under the reader); the rest is the file.
//! Reading every plane must never panic, and every error must name the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::io::Cursor;
use std::path::Path;
use formats::raw::{Endian, RawFormat, RawReader, SampleType};
use formats::{Dims, PlaneSource};

fuzz_target!(|data: &[u8]| {
    let Some((head, body)) = data.split_first_chunk::<4>() else {
        return;
    };
    let Ok(dims) = Dims::new(
        usize::from(head[0] % 16) + 1,
        usize::from(head[1] % 16) + 1,
        usize::from(head[2] % 16) + 1,
    ) else {
        return;
    };
    let format = RawFormat {
        sample: [SampleType::F32, SampleType::U8, SampleType::U16][usize::from(head[3] % 3)],
        endian: if head[3] & 4 == 0 {
            Endian::Little
        } else {
            Endian::Big
        },
        obstacle_sentinel: (head[3] & 8 != 0).then_some(255.0),
        clamp_negative: head[3] & 16 != 0,
    };
    // Claim the exact length the dimensions need (so the reader opens) when bit 5 is set: the
    // body may then be shorter, as if the file were truncated after it was opened.
    let declared = if head[3] & 32 != 0 {
        dims.len() as u64 * format.sample.size() as u64
    } else {
        body.len() as u64
    };
    let path = Path::new("fuzz.raw");
    let mut reader =
        match RawReader::with_length(Cursor::new(body), declared, path, dims, format) {
            Ok(r) => r,
            Err(e) => {
                assert!(e.to_string().starts_with("fuzz.raw: "), "{e}");
                return;
            }
        };
    let mut plane = vec![0.0f32; dims.plane_len()];
    for k in (0..dims.nz).rev() {
        match reader.read_plane(k, &mut plane) {
            Ok(()) => assert!(plane.iter().all(|&d| d >= 0.0), "{plane:?}"),
            Err(e) => assert!(e.to_string().starts_with("fuzz.raw: "), "{e}"),
        }
    }
});
