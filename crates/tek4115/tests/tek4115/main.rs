//! The tek4115 crate's one integration-test binary (`cargo test -p tek4115 --test tek4115`):
//! each module is one former test file, and `common` holds the helpers they share.
//!
//! | module | what it proves |
//! |---|---|
//! | `roundtrip` | decode(encode(cmds)) == cmds, arbitrary bytes, streaming == whole buffer |
//! | `scene_encoding` | arbitrary scenes encode to streams that decode cleanly |
//! | `gnuplot_interop` | gnuplot's `tek410x` streams decode to what gnuplot meant |
//! | `transcript_snapshots` | insta snapshots of the transcripts of our streams and gnuplot's |
//! | `emulator_golden` | the emulator's pixels against small golden PNGs |
//! | `emulator_scene` | our own streams emulate to the direct scene render |
//! | `emulator_pixels` | issue 25's commands (4014, dialog area, segments, views, fill patterns, lenient readings) against pixels worked out by hand |
//! | `emulator_props` | the emulator never panics and is chunking-independent |
//! | `emulator_gnuplot` | gnuplot's `tek410x` lines land where its `png` terminal draws them |
//! | `real_streams` | streams of gnuplot, plotutils and Kermit against their programs' pictures and a VT340 |

mod common;
mod emulator_gnuplot;
mod emulator_golden;
mod emulator_pixels;
mod emulator_props;
mod emulator_scene;
mod gnuplot_interop;
mod real_streams;
mod roundtrip;
mod scene_encoding;
mod transcript_snapshots;
