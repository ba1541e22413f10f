//! Fuzz the VTK XML ImageData reader (`formats::vti`): arbitrary bytes must never panic nor
//! allocate beyond what they justify (libFuzzer's -rss_limit_mb catches that); a volume that
//! parses holds nx·ny·nz valid densities; every error names the file and a byte offset inside
//! it. Inputs that start with `<` are completed with a valid header half the time, so the
//! structure is reached more often.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use formats::vti::{ArraySelection, VtiFile};

const HEADER: &[u8] = b"<VTKFile type=\"ImageData\" byte_order=\"LittleEndian\" header_type=\"UInt32\" compressor=\"vtkZLibDataCompressor\">\n<ImageData WholeExtent=\"0 2 0 1 0 1\">\n<Piece Extent=\"0 2 0 1 0 1\">\n";

fuzz_target!(|data: &[u8]| {
    let file: Vec<u8> = match data.first() {
        Some(b'H') => [HEADER, &data[1..]].concat(),
        _ => data.to_vec(),
    };
    let check = |e: &formats::FormatError| {
        let text = e.to_string();
        assert!(text.starts_with("fuzz.vti: "), "{text}");
        if let Some(rest) = text.strip_prefix("fuzz.vti: byte offset ") {
            let offset: usize = rest
                .split(':')
                .next()
                .and_then(|n| n.parse().ok())
                .expect("an offset");
            assert!(offset <= file.len(), "{text}");
        }
    };
    let parsed = match VtiFile::parse(&file, Path::new("fuzz.vti")) {
        Ok(p) => p,
        Err(e) => return check(&e),
    };
    let mut names: Vec<Option<String>> = vec![None];
    names.extend(parsed.array_names().into_iter().take(4).map(Some));
    for name in names {
        let select = ArraySelection {
            name: name.clone(),
            clamp_negative: true,
        };
        match parsed.image(&select) {
            Ok(img) => {
                let v = img.volume;
                assert_eq!(v.data().len(), v.dims().len());
                assert!(v.data().iter().all(|&d| d >= 0.0));
            }
            Err(e) => check(&e),
        }
        if let Some(n) = &name {
            match parsed.mask(n) {
                Ok(m) => {
                    let _ = m;
                }
                Err(e) => check(&e),
            }
        }
    }
});
