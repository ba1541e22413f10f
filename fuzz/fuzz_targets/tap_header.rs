//! Fuzz the header of tap and grid files (`interp::csv`): any text must never panic; the two
//! readers ([`Table`] and [`GridText`]) agree on the header, and on the grid (the same values
//! or both an error); the names are distinct ignoring case, never more than the text has bytes
//! (no allocation beyond what the input holds), and errors point inside the text. A header
//! of many columns must be read in one pass (the repeated-name check used to be quadratic).
#![no_main]

use std::collections::HashSet;

use interp::ColumnSpec;
use interp::csv::{GridText, Table, grid_from_table};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let lines = text.lines().count().max(1);
    let check = |e: &interp::Error| {
        if let interp::Error::Parse { line, column, .. } = e {
            assert!(*line >= 1 && *line <= lines + 1 && *column >= 1, "{e}");
        }
        let _ = e.to_string();
    };
    let (table, fast) = (Table::parse(text, "taps.csv"), GridText::parse(text, "taps.csv"));
    let fast = match (&table, fast) {
        (Ok(t), Ok(f)) => {
            assert_eq!(t.header, f.header);
            f
        }
        (Err(a), Err(b)) => {
            // a header error: the same one
            assert_eq!(a.to_string(), b.to_string());
            check(a);
            return;
        }
        (Err(e), Ok(f)) => {
            // a data line the table refused: the grid reader must refuse the file too
            check(e);
            match f.grid(&ColumnSpec::default()) {
                Err(g) => check(&g),
                Ok(_) => panic!("the table refused the file ({e}) but the grid reader read it"),
            }
            return;
        }
        (Ok(_), Err(e)) => panic!("the header reader refused what the table read: {e}"),
    };
    // every name takes at least one byte of its line or a separator: bounded by the text
    assert!(fast.header.len() <= text.len() + 1, "{} names", fast.header.len());
    let mut seen = HashSet::new();
    for h in &fast.header {
        assert!(seen.insert(h.trim().to_ascii_lowercase()), "repeated {h:?}");
    }
    let spec = ColumnSpec::default();
    let table = table.expect("checked above");
    match (grid_from_table(&table, &spec), fast.grid(&spec)) {
        (Ok(a), Ok(b)) => {
            assert_eq!((a.x(), a.y()), (b.x(), b.y()));
            assert!(a.values().iter().zip(b.values()).all(|(p, q)| p.to_bits() == q.to_bits()));
        }
        (Err(a), Err(b)) => {
            check(&a);
            check(&b);
        }
        (a, b) => panic!("table {a:?} but grid text {b:?}"),
    }
});
