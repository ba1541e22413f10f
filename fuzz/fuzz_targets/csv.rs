//! Fuzz the delimited-text reader (`interp::csv`): arbitrary text must never panic; a table that
//! parses must give samples or a grid, or an error naming the file, line and column (never a
//! position past the text); and a grid that reads back must write and re-read to the same bits.
#![no_main]

use interp::csv::{Table, grid_from_table, grid_to_csv};
use interp::{ColumnSpec, RowFilter};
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
    let table = match Table::parse(text, "fuzz.csv") {
        Ok(t) => t,
        Err(e) => return check(&e),
    };
    for row in &table.rows {
        assert!(row.fields.len() <= table.header.len().max(1));
    }
    let spec = ColumnSpec::default();
    let filters = [RowFilter::parse("x>=0").expect("a valid filter")];
    for f in [&[][..], &filters[..]] {
        if let Err(e) = table.samples(&spec, f) {
            check(&e);
        }
    }
    match grid_from_table(&table, &spec) {
        Ok(grid) => {
            let again = grid_from_table(
                &Table::parse(&grid_to_csv(&grid), "again.csv").expect("our CSV parses"),
                &spec,
            )
            .expect("our grid reads back");
            assert_eq!(again.x(), grid.x());
            assert_eq!(again.y(), grid.y());
            assert!(
                again
                    .values()
                    .iter()
                    .zip(grid.values())
                    .all(|(a, b)| a.to_bits() == b.to_bits())
            );
        }
        Err(e) => check(&e),
    }
});
