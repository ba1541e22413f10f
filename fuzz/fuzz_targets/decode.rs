//! Fuzz the decoder: arbitrary bytes must never panic, offsets must be sane, the streaming
//! decoder must agree with the whole-buffer decoder for a chunking derived from the input,
//! transcripts must not panic, and the commands that decode must re-encode to a stream that
//! decodes to the same commands (the property test `roundtrip.rs`, unbounded).
#![no_main]

use libfuzzer_sys::fuzz_target;
use tek4115::{Command, Encoder, EncoderOptions, StreamDecoder, decode};

fuzz_target!(|data: &[u8]| {
    let whole = decode(data);
    let mut end = 0;
    for r in &whole {
        match r {
            Ok(d) => {
                assert!(d.offset >= end && d.len > 0 && d.offset + d.len <= data.len());
                end = d.offset + d.len;
            }
            Err(e) => {
                assert!(e.offset <= data.len());
                let _ = e.to_string();
            }
        }
    }

    // chunk sizes from the first byte
    let step = usize::from(data.first().copied().unwrap_or(1) % 17) + 1;
    let mut s = StreamDecoder::new();
    let mut got = Vec::new();
    for c in data.chunks(step) {
        s.push(c);
        got.extend(s.by_ref());
    }
    s.finish();
    got.extend(s.by_ref());
    assert_eq!(got, whole);

    let _ = tek4115::transcript(data, tek4115::TranscriptOptions::default());

    // re-encode what decoded (adjacent text runs merge on decoding)
    let mut cmds: Vec<Command> = Vec::new();
    for c in whole.into_iter().filter_map(|r| r.ok()).map(|d| d.command) {
        if let (Command::AlphaText(t), Some(Command::AlphaText(prev))) = (&c, cmds.last_mut()) {
            prev.extend_from_slice(t);
            continue;
        }
        cmds.push(c);
    }
    let mut e = Encoder::new(Vec::new(), EncoderOptions::plain());
    for c in &cmds {
        e.command(c).expect("decoded commands re-encode");
    }
    let again = e.finish().expect("finish");
    let mut back: Vec<Command> = Vec::new();
    for c in decode(&again)
        .into_iter()
        .map(|r| r.expect("re-encoded stream decodes").command)
    {
        if let (Command::AlphaText(t), Some(Command::AlphaText(prev))) = (&c, back.last_mut()) {
            prev.extend_from_slice(t);
            continue;
        }
        back.push(c);
    }
    assert_eq!(back, cmds);
});
