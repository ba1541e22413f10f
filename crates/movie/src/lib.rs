//! # movie — a time sequence as a movie (report Ch. 5.3)
//!
//! A movie is written one frame at a time: each frame is encoded on its own as the *part* a
//! run of that one frame would write (a one-frame GIF with its LZW data, a one-frame APNG with
//! its deflate stream, the frame's `.tek` stream beginning with PAGE), so frames can be encoded
//! in parallel, on other machines, or in separate runs, and then *joined* in order into exactly
//! the file one run over every frame writes. Numbered PNG files (`frames/%04d.png`) are one file
//! per frame and need no join.
//!
//! | module | idea |
//! |---|---|
//! | [`kind`] | [`MovieKind`]: which movie an output name asks for, and numbered frame names |
//! | [`frame`] | [`GreyFrame`]: a frame's grey pixels, display units enlarged by the zoom |
//! | [`caption`] | `animate --label`: a caption in the 4115 stroke font burnt into a frame's corner |
//! | [`gif`](mod@gif) | GIF parts ([`gif::gif_part`], the delays of [`gif::gif_delay`]) and their join |
//! | [`apng`] | APNG parts ([`apng::apng_part`]) and their join (sequence numbers, IDAT → fdAT, CRCs) |
//! | [`join`] | [`MovieJoin`]: parts of any kind into the movie as they come; [`join::assemble`] for part files |
//! | [`error`] | [`MovieError`]: every message names the part and the byte offset |
//!
//! ```
//! use movie::{GreyFrame, MovieJoin, MovieKind};
//! let path = std::path::Path::new("smoke.gif");
//! let kind = MovieKind::of(path)?;
//! let mut join = MovieJoin::new(&kind, 2).expect("a GIF is one file");
//! let mut out = Vec::new();
//! for n in 0..2 {
//!     let frame = GreyFrame::zoomed(2, 2, &[0, 64, 128, 255], 3);
//!     let part = movie::gif::gif_part(n, 16, &frame, path)?;
//!     join.push(&format!("frame {n}"), &part, 0, &mut out)?;
//! }
//! join.finish(&mut out)?;
//! assert_eq!(&out[..6], b"GIF89a");
//! # Ok::<(), movie::MovieError>(())
//! ```

pub mod apng;
pub mod caption;
pub mod error;
pub mod frame;
pub mod gif;
pub mod join;
pub mod kind;

pub use error::MovieError;
pub use frame::GreyFrame;
pub use join::{MovieJoin, TekTally};
pub use kind::MovieKind;

#[cfg(test)]
mod tests;
