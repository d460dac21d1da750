//! The `.gen` token stream: section tags, strings with entities, integers, options,
//! comments; each token with its line.

use crate::error::Error;

#[derive(Clone, Debug, PartialEq)]
pub(super) enum Tok {
    /// `<Name attr="v">` (also the first half of `<Name/>` and `[Name]`).
    Begin(String, Vec<(String, String)>),
    /// `</Name>` (also the second half of `<Name/>` and `[/Name]`).
    End(String),
    /// A bare or quoted string.
    Str(String),
    /// A decimal integer.
    Int(u64),
    /// An option such as `+C+` (without the pluses).
    Opt(String),
}

pub(super) struct Token {
    pub tok: Tok,
    pub line: u64,
}

pub(super) fn perr(line: u64, field: Option<&str>, message: impl Into<String>) -> Error {
    Error::parse("gen", Some(line), field, message)
}

fn decode_entities(s: &str) -> String {
    if !s.contains('&') {
        return s.to_owned();
    }
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

pub(super) fn tokenize(text: &str) -> Result<Vec<Token>, Error> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0usize;
    let mut line = 1u64;
    let is_space = |c: u8| c.is_ascii_whitespace();
    while i < b.len() {
        let c = b[i];
        if c == b'\n' {
            line += 1;
            i += 1;
            continue;
        }
        if is_space(c) {
            i += 1;
            continue;
        }
        if c == b'%' {
            while i < b.len() && b[i] != b'\n' {
                i += 1;
            }
            continue;
        }
        let start_line = line;
        if c == b'<' {
            // A tag: <Name attr="v" ...>, </Name> or <Name .../>.
            i += 1;
            let closing = i < b.len() && b[i] == b'/';
            if closing {
                i += 1;
            }
            let ns = i;
            while i < b.len() && !is_space(b[i]) && b[i] != b'>' && b[i] != b'/' && b[i] != b'<' {
                i += 1;
            }
            let name = text[ns..i].to_owned();
            if name.is_empty() {
                return Err(perr(start_line, None, "a tag without a name"));
            }
            let mut attrs = Vec::new();
            let mut empty = false;
            loop {
                while i < b.len() && is_space(b[i]) {
                    if b[i] == b'\n' {
                        line += 1;
                    }
                    i += 1;
                }
                if i >= b.len() {
                    return Err(perr(
                        start_line,
                        Some(&name),
                        format!("unterminated tag <{name}"),
                    ));
                }
                match b[i] {
                    b'>' => {
                        i += 1;
                        break;
                    }
                    b'/' if i + 1 < b.len() && b[i + 1] == b'>' && !closing => {
                        empty = true;
                        i += 2;
                        break;
                    }
                    _ if closing => {
                        return Err(perr(
                            line,
                            Some(&name),
                            format!("malformed end tag </{name}"),
                        ))
                    }
                    _ => {
                        let ks = i;
                        while i < b.len() && b[i] != b'=' && !is_space(b[i]) && b[i] != b'>' {
                            i += 1;
                        }
                        let key = text[ks..i].to_owned();
                        if key.is_empty() || i >= b.len() || b[i] != b'=' {
                            return Err(perr(
                                line,
                                Some(&name),
                                format!("malformed attribute in tag <{name}>"),
                            ));
                        }
                        i += 1;
                        let q = if i < b.len() { b[i] } else { 0 };
                        if q != b'"' && q != b'\'' {
                            return Err(perr(
                                line,
                                Some(&name),
                                format!("attribute {key} of <{name}> needs a quoted value"),
                            ));
                        }
                        i += 1;
                        let vs = i;
                        while i < b.len() && b[i] != q {
                            if b[i] == b'\n' {
                                line += 1;
                            }
                            i += 1;
                        }
                        if i >= b.len() {
                            return Err(perr(
                                start_line,
                                Some(&name),
                                format!("unterminated value of attribute {key}"),
                            ));
                        }
                        attrs.push((key, decode_entities(&text[vs..i])));
                        i += 1;
                    }
                }
            }
            if closing {
                out.push(Token {
                    tok: Tok::End(name),
                    line: start_line,
                });
            } else {
                out.push(Token {
                    tok: Tok::Begin(name.clone(), attrs),
                    line: start_line,
                });
                if empty {
                    out.push(Token {
                        tok: Tok::End(name),
                        line: start_line,
                    });
                }
            }
            continue;
        }
        if c == b'"' {
            i += 1;
            let s = i;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\n' {
                    line += 1;
                }
                i += 1;
            }
            if i >= b.len() {
                return Err(perr(start_line, None, "unterminated quoted string"));
            }
            out.push(Token {
                tok: Tok::Str(decode_entities(&text[s..i])),
                line: start_line,
            });
            i += 1;
            continue;
        }
        // A bare word: up to whitespace, a tag or a quote.
        let s = i;
        while i < b.len() && !is_space(b[i]) && b[i] != b'<' && b[i] != b'"' {
            i += 1;
        }
        let word = &text[s..i];
        let tok = if word.len() >= 2 && word.starts_with('[') && word.ends_with(']') {
            // Older bracket syntax: [Name] and [/Name].
            let inner = &word[1..word.len() - 1];
            match inner.strip_prefix('/') {
                Some(name) => Tok::End(name.to_owned()),
                None => Tok::Begin(inner.to_owned(), Vec::new()),
            }
        } else if word.len() >= 2 && word.starts_with('+') && word.ends_with('+') {
            Tok::Opt(word[1..word.len() - 1].to_owned())
        } else if word.bytes().all(|c| c.is_ascii_digit()) {
            match word.parse::<u64>() {
                Ok(v) => Tok::Int(v),
                Err(_) => {
                    return Err(perr(
                        start_line,
                        None,
                        format!("integer {word} is too large"),
                    ))
                }
            }
        } else {
            Tok::Str(decode_entities(word))
        };
        out.push(Token {
            tok,
            line: start_line,
        });
    }
    Ok(out)
}
