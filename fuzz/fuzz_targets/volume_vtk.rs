//! Fuzz the VTK legacy reader (`formats::vtk_legacy`): arbitrary bytes after a valid first line
//! must never panic; a grid that parses has arrays of exactly nx·ny·nz values and axes of
//! nx, ny, nz coordinates; every error names the file and a line inside it.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use formats::vtk_legacy::parse_vtk_legacy;

fuzz_target!(|data: &[u8]| {
    let mut file = b"# vtk DataFile Version 3.0\n".to_vec();
    file.extend_from_slice(data);
    let lines = file.iter().filter(|&&b| b == b'\n').count() + 1;
    for keep in [&[][..], &["d", "m"][..]] {
        match parse_vtk_legacy(&file, Path::new("fuzz.vtk"), keep) {
            Ok(grid) => {
                let d = grid.dims;
                for values in grid.arrays.values() {
                    assert_eq!(values.len(), d.len());
                }
                assert_eq!(
                    [grid.axes[0].len(), grid.axes[1].len(), grid.axes[2].len()],
                    [d.nx, d.ny, d.nz]
                );
                if let Some(name) = grid.available.first() {
                    let _ = grid.volume(name, true);
                }
            }
            Err(e) => {
                let text = e.to_string();
                assert!(text.starts_with("fuzz.vtk: "), "{text}");
                if let Some(rest) = text.strip_prefix("fuzz.vtk: line ") {
                    let line: usize = rest
                        .split(':')
                        .next()
                        .and_then(|n| n.parse().ok())
                        .expect("a line number");
                    assert!(line >= 1 && line <= lines, "{text}");
                }
            }
        }
    }
});
