//! `--size WxH` of the map commands (`mesh`'s canvas, `contour`'s map area).

use anyhow::{Context, bail};

/// Largest edge of a `--size`, in pixels or display units.
pub const MAX_SIZE_EDGE: u32 = 16384;

/// Parse `--size WxH` (both 1 … [`MAX_SIZE_EDGE`]); `example` shows the form in the error.
pub fn parse_size(text: &str, example: &str) -> anyhow::Result<(u32, u32)> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .with_context(|| format!("--size {text:?}: expected WxH, e.g. {example}"))?;
    let parse = |s: &str, what| -> anyhow::Result<u32> {
        let v: u32 = s
            .trim()
            .parse()
            .with_context(|| format!("--size {text:?}: {what} {s:?} is not a whole number"))?;
        if v == 0 || v > MAX_SIZE_EDGE {
            bail!("--size {text:?}: {what} must be 1..={MAX_SIZE_EDGE}");
        }
        Ok(v)
    };
    Ok((parse(w, "width")?, parse(h, "height")?))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_bad_ones_name_the_part() {
        assert_eq!(parse_size("1280x1024", "1280x1024").unwrap(), (1280, 1024));
        assert_eq!(parse_size("450X450", "450x450").unwrap(), (450, 450));
        let e = parse_size("450", "450x450").unwrap_err().to_string();
        assert_eq!(e, "--size \"450\": expected WxH, e.g. 450x450");
        let e = parse_size("0x5", "450x450").unwrap_err().to_string();
        assert!(e.contains("width must be 1..=16384"), "{e}");
        let e = parse_size("5xq", "450x450").unwrap_err().to_string();
        assert!(e.contains("height \"q\" is not a whole number"), "{e}");
    }
}
