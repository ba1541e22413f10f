//! Fuzz the Tecplot ASCII reader (`interp::tecplot`): arbitrary text must never panic nor
//! allocate past its limits (`n*value` repeats included: at most `tecplot::MAX_NUMBERS`
//! numbers); a file that parses has zones whose rows have one value per variable, and
//! `samples` gives points or an error naming the file.
#![no_main]

use interp::tecplot::{MAX_NUMBERS, TecplotData};
use interp::{ColumnSpec, RowFilter};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let parsed = match TecplotData::parse(text, "fuzz.tec") {
        Ok(d) => d,
        Err(e) => {
            let _ = e.to_string();
            return;
        }
    };
    let mut numbers = 0;
    for zone in &parsed.zones {
        assert_eq!(zone.rows.len(), zone.lines.len());
        for row in &zone.rows {
            assert_eq!(row.len(), parsed.variables.len());
            numbers += row.len();
        }
    }
    assert!(numbers <= MAX_NUMBERS);
    let spec = ColumnSpec::default();
    let filters = [RowFilter::parse("zone<=2").expect("a valid filter")];
    for f in [&[][..], &filters[..]] {
        match parsed.samples(&spec, f) {
            Ok(s) => assert!(s.len() <= numbers),
            Err(e) => {
                let _ = e.to_string();
            }
        }
    }
});
