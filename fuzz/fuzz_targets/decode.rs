//! Fuzz the decoder: arbitrary bytes must never panic, offsets must be sane, the streaming
//! decoder must agree with the whole-buffer decoder for a chunking derived from the input,
//! transcripts must not panic, and the commands that decode must re-encode to a stream that
//! decodes to the same commands (the property test `roundtrip.rs`, unbounded).
#![no_main]

use libfuzzer_sys::fuzz_target;
use tek4115::{Command, Encoder, EncoderOptions, StreamDecoder, StreamMode, decode};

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

    // Re-encode what decoded and decode it again. Errors split the stream into runs: a run's
    // items were adjacent in the input, so only within a run is re-encoding faithful (an
    // `Unknown` that was cut short by the ESC of a command that then failed to decode would
    // otherwise meet different neighbours). Each run is closed with a PAGE so that a command
    // cut short by ESC stays cut short by ESC, as it was (at the end of input it would be an
    // error, which is the decoder's documented behaviour for truncated streams).
    // A run that starts inside vector or marker mode is re-opened with GS or FS (not compared).
    let mut mode = StreamMode::Alpha;
    let mut runs: Vec<(StreamMode, Vec<Command>)> = vec![(mode, Vec::new())];
    for r in whole {
        match r {
            Ok(d) => {
                mode = mode.after(&d.command);
                let (_, run) = runs.last_mut().expect("at least one run");
                if let (Command::AlphaText(t), Some(Command::AlphaText(prev))) =
                    (&d.command, run.last_mut())
                {
                    prev.extend_from_slice(t); // adjacent text runs merge on decoding
                    continue;
                }
                run.push(d.command);
            }
            Err(_) => runs.push((mode, Vec::new())),
        }
    }
    for (start_mode, mut cmds) in runs {
        cmds.push(Command::Page);
        let reopen = match start_mode {
            StreamMode::Alpha => None,
            StreamMode::Vector => Some(Command::EnterVectorMode),
            StreamMode::Marker => Some(Command::EnterMarkerMode),
        };
        let mut e = Encoder::new(Vec::new(), EncoderOptions::plain());
        for c in reopen.iter().chain(&cmds) {
            e.command(c).expect("decoded commands re-encode");
        }
        let again = e.finish().expect("finish");
        let mut back: Vec<Command> = Vec::new();
        for c in decode(&again)
            .into_iter()
            .map(|r| r.expect("re-encoded stream decodes").command)
            .skip(usize::from(reopen.is_some()))
        {
            if let (Command::AlphaText(t), Some(Command::AlphaText(prev))) = (&c, back.last_mut()) {
                prev.extend_from_slice(t);
                continue;
            }
            back.push(c);
        }
        assert_eq!(back, cmds);
    }
});
