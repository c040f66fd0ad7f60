//! Argument checks shared by every front end (the `braver` binary and the Python module): one
//! rule per argument, so both reject the same values with the same message, which names the
//! argument, what it must be and what it was.

/// A number as an error message shows it: in full up to 1e16, in exponent notation past it
/// (`1e308`, not 309 digits).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shown(pub f64);

impl std::fmt::Display for Shown {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let v = self.0;
        if v.is_finite() && v != 0.0 && !(1e-6..1e16).contains(&v.abs()) {
            write!(f, "{v:e}")
        } else {
            write!(f, "{v}")
        }
    }
}

/// An argument outside its domain.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("{name} must be {expected}, got {}", Shown(*.got))]
pub struct InvalidArgument {
    /// The argument's name, as the caller spells it (e.g. `accel_scale_mg`).
    pub name: &'static str,
    /// What it must be (e.g. `a positive finite number`).
    pub expected: &'static str,
    /// The value given.
    pub got: f64,
}

/// `v` if it is finite and above zero.
pub fn positive_finite(name: &'static str, v: f64) -> Result<f64, InvalidArgument> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(InvalidArgument {
            name,
            expected: "a positive finite number",
            got: v,
        })
    }
}

/// `v` if it is finite and not negative.
pub fn non_negative_finite(name: &'static str, v: f64) -> Result<f64, InvalidArgument> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(InvalidArgument {
            name,
            expected: "a finite number, zero or more",
            got: v,
        })
    }
}

/// `v` if it is finite, not below `lo` and not above `hi`; `expected` says so in words.
pub fn in_range(
    name: &'static str,
    v: f64,
    lo: f64,
    hi: f64,
    expected: &'static str,
) -> Result<f64, InvalidArgument> {
    if v.is_finite() && (lo..=hi).contains(&v) {
        Ok(v)
    } else {
        Err(InvalidArgument {
            name,
            expected,
            got: v,
        })
    }
}

/// Days in `month` (1..=12) of `year`, by the Gregorian rule: the last day a date field can
/// name (the encoders' date checks).
pub fn days_in_month(year: u16, month: u8) -> u8 {
    match month {
        2 if year % 4 == 0 && (year % 100 != 0 || year % 400 == 0) => 29,
        2 => 28,
        4 | 6 | 9 | 11 => 30,
        _ => 31,
    }
}

/// An output path that is one of the inputs' files.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{output} {path:?} is the same file as {input}: writing it would destroy the input")]
pub struct OutputOverInput {
    /// The output argument's name (e.g. `log_path`).
    pub output: &'static str,
    /// The input argument's name (e.g. `airframe`).
    pub input: &'static str,
    /// The output path as given.
    pub path: std::path::PathBuf,
}

/// Whether two paths name one file: the same path (whether or not it exists yet), or two
/// existing paths with the same device and inode, which catches a symbolic or a hard link as
/// well as another spelling of the path.
pub fn same_file(a: &std::path::Path, b: &std::path::Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    a == b
        || matches!(
            (std::fs::metadata(a), std::fs::metadata(b)),
            (Ok(x), Ok(y)) if (x.dev(), x.ino()) == (y.dev(), y.ino())
        )
}

/// Refuses an output path that names the same file as one of the inputs ([`same_file`]). An
/// output that does not exist yet is no input, since an input must exist to be read.
pub fn output_not_an_input(
    output: (&'static str, &std::path::Path),
    inputs: &[(&'static str, Option<&std::path::Path>)],
) -> Result<(), OutputOverInput> {
    if std::fs::metadata(output.1).is_err() {
        return Ok(());
    }
    for (input, path) in inputs {
        if path.is_some_and(|p| same_file(output.1, p)) {
            return Err(OutputOverInput {
                output: output.0,
                input,
                path: output.1.to_path_buf(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_output_over_an_input_is_refused_by_both_names() {
        let dir = std::env::temp_dir().join(format!("braver-args-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let input = dir.join("plane.toml");
        std::fs::write(&input, "x").unwrap();
        let link = dir.join("link.toml");
        let _ = std::fs::remove_file(&link);
        std::os::unix::fs::symlink(&input, &link).unwrap();
        let fresh = dir.join("new.mcap");
        for out in [&input, &link] {
            let e = output_not_an_input(("log_path", out), &[("airframe", Some(&input))]);
            assert_eq!(
                e.unwrap_err().to_string(),
                format!(
                    "log_path {out:?} is the same file as airframe: writing it would destroy the input"
                )
            );
        }
        assert_eq!(
            output_not_an_input(("log_path", &fresh), &[("airframe", Some(&input))]),
            Ok(())
        );
        assert_eq!(
            output_not_an_input(("log_path", &input), &[("mission", None)]),
            Ok(())
        );
        // A hard link is the same file; so is one path named twice before it exists.
        let hard = dir.join("hard.toml");
        let _ = std::fs::remove_file(&hard);
        std::fs::hard_link(&input, &hard).unwrap();
        assert!(same_file(&hard, &input) && same_file(&link, &input));
        assert!(same_file(&fresh, &fresh) && !same_file(&fresh, &input));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn each_check_names_the_argument_and_the_value() {
        assert_eq!(positive_finite("x", 2.0), Ok(2.0));
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
            let e = positive_finite("x", bad).unwrap_err();
            assert_eq!(
                e.to_string(),
                format!("x must be a positive finite number, got {bad}")
            );
        }
        assert_eq!(non_negative_finite("dp", 0.0), Ok(0.0));
        assert_eq!(
            non_negative_finite("dp", -0.5).unwrap_err().to_string(),
            "dp must be a finite number, zero or more, got -0.5"
        );
        assert_eq!(in_range("r", 20.0, 20.0, 300.0, "in 20..=300"), Ok(20.0));
        assert_eq!(
            in_range("r", f64::NAN, 20.0, 300.0, "in 20..=300")
                .unwrap_err()
                .to_string(),
            "r must be in 20..=300, got NaN"
        );
    }
}
