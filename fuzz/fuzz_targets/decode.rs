//! Fuzz the decoder in both grammars (strict and lenient): arbitrary bytes must never panic,
//! offsets must be sane, the streaming decoder must agree with the whole-buffer decoder for a
//! chunking derived from the input, transcripts must not panic, the lenient grammar must report
//! only warnings, and the commands that decode must re-encode to a stream that decodes to the
//! same commands (the property test `roundtrip.rs`, unbounded).
#![no_main]

use libfuzzer_sys::fuzz_target;
use tek4115::{
    Command, Encoder, EncoderOptions, Grammar, StreamDecoder, StreamMode, decode_with,
    write_transcript_with,
};

fuzz_target!(|data: &[u8]| {
    for grammar in [Grammar::Strict, Grammar::Lenient] {
        check(data, grammar);
    }
});

fn check(data: &[u8], grammar: Grammar) {
    let whole = decode_with(data, grammar);
    let mut end = 0;
    for r in &whole {
        match r {
            Ok(d) => {
                assert!(d.offset >= end && d.len > 0 && d.offset + d.len <= data.len());
                end = d.offset + d.len;
            }
            Err(e) => {
                assert!(e.offset <= data.len());
                assert_eq!(e.is_warning(), grammar == Grammar::Lenient);
                let _ = e.to_string();
            }
        }
    }

    // chunk sizes from the first byte
    let step = usize::from(data.first().copied().unwrap_or(1) % 17) + 1;
    let mut s = StreamDecoder::with_grammar(grammar);
    let mut got = Vec::new();
    for c in data.chunks(step) {
        s.push(c);
        got.extend(s.by_ref());
    }
    s.finish();
    got.extend(s.by_ref());
    assert_eq!(got, whole);

    let _ = write_transcript_with(data, tek4115::TranscriptOptions::default(), grammar, Vec::new());

    // Re-encode what decoded and decode it again. Errors split the stream into runs: a run's
    // items were adjacent in the input, so only within a run is re-encoding faithful (an
    // `Unknown` that was cut short by the ESC of a command that then failed to decode would
    // otherwise meet different neighbours). Each run is closed with a PAGE so that a command
    // cut short by ESC stays cut short by ESC, as it was (at the end of input it would be an
    // error, which is the decoder's documented behaviour for truncated streams).
    // A run that starts inside vector, marker or incremental plot mode is re-opened with GS, FS
    // or RS (not compared). Lenient warnings split runs too: an ANSI sequence cut short by the
    // byte a warning is about would meet a different neighbour. Re-decoding in the lenient grammar
    // can warn again (a sequence cut short by the closing PAGE's ESC); those are skipped.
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
            StreamMode::Incremental => Some(Command::EnterIncrementalPlotMode),
        };
        let mut e = Encoder::new(Vec::new(), EncoderOptions::plain());
        for c in reopen.iter().chain(&cmds) {
            e.command(c).expect("decoded commands re-encode");
        }
        let again = e.finish().expect("finish");
        let mut back: Vec<Command> = Vec::new();
        for c in decode_with(&again, grammar)
            .into_iter()
            .filter_map(|r| match r {
                Ok(d) => Some(d.command),
                Err(w) if w.is_warning() => None,
                Err(e) => panic!("re-encoded stream does not decode: {e}"),
            })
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
}
