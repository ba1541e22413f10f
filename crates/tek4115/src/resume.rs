//! Resuming a stream part-way (`tunnelvis send --resume-from BYTE`, issue 11): where to start
//! again, and the **state prologue** that puts a terminal that lost its state back where the
//! skipped part had left it.
//!
//! * The restart point is the first byte of the command that holds `BYTE`, so the terminal
//!   never sees half a command (a byte in undecodable garbage: the next command); inside a
//!   panel (BEGIN PANEL BOUNDARY … END PANEL) it is the panel's BEGIN, because the vertices sent
//!   before the cut are part of the panel; inside a polyline drawn in a dashed line style it is
//!   the polyline's first command, so the dash pattern keeps its phase.
//! * The prologue is computed by decoding the skipped bytes ([`crate::decode`]) and running them
//!   through the emulator ([`crate::emulator::Emulator::line_state`]):
//!   1. every SET COLOR MODE, SET SURFACE COLOR MAP and SET BACKGROUND COLOR, in stream order
//!      (a colour map is read in the colour mode of its time, so all of them are kept);
//!   2. the last command of every other state-setting kind (SELECT CODE, SET WINDOW, SET
//!      SURFACE DEFINITIONS, line index/style, marker type, fill pattern, text index, graphtext
//!      size/rotation/precision/font, character path, writing mode, dialog area, flagging,
//!      BEGIN PIXEL OPERATIONS, SET PIXEL VIEWPORT, …), in the order they were sent;
//!   3. SET PIXEL BEAM POSITION where the beam had got to (a raster cut between two RUNLENGTH
//!      WRITEs continues on the same pixel), relative to the viewport (Q3);
//!   4. MOVE to the current graphics position, then GS (and a dark address at the position if
//!      the skipped part had already addressed since its GS) or FS to re-enter the stream mode.
//!
//!   PAGE and drawing commands are never in the prologue: it restores state, not pixels. A
//!   terminal whose screen survived (a line drop, a host crash) ends on exactly the screen of
//!   the whole stream; a blank one shows the rest of the picture drawn as it would have been.
//! * Remembered xy bytes (§2.4, Q9): the prologue's last address is the current position, which
//!   is what the skipped part's last address was whenever the stream relies on omission (inside
//!   vector runs). [`resume_point`] checks that the resumed stream decodes to the same commands
//!   as the original from the restart point and refuses otherwise.

use std::collections::HashMap;
use std::mem::discriminant;

use crate::emulator::{Emulator, EmulatorOptions};
use crate::{Command, Encoder, EncoderOptions, StreamMode, Xy};

/// Commands of the original compared with the resumed stream by the self-check.
const CHECKED_COMMANDS: usize = 4096;

/// Where to restart a stream and what to send first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ResumePoint {
    /// Byte offset of the first command to send again.
    pub start: usize,
    /// The state prologue (plain encoding: no omitted bytes, one command per element).
    pub prologue: Vec<u8>,
    /// Whole commands before `start` (what the terminal got before the cut).
    pub commands_before: usize,
}

/// Why a stream cannot be resumed where asked.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum ResumeError {
    /// The byte is past the end of the stream.
    #[error("--resume-from {byte}: the stream has only {len} bytes")]
    PastTheEnd {
        /// The byte asked for.
        byte: usize,
        /// The stream's length.
        len: usize,
    },
    /// The prologue does not reproduce the commands after the restart point (a stream that
    /// omits xy bytes relative to an address other than the current position).
    #[error(
        "cannot resume at byte {start}: after the state prologue, the command at byte {offset} \
         decodes differently (the stream omits address bytes remembered from before the cut); \
         resume from an earlier byte"
    )]
    Diverges {
        /// The restart point.
        start: usize,
        /// Offset (in the original) of the first command that differs.
        offset: usize,
    },
    /// The prologue could not be encoded (a decoded value the encoder refuses).
    #[error("cannot encode the state prologue: {0}")]
    Encode(String),
}

/// Is `c` a command whose every occurrence matters to the state (colour, read in the colour
/// mode of its time)?
fn is_colour_state(c: &Command) -> bool {
    matches!(
        c,
        Command::SetColorMode { .. }
            | Command::SetSurfaceColorMap { .. }
            | Command::SetBackgroundColor(..)
            | Command::SetDialogAreaColorMap(_)
    )
}

/// Is `c` a state-setting command of which only the last one matters?
fn is_last_wins_state(c: &Command) -> bool {
    use Command as C;
    matches!(
        c,
        C::SelectCode(_)
            | C::SetDialogAreaVisibility(_)
            | C::SetDialogAreaLines(_)
            | C::EnableDialogArea(_)
            | C::SetFlaggingMode(_)
            | C::SetQueueSize(_)
            | C::SetIgnoreDeletes(_)
            | C::SetEcho(_)
            | C::SetBorderVisibility(_)
            | C::SetFixupLevel(_)
            | C::SetGinCursorColor(..)
            | C::SetSurfaceDefinitions(_)
            | C::SetWindow { .. }
            | C::SetLineIndex(_)
            | C::SetLineStyle(_)
            | C::SetMarkerType(_)
            | C::SetFillPattern(_)
            | C::SetTextIndex(_)
            | C::SetGraphtextSize { .. }
            | C::SetGraphtextRotation(_)
            | C::SetGraphtextPrecision(_)
            | C::SetGraphtextFont(_)
            | C::SetCharacterPath(_)
            | C::SetGraphicsAreaWritingMode(_)
            | C::SetBackgroundIndices(..)
            | C::BeginPixelOperations { .. }
            | C::SetPixelViewport { .. }
            | C::Select4014LineStyle(_)
            | C::Select4014CharacterSize(_)
            | C::SetDialogAreaIndex { .. }
            | C::SetDialogAreaChars(_)
    )
}

/// The decoded commands of a stream with their byte ranges (decode errors left out: they are
/// garbage the terminal ignores too).
fn commands(bytes: &[u8]) -> Vec<(usize, usize, Command)> {
    crate::decoder::iter(bytes)
        .filter_map(Result::ok)
        .map(|d| (d.offset, d.offset + d.len, d.command))
        .collect()
}

/// Whole commands of `bytes` that end at or before `end`.
pub fn whole_commands_before(bytes: &[u8], end: usize) -> usize {
    crate::decoder::iter(bytes)
        .filter_map(Result::ok)
        .take_while(|d| d.offset + d.len <= end)
        .count()
}

/// If `cmds[cut]` continues a connected polyline drawn in a dashed line style, the index of the
/// command that started that polyline (MOVE, GS, …): the dash pattern runs on across the joints
/// and restarts at a move (`emulator::vector`), so resuming mid-polyline after the prologue's
/// MOVE would shift the dashes. Re-drawing the polyline's first segments repaints the same
/// pixels.
fn dashed_polyline_start(cmds: &[(usize, usize, Command)], cut: usize) -> Option<usize> {
    let mut style = 0;
    let mut mode = StreamMode::Alpha;
    let mut dark = false;
    let mut pen_start = None;
    for (i, (_, _, c)) in cmds[..cut].iter().enumerate() {
        match c {
            Command::SetLineStyle(s) => style = *s,
            Command::EnterVectorMode => {
                dark = true;
                pen_start = Some(i);
            }
            Command::VectorAddress(_) if mode == StreamMode::Vector => dark = false,
            Command::VectorAddress(_)
            | Command::Move(_)
            | Command::DrawMarker(_)
            | Command::GraphicText(_)
            | Command::AlphaText(_)
            | Command::Page
            | Command::EndPanel => pen_start = Some(i),
            _ => {}
        }
        mode = mode.after(c);
    }
    let continues = match cmds.get(cut).map(|c| &c.2) {
        Some(Command::Draw(_)) => true,
        Some(Command::VectorAddress(_)) => mode == StreamMode::Vector && !dark,
        _ => false,
    };
    (continues && style != 0).then_some(pen_start).flatten()
}

/// Where to restart `bytes` so that the command holding byte `byte` is sent whole, and the
/// prologue that restores the state the skipped part set up (module docs).
pub fn resume_point(bytes: &[u8], byte: usize) -> Result<ResumePoint, ResumeError> {
    if byte >= bytes.len() {
        return Err(ResumeError::PastTheEnd {
            byte,
            len: bytes.len(),
        });
    }
    let cmds = commands(bytes);
    // The first command that is not complete at `byte` (it holds it, or starts after it).
    let mut cut = cmds.partition_point(|(_, end, _)| *end <= byte);
    // Inside an open panel: back to its BEGIN PANEL BOUNDARY.
    let mut open_panel = None;
    for (i, (_, _, c)) in cmds[..cut].iter().enumerate() {
        match c {
            Command::BeginPanelBoundary { .. } if open_panel.is_none() => open_panel = Some(i),
            Command::EndPanel | Command::Page | Command::Cancel => open_panel = None,
            _ => {}
        }
    }
    if let Some(i) = open_panel {
        cut = i;
    } else if let Some(i) = dashed_polyline_start(&cmds, cut) {
        cut = i;
    }
    let start = cmds.get(cut).map_or(bytes.len(), |(s, _, _)| *s);

    let mut emu = Emulator::with_options(EmulatorOptions::default());
    let mut last_of_kind: HashMap<std::mem::Discriminant<Command>, usize> = HashMap::new();
    let mut keep = Vec::new();
    for (i, (_, _, c)) in cmds[..cut].iter().enumerate() {
        // Lenient emulation never fails.
        let _ = emu.execute(c);
        if is_colour_state(c) {
            keep.push(i);
        } else if is_last_wins_state(c) {
            last_of_kind.insert(discriminant(c), i);
        }
    }
    keep.extend(last_of_kind.into_values());
    keep.sort_unstable();
    let state = emu.line_state();

    let mut prologue_cmds: Vec<Command> = keep.iter().map(|&i| cmds[i].2.clone()).collect();
    let v = state.pixel.viewport;
    if (state.pixel.beam_x, state.pixel.beam_y) != (v.left, v.top) {
        let rel = |d: i64| u16::try_from(d.clamp(0, i64::from(Xy::MAX))).unwrap_or(0);
        prologue_cmds.push(Command::SetPixelBeamPosition(Xy::new(
            rel(state.pixel.beam_x - v.left),
            rel(state.pixel.beam_y - v.bottom),
        )));
    }
    if cut > 0 {
        prologue_cmds.push(Command::Move(state.position));
    }
    match state.mode {
        StreamMode::Alpha => {}
        StreamMode::Vector => {
            prologue_cmds.push(Command::EnterVectorMode);
            if !state.next_address_is_move {
                prologue_cmds.push(Command::VectorAddress(state.position));
            }
        }
        StreamMode::Marker => prologue_cmds.push(Command::EnterMarkerMode),
        StreamMode::Incremental => {
            prologue_cmds.push(Command::EnterIncrementalPlotMode);
            if state.pen_down {
                prologue_cmds.push(Command::IncrementalPlot(b'P'));
            }
        }
    }
    let mut enc = Encoder::new(Vec::new(), EncoderOptions::plain());
    for c in &prologue_cmds {
        enc.command(c)
            .map_err(|e| ResumeError::Encode(e.to_string()))?;
    }
    let prologue = enc
        .finish()
        .map_err(|e| ResumeError::Encode(e.to_string()))?;

    // Self-check: the resumed stream decodes, after the prologue, to the original's commands.
    let mut resumed = prologue.clone();
    resumed.extend_from_slice(&bytes[start..]);
    let again = commands(&resumed);
    let after_prologue = again
        .iter()
        .skip_while(|(s, _, _)| *s < prologue.len())
        .take(CHECKED_COMMANDS);
    for ((s, _, c), (orig_s, _, orig_c)) in after_prologue.zip(&cmds[cut..]) {
        if c != orig_c || s - prologue.len() + start != *orig_s {
            return Err(ResumeError::Diverges {
                start,
                offset: *orig_s,
            });
        }
    }
    Ok(ResumePoint {
        start,
        prologue,
        commands_before: cut,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{EncoderOptions, Xy};

    fn stream(opts: EncoderOptions) -> Vec<u8> {
        let mut e = Encoder::new(Vec::new(), opts);
        e.command(&Command::SelectCode(0)).unwrap();
        e.command(&Command::SetColorMode {
            coordinates: 1,
            overlay: 1,
            grey: 1,
        })
        .unwrap();
        e.command(&Command::SetSurfaceColorMap {
            surface: 1,
            entries: vec![crate::ColorMapEntry {
                index: 5,
                c1: 100,
                c2: 50,
                c3: 0,
            }],
        })
        .unwrap();
        e.command(&Command::SetLineIndex(5)).unwrap();
        e.polyline(&[Xy::new(100, 100), Xy::new(2000, 100), Xy::new(2000, 3000)])
            .unwrap();
        e.command(&Command::SetLineIndex(3)).unwrap();
        e.polyline(&[Xy::new(10, 3000), Xy::new(4000, 20), Xy::new(30, 30)])
            .unwrap();
        e.command(&Command::BeginPixelOperations {
            surface: -1,
            alu_mode: 11,
            bits_per_pixel: 8,
        })
        .unwrap();
        e.command(&Command::SetPixelViewport {
            first: Xy::new(100, 600),
            second: Xy::new(139, 591),
        })
        .unwrap();
        for row in 0..10i16 {
            e.command(&Command::RunlengthWrite(vec![20 * 256 + row, 20 * 256 + 5]))
                .unwrap();
        }
        e.command(&Command::SetFillPattern(-2)).unwrap();
        e.command(&Command::BeginPanelBoundary {
            start: Xy::new(500, 500),
            draw_boundary: 1,
        })
        .unwrap();
        e.command(&Command::Draw(Xy::new(900, 500))).unwrap();
        e.command(&Command::Draw(Xy::new(700, 900))).unwrap();
        e.command(&Command::EndPanel).unwrap();
        e.finish().unwrap()
    }

    /// A terminal that drew `bytes[..start]`, lost its state but kept its screen, then got the
    /// prologue and the rest, shows the whole stream's screen. Modelled without a way to reset
    /// an emulator's state: the fresh emulator's drawing (non-zero indices) over the kept one's
    /// screen, compared by colour-map index, with the final colour maps equal.
    fn resumes_to_the_full_screen(bytes: &[u8], full: &Emulator, r: &ResumePoint) -> bool {
        let mut kept = Emulator::new();
        kept.run_stream(&bytes[..r.start]).unwrap();
        let mut fresh = Emulator::new();
        let mut resumed = r.prologue.clone();
        resumed.extend_from_slice(&bytes[r.start..]);
        fresh.run_stream(&resumed).unwrap();
        fresh.palette() == full.palette()
            && kept
                .screen_indices()
                .iter()
                .zip(fresh.screen_indices())
                .map(|(&k, &f)| if f != 0 { f } else { k })
                .eq(full.screen_indices().iter().copied())
    }

    #[test]
    fn every_cut_point_resumes_to_the_same_screen_on_a_kept_screen() {
        for opts in [EncoderOptions::plain(), EncoderOptions::compact()] {
            let bytes = stream(opts);
            let mut full = Emulator::new();
            full.run_stream(&bytes).unwrap();
            for byte in 0..bytes.len() {
                let r = resume_point(&bytes, byte).unwrap();
                assert!(r.start <= byte);
                assert!(
                    resumes_to_the_full_screen(&bytes, &full, &r),
                    "cut at byte {byte} (restart {})",
                    r.start
                );
            }
        }
    }

    /// gnuplot omits xy bytes everywhere (XyOmission::Always): cuts resume or are refused, never
    /// resume wrongly.
    #[test]
    fn a_foreign_stream_resumes_exactly_or_is_refused() {
        let bytes = std::fs::read(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/emulator/gnuplot-demo.tek"
        ))
        .unwrap();
        let mut full = Emulator::new();
        full.run_stream(&bytes).unwrap();
        let (mut resumed, mut refused) = (0, 0);
        for byte in (0..bytes.len()).step_by(13) {
            match resume_point(&bytes, byte) {
                Ok(r) => {
                    assert!(
                        resumes_to_the_full_screen(&bytes, &full, &r),
                        "cut at byte {byte}"
                    );
                    resumed += 1;
                }
                Err(ResumeError::Diverges { .. }) => refused += 1,
                Err(e) => panic!("cut at byte {byte}: {e}"),
            }
        }
        assert!(
            resumed > 10 * refused,
            "{resumed} resumed, {refused} refused"
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Arbitrary bytes never panic (a byte in undecodable garbage restarts at the next
        /// command, possibly after it).
        #[test]
        fn arbitrary_bytes_never_panic(
            bytes in proptest::collection::vec(proptest::prelude::any::<u8>(), 1..400),
            cut in 0usize..400,
        ) {
            let cut = cut % bytes.len();
            if let Ok(r) = resume_point(&bytes, cut) {
                proptest::prop_assert!(r.start <= bytes.len());
            }
        }
    }

    #[test]
    fn restart_is_the_start_of_the_command_holding_the_byte() {
        let bytes = stream(EncoderOptions::plain());
        let cmds = commands(&bytes);
        let (s, e, _) = &cmds[3];
        for b in *s..*e {
            assert_eq!(resume_point(&bytes, b).unwrap().start, *s);
            assert_eq!(resume_point(&bytes, b).unwrap().commands_before, 3);
        }
        assert_eq!(resume_point(&bytes, 0).unwrap().prologue, b"");
        assert!(matches!(
            resume_point(&bytes, bytes.len()),
            Err(ResumeError::PastTheEnd { .. })
        ));
    }

    #[test]
    fn a_cut_inside_a_panel_restarts_at_its_begin() {
        let bytes = stream(EncoderOptions::plain());
        let cmds = commands(&bytes);
        let begin = cmds
            .iter()
            .position(|c| matches!(c.2, Command::BeginPanelBoundary { .. }))
            .unwrap();
        let inside = cmds[begin + 2].0;
        assert_eq!(resume_point(&bytes, inside).unwrap().start, cmds[begin].0);
    }

    #[test]
    fn a_cut_in_a_raster_restores_viewport_and_beam() {
        let bytes = stream(EncoderOptions::plain());
        let cmds = commands(&bytes);
        let third_row = cmds
            .iter()
            .filter(|c| matches!(c.2, Command::RunlengthWrite(_)))
            .nth(3)
            .unwrap()
            .0;
        let r = resume_point(&bytes, third_row).unwrap();
        let pro: Vec<Command> = crate::decode(&r.prologue)
            .into_iter()
            .map(|d| d.unwrap().command)
            .collect();
        assert!(pro.contains(&Command::SetPixelViewport {
            first: Xy::new(100, 600),
            second: Xy::new(139, 591),
        }));
        // three rows of 40 pixels done: beam on the fourth row from the top (top row 600)
        assert!(pro.contains(&Command::SetPixelBeamPosition(Xy::new(0, 600 - 591 - 3))));
        assert!(pro.contains(&Command::SetLineIndex(3)));
        assert!(!pro.contains(&Command::SetLineIndex(5)));
        assert!(!pro.contains(&Command::Page));
    }

    #[test]
    fn whole_commands_are_counted_by_their_end() {
        let bytes = stream(EncoderOptions::plain());
        let cmds = commands(&bytes);
        assert_eq!(whole_commands_before(&bytes, 0), 0);
        assert_eq!(whole_commands_before(&bytes, cmds[2].1), 3);
        assert_eq!(whole_commands_before(&bytes, cmds[2].1 - 1), 2);
        assert_eq!(whole_commands_before(&bytes, bytes.len()), cmds.len());
    }
}
