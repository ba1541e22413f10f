//! Fuzz frame patterns and globs (issue 23): any text as a numbered pattern (`%0Nd`, checked
//! width, one field) and as a glob against any name. The glob matcher must agree with a
//! memoised reference matcher (dynamic programming over pattern × name, the definition) and
//! never take more than (pattern + 1) × (name + 1) steps; a parsed pattern fills to a name that
//! starts with its prefix, ends with its suffix and holds the number in between.
#![no_main]

use formats::sequence::{MAX_PATTERN_WIDTH, fill_pattern, glob_match, parse_numbered_pattern};
use libfuzzer_sys::fuzz_target;

/// One token of the reference: `*`, `?`, a set, or a literal.
enum Token {
    Star,
    Any,
    Set(bool, Vec<(char, char)>),
    Literal(char),
}

fn tokens(p: &[char]) -> Vec<Token> {
    let mut out = Vec::new();
    let mut k = 0;
    while k < p.len() {
        match p[k] {
            '*' => {
                out.push(Token::Star);
                k += 1;
            }
            '?' => {
                out.push(Token::Any);
                k += 1;
            }
            '[' => match p[k + 1..].iter().position(|&c| c == ']') {
                None => {
                    out.push(Token::Literal('['));
                    k += 1;
                }
                Some(len) => {
                    let mut set = &p[k + 1..k + 1 + len];
                    let negate = matches!(set.first(), Some('!') | Some('^'));
                    if negate {
                        set = &set[1..];
                    }
                    let mut ranges = Vec::new();
                    let mut m = 0;
                    while m < set.len() {
                        if m + 2 < set.len() && set[m + 1] == '-' {
                            ranges.push((set[m], set[m + 2]));
                            m += 3;
                        } else {
                            ranges.push((set[m], set[m]));
                            m += 1;
                        }
                    }
                    out.push(Token::Set(negate, ranges));
                    k += len + 2;
                }
            },
            c => {
                out.push(Token::Literal(c));
                k += 1;
            }
        }
    }
    out
}

/// match[t][i]: tokens[t..] match name[i..].
fn reference(pattern: &str, name: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let t = tokens(&p);
    let n: Vec<char> = name.chars().collect();
    let mut m = vec![vec![false; n.len() + 1]; t.len() + 1];
    m[t.len()][n.len()] = true;
    for ti in (0..t.len()).rev() {
        for i in (0..=n.len()).rev() {
            m[ti][i] = match &t[ti] {
                Token::Star => m[ti + 1][i] || (i < n.len() && m[ti][i + 1]),
                Token::Any => i < n.len() && m[ti + 1][i + 1],
                Token::Set(neg, r) => {
                    i < n.len()
                        && (r.iter().any(|&(a, b)| a <= n[i] && n[i] <= b) != *neg)
                        && m[ti + 1][i + 1]
                }
                Token::Literal(c) => i < n.len() && n[i] == *c && m[ti + 1][i + 1],
            };
        }
    }
    m[0][0]
}

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    // the first NUL (or the middle) splits pattern and name
    let (pattern, name) = match text.find('\0') {
        Some(at) => (&text[..at], &text[at + 1..]),
        None => text.split_at(text.char_indices().nth(text.chars().count() / 2).map_or(0, |c| c.0)),
    };
    if pattern.len() <= 256 && name.len() <= 256 {
        assert_eq!(glob_match(pattern, name), reference(pattern, name), "{pattern:?} {name:?}");
    } else {
        let _ = glob_match(pattern, name);
    }
    if let Ok(Some(p)) = parse_numbered_pattern(&text) {
        assert!(p.1 <= MAX_PATTERN_WIDTH);
        let n = data.len() * 7919;
        let filled = fill_pattern(&p, n);
        assert!(filled.starts_with(&p.0) && filled.ends_with(&p.2));
        let middle = &filled[p.0.len()..filled.len() - p.2.len()];
        assert_eq!(middle.parse::<usize>().unwrap(), n);
        assert!(middle.len() >= p.1);
    }
});
