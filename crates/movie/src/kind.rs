//! Which movie an output name asks for: `movie.gif`, `movie.png` (APNG), `movie.tek` (each
//! frame's 4115 stream, each beginning with PAGE) or numbered PNG files (`frames/%04d.png`, one
//! file per frame).

use std::path::{Path, PathBuf};

use crate::error::MovieError;

/// The movie formats.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum MovieKind {
    /// An animated GIF.
    Gif,
    /// An animated PNG.
    Apng,
    /// A `.tek` stream with a PAGE before each frame.
    Tek,
    /// Numbered PNG files: (prefix, width, suffix) of the pattern (`formats::sequence`).
    Pngs((String, usize, String)),
}

fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

impl MovieKind {
    /// The movie `path` names: a numbered pattern ending in `.png`, else by extension.
    pub fn of(path: &Path) -> Result<Self, MovieError> {
        let text = path.to_string_lossy();
        let pattern = formats::sequence::parse_numbered_pattern(&text)
            .map_err(|e| MovieError::Kind(format!("{}: {e}", path.display())))?;
        if let Some(p) = pattern {
            if extension(path) != "png" {
                return Err(MovieError::Kind(format!(
                    "{}: a numbered frame pattern must end in .png",
                    path.display()
                )));
            }
            return Ok(Self::Pngs(p));
        }
        Ok(match extension(path).as_str() {
            "gif" => Self::Gif,
            "png" => Self::Apng,
            "tek" => Self::Tek,
            other => {
                return Err(MovieError::Kind(format!(
                    "{}: unknown movie type {other:?}; use .gif, .png (APNG), frames/%04d.png or .tek",
                    path.display()
                )));
            }
        })
    }

    /// True for numbered PNG files (each frame its own file).
    pub fn numbered_pngs(&self) -> bool {
        matches!(self, Self::Pngs(_))
    }

    /// The file of frame `n` of numbered PNGs (`None` for a one-file movie).
    pub fn frame_path(&self, n: usize) -> Option<PathBuf> {
        match self {
            Self::Pngs(p) => Some(PathBuf::from(formats::sequence::fill_pattern(p, n))),
            _ => None,
        }
    }

    /// The extension each frame is rendered for: `tek` for a `.tek` movie, `png` otherwise.
    pub fn frame_extension(&self) -> &'static str {
        match self {
            Self::Tek => "tek",
            Self::Gif | Self::Apng | Self::Pngs(_) => "png",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_say_the_kind_and_patterns_number_the_frames() {
        assert_eq!(MovieKind::of(Path::new("m.GIF")).unwrap(), MovieKind::Gif);
        assert_eq!(MovieKind::of(Path::new("m.png")).unwrap(), MovieKind::Apng);
        assert_eq!(MovieKind::of(Path::new("m.tek")).unwrap(), MovieKind::Tek);
        let pngs = MovieKind::of(Path::new("out/f%04d.png")).unwrap();
        assert!(pngs.numbered_pngs());
        assert_eq!(pngs.frame_path(7), Some(PathBuf::from("out/f0007.png")));
        assert_eq!(MovieKind::Gif.frame_path(7), None);
        let e = MovieKind::of(Path::new("f%03d.gif"))
            .unwrap_err()
            .to_string();
        assert_eq!(e, "f%03d.gif: a numbered frame pattern must end in .png");
        let e = MovieKind::of(Path::new("m.mp4")).unwrap_err().to_string();
        assert!(e.starts_with("m.mp4: unknown movie type \"mp4\""), "{e}");
    }

    #[test]
    fn wide_or_doubled_frame_fields_are_errors() {
        // %099999d panicked in the formatter; %0100d padded names past the 255-byte limit
        for name in [
            "f%099999d.png",
            "f%0100d.png",
            "f%099999999999999999999d.png",
        ] {
            let e = MovieKind::of(Path::new(name)).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("{name}: the frame number field")),
                "{e}"
            );
        }
        let e = MovieKind::of(Path::new("f%d_%d.png"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("one %d or %0Nd field"), "{e}");
    }
}
