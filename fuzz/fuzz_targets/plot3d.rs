//! Fuzz the PLOT3D readers: arbitrary bytes as grid, solution and function files with every
//! layout tried by detection. A successful read never holds more values than the bytes allow.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use formats::plot3d::{LayoutHints, parse_function, parse_grid, parse_solution};

fuzz_target!(|bytes: &[u8]| {
    let path = Path::new("<fuzz>");
    let hints = LayoutHints::default();
    if let Ok(f) = parse_grid(bytes, path, &hints) {
        let values: usize = f.blocks.iter().map(|b| b.x.len() + b.y.len()).sum();
        assert!(values * 4 <= bytes.len());
    }
    if let Ok(f) = parse_solution(bytes, path, &hints) {
        let values: usize = f.blocks.iter().flat_map(|b| b.q.iter().map(Vec::len)).sum();
        assert!(values * 4 <= bytes.len());
    }
    let _ = parse_function(bytes, path, &hints);
});
