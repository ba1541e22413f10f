//! A negative number given to a flag that takes only positive values (`--nx -5`).
//!
//! Flags whose values may be negative say so to clap (`allow_negative_numbers`,
//! `allow_hyphen_values`: `--elevation`, `--rotate`, `--window`, …); for every other flag clap
//! reads `-5` as an unknown option and suggests `-- -5`, which does not help. [`message`] turns
//! that clap error into one that names the flag and says its values are not negative.

use std::ffi::OsString;

use clap::error::{ContextKind, ContextValue, ErrorKind};

/// For a clap error on `argv` that is a negative number after a flag, the message to print
/// instead (`--nx -5: a negative value; --nx takes a number ≥ 0`); `None` for any other
/// error.
pub fn message(error: &clap::Error, argv: &[OsString]) -> Option<String> {
    if error.kind() != ErrorKind::UnknownArgument {
        return None;
    }
    // clap names the token it choked on, or only its start (`-9` of `-9600`)
    let Some(ContextValue::String(bad)) = error.get(ContextKind::InvalidArg) else {
        return None;
    };
    let words: Vec<&str> = argv.iter().filter_map(|a| a.to_str()).collect();
    words.windows(2).find_map(|pair| {
        let (flag, value) = (pair[0], pair[1]);
        let negative = value.starts_with('-')
            && value.starts_with(bad.as_str())
            && value.parse::<f64>().is_ok();
        let is_flag = flag.starts_with('-') && flag.len() > 1 && !flag.contains('=');
        (negative && is_flag && flag.parse::<f64>().is_err()).then(|| {
            format!("{flag} {value}: a negative value; {flag} takes a number ≥ 0 (see --help)")
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser, Debug)]
    struct Flags {
        #[arg(long)]
        nx: Option<usize>,
        #[arg(long, allow_negative_numbers = true)]
        tilt: Option<f64>,
    }

    fn argv(words: &[&str]) -> Vec<OsString> {
        words.iter().map(OsString::from).collect()
    }

    #[test]
    fn a_negative_value_names_its_flag() {
        for (words, flag) in [
            (&["t", "--nx", "-5"][..], "--nx -5"),
            (&["t", "--nx", "-9600"][..], "--nx -9600"),
            (&["t", "--nx", "-0.5"][..], "--nx -0.5"),
        ] {
            let e = Flags::try_parse_from(words).unwrap_err();
            let m = message(&e, &argv(words)).unwrap_or_else(|| panic!("{words:?}: {e}"));
            assert!(m.starts_with(flag) && m.contains("negative"), "{m}");
        }
    }

    #[test]
    fn other_errors_keep_clap_s_message() {
        let words = ["t", "--bogus"];
        let e = Flags::try_parse_from(words).unwrap_err();
        assert_eq!(message(&e, &argv(&words)), None);
        let words = ["t", "--nx", "x"];
        let e = Flags::try_parse_from(words).unwrap_err();
        assert_eq!(message(&e, &argv(&words)), None);
        // a flag that takes negatives parses them
        let f = Flags::try_parse_from(["t", "--tilt", "-5"]).unwrap();
        assert_eq!(f.tilt, Some(-5.0));
    }
}
