//! Fuzz the check `send` applies to a stream (issue 23, `wire::stream_check`): any bytes give
//! counts that agree with the whole-buffer decoder, the first error is the one with the lowest
//! offset and lies inside the input, and the warning names exactly that offset.
#![no_main]

use libfuzzer_sys::fuzz_target;
use wire::check_stream;

fuzz_target!(|data: &[u8]| {
    let c = check_stream(data);
    let all = tek4115::decode(data);
    let errors: Vec<_> = all.iter().filter_map(|r| r.as_ref().err()).collect();
    assert_eq!(c.errors, errors.len());
    assert_eq!(c.commands + c.errors, all.len());
    match &c.first_error {
        None => {
            assert!(errors.is_empty());
            assert!(c.warning().is_none());
        }
        Some(first) => {
            assert!(first.offset <= data.len());
            assert_eq!(Some(first.offset), errors.iter().map(|e| e.offset).min());
            let w = c.warning().unwrap();
            assert!(w.contains(&format!("byte offset {}", first.offset)), "{w}");
        }
    }
});
