//! Where in a TOML text a problem is: the 1-based line and column and the dotted field
//! (`table.key`) of a parse error or of a value that fails a check, so that every file the
//! project reads (airframes, scenarios, the `fly` configuration) reports
//! `file:line:col: table.field: message` the same way.

use std::io::Read;
use std::path::{Path, PathBuf};

/// The most bytes a configuration file (airframe, scenario, `fly` configuration) may hold: far
/// more than any real one, and a bound on what a device or a FIFO given as one can make the
/// reader hold.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// Why a configuration file cannot be used: the one file error of every TOML file the project
/// reads, so that each names its file (and line, column and field) the same way.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// A field is malformed, unknown or out of range.
    #[error("{path}:{line}:{column}: {field}: {message}")]
    Invalid {
        /// The file (or `<built-in NAME>`, `<options>`).
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// Dotted field.
        field: String,
        /// What is wrong.
        message: String,
    },
}

impl FileError {
    /// The error of `spot` in the file at `path`.
    pub fn at(path: &Path, spot: TomlSpot) -> Self {
        FileError::Invalid {
            path: path.to_path_buf(),
            line: spot.line,
            column: spot.column,
            field: spot.field,
            message: spot.message,
        }
    }
}

/// The text of a configuration file, read to at most [`MAX_FILE_BYTES`]: a longer one (or a
/// device that never ends, `/dev/zero`) is refused without being held.
pub fn read_text(path: &Path) -> Result<String, FileError> {
    let file = std::fs::File::open(path).map_err(|source| FileError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    read_text_from(file, path)
}

/// [`read_text`] of a file already open (`path` names it in errors): for callers that open it
/// their own way, such as the Python module's, which lets Ctrl-C through a FIFO's wait.
pub fn read_text_from(input: impl Read, path: &Path) -> Result<String, FileError> {
    let io = |source| FileError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut bytes = Vec::new();
    input
        .take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(FileError::Invalid {
            path: path.to_path_buf(),
            line: 1,
            column: 1,
            field: "file".into(),
            message: format!("more than the {MAX_FILE_BYTES} bytes a configuration file may hold"),
        });
    }
    String::from_utf8(bytes).map_err(|e| {
        io(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("not UTF-8 text ({e})"),
        ))
    })
}

/// A fixed-length array of numbers (`[n, e, d]`), for `#[serde(deserialize_with = ...)]`:
/// serde's own arrays take the first `N` elements of a longer one and drop the rest (even a
/// string); this refuses any length but `N`, naming the length, and stops reading the numbers
/// at the first one too many.
pub fn exact_array<'de, D, const N: usize>(d: D) -> Result<[f64; N], D::Error>
where
    D: serde::Deserializer<'de>,
{
    struct Exact<const N: usize>;
    impl<'de, const N: usize> serde::de::Visitor<'de> for Exact<N> {
        type Value = [f64; N];
        fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
            write!(f, "an array of exactly {N} numbers")
        }
        fn visit_seq<A: serde::de::SeqAccess<'de>>(self, mut seq: A) -> Result<[f64; N], A::Error> {
            let mut out = [0.0; N];
            for (i, slot) in out.iter_mut().enumerate() {
                *slot = seq
                    .next_element()?
                    .ok_or_else(|| serde::de::Error::invalid_length(i, &self))?;
            }
            let mut len = N;
            while seq.next_element::<serde::de::IgnoredAny>()?.is_some() {
                len += 1;
            }
            if len != N {
                return Err(serde::de::Error::invalid_length(len, &self));
            }
            Ok(out)
        }
    }
    d.deserialize_seq(Exact::<N>)
}

/// A number as a user reads it in an error: `1e308` and `5e-324` in exponent form (not 309
/// digits), `0.7` and `-51` as they are.
pub fn show_number(x: f64) -> String {
    if x != 0.0 && x.is_finite() && !(1e-4..1e6).contains(&x.abs()) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// A place in a TOML text and what is wrong there.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TomlSpot {
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// The dotted field, e.g. `mass.mass_kg`.
    pub field: String,
    /// What is wrong.
    pub message: String,
}

impl TomlSpot {
    /// Where the TOML parser (or serde, for a wrong type, a missing or an unknown field)
    /// stopped.
    pub fn of_parse_error(text: &str, err: &toml::de::Error) -> Self {
        let offset = err.span().map_or(0, |s| s.start);
        let (line, column) = line_col(text, offset);
        Self {
            line,
            column,
            field: field_at(text, offset, err.message()),
            message: err.message().trim().to_string(),
        }
    }

    /// Where `field` is given: its value, or the header of a table or array of tables of
    /// that name; (1, 1) when the text does not give it (a default that fails a check).
    pub fn of_field(text: &str, field: String, message: String) -> Self {
        let (line, column) = match locate_field(text, &field) {
            (1, 1) => text
                .lines()
                .position(|l| {
                    let h = l.trim().trim_start_matches('[').trim_end_matches(']');
                    l.trim_start().starts_with('[') && h.trim() == field
                })
                .map_or((1, 1), |i| (i + 1, 1)),
            at => at,
        };
        Self {
            line,
            column,
            field,
            message,
        }
    }
}

/// 1-based line and column of a byte offset.
pub fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = &text.as_bytes()[..offset];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let line_start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    (line, offset - line_start + 1)
}

/// The dotted field at a byte offset: the last `[table]` header above it and the key on its
/// line, or the field named in a "missing field" message.
pub fn field_at(text: &str, offset: usize, message: &str) -> String {
    let offset = offset.min(text.len());
    let mut table = String::new();
    let mut key = String::new();
    let mut pos = 0;
    for line in text.split_inclusive('\n') {
        let trimmed = line.trim();
        if pos > offset {
            break;
        }
        if trimmed.starts_with('[') {
            table = trimmed
                .trim_matches(|c| c == '[' || c == ']')
                .trim()
                .to_string();
            key.clear();
        } else if let Some((k, _)) = trimmed.split_once('=') {
            key = k.trim().to_string();
        }
        if pos + line.len() > offset {
            break;
        }
        pos += line.len();
    }
    if let Some(missing) = message
        .split('`')
        .nth(1)
        .filter(|_| message.contains("missing field"))
    {
        key = missing.to_string();
    }
    match (table.is_empty(), key.is_empty()) {
        (true, _) => key,
        (false, true) => table,
        (false, false) => format!("{table}.{key}"),
    }
}

/// 1-based line and column of the value of a dotted field `table.key` in the text, or (1, 1).
pub fn locate_field(text: &str, field: &str) -> (usize, usize) {
    let (table, key) = field.rsplit_once('.').unwrap_or(("", field));
    let mut current = String::new();
    for (i, line) in text.lines().enumerate() {
        let trimmed = line.trim_start();
        if trimmed.starts_with('[') {
            current = trimmed
                .split(']')
                .next()
                .unwrap_or("")
                .trim_matches('[')
                .trim()
                .to_string();
            continue;
        }
        if current == table
            && let Some((k, _)) = trimmed.split_once('=')
            && k.trim() == key
        {
            let column = line.find('=').map_or(1, |c| {
                c + 2 + line[c + 1..].len() - line[c + 1..].trim_start().len()
            });
            return (i + 1, column);
        }
    }
    (1, 1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_fixed_length_array_refuses_any_other_length() {
        #[derive(serde::Deserialize, Debug)]
        struct T {
            #[serde(deserialize_with = "exact_array")]
            #[allow(dead_code)]
            v: [f64; 3],
        }
        assert!(toml::from_str::<T>("v = [1, 2, 3]").is_ok());
        for (text, want) in [
            (
                "v = [0, 0, 0, 99]",
                "invalid length 4, expected an array of exactly 3 numbers",
            ),
            ("v = [0, 0, 0, \"x\"]", "invalid length 4"),
            ("v = [0, 0]", "invalid length 2"),
            ("v = [0, \"x\", 0]", "invalid type: string"),
        ] {
            let e = toml::from_str::<T>(text).unwrap_err();
            let at = TomlSpot::of_parse_error(text, &e);
            assert_eq!(at.field, "v", "{text}");
            assert!(at.message.contains(want), "{text}: {}", at.message);
        }
    }

    #[test]
    fn a_parse_error_and_a_checked_field_are_placed() {
        let text = "[mass]\nmass_kg = \"heavy\"\n\n[[gust]]\nstart_s = 1.0\n";
        let err = toml::from_str::<toml::Table>("[mass]\nmass_kg = = 1\n").unwrap_err();
        let at = TomlSpot::of_parse_error("[mass]\nmass_kg = = 1\n", &err);
        assert_eq!((at.line, at.field.as_str()), (2, "mass.mass_kg"));
        let at = TomlSpot::of_field(text, "mass.mass_kg".into(), "must be a number".into());
        assert_eq!((at.line, at.column), (2, 11));
        // A table of that name: its header.
        let at = TomlSpot::of_field(text, "gust".into(), "too many".into());
        assert_eq!((at.line, at.column), (4, 1));
        let at = TomlSpot::of_field(text, "wind.mean".into(), "default fails".into());
        assert_eq!((at.line, at.column), (1, 1));
    }
}

#[cfg(test)]
mod file_tests {
    use super::*;

    #[test]
    fn an_endless_device_is_refused_without_being_held() {
        let e = read_text(Path::new("/dev/zero")).unwrap_err().to_string();
        assert!(
            e.contains("/dev/zero:1:1: file: more than the 1048576 bytes"),
            "{e}"
        );
        let e = read_text(Path::new("/nonexistent/x.toml")).unwrap_err();
        assert!(matches!(e, FileError::Io { .. }), "{e}");
    }
}
