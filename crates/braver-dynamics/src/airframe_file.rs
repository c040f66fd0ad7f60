//! Reading an airframe file: the TOML parsed into an [`Airframe`], then its physical checks
//! (`airframe_limits.rs`: every field in range, the fields consistent, every derived
//! coefficient finite); each error names the file, the line and column, the dotted field and
//! the value. The embedded Braver ([`Airframe::default`]) is read the same way.
//!
//! Apart from `airframe.rs` because the checks derive the aerodynamic coefficients, which are
//! built on the airframe: the description itself imports neither.

use crate::airframe::{Airframe, BRAVER_TOML};
use crate::error::AirframeError;
use crate::toml_location::TomlSpot;
use std::path::Path;

impl Default for Airframe {
    /// The Braver airframe of the paper.
    fn default() -> Self {
        Self::from_toml_str(BRAVER_TOML, Path::new("<embedded configs/braver.toml>"))
            .expect("the embedded Braver airframe is valid (checked by a unit test)")
    }
}

impl Airframe {
    /// Loads and validates an airframe file.
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, AirframeError> {
        let path = path.as_ref();
        let text = crate::toml_location::read_text(path)?;
        Self::from_toml_str(&text, path)
    }

    /// Parses and validates an airframe from TOML text; `origin` names it in errors.
    pub fn from_toml_str(text: &str, origin: &Path) -> Result<Self, AirframeError> {
        let invalid = |at: TomlSpot| AirframeError::Invalid {
            path: origin.to_path_buf(),
            line: at.line,
            column: at.column,
            field: at.field,
            message: at.message,
        };
        let airframe: Airframe =
            toml::from_str(text).map_err(|err| invalid(TomlSpot::of_parse_error(text, &err)))?;
        if let Some((field, message)) = crate::airframe_limits::first_violation(&airframe) {
            return Err(invalid(TomlSpot::of_field(text, field, message)));
        }
        Ok(airframe)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::airframe::AtmosphereConfig;

    fn parse(text: &str) -> Result<Airframe, AirframeError> {
        Airframe::from_toml_str(text, Path::new("test.toml"))
    }

    /// (line, field, message) of the error, checking that it points at the first line holding
    /// `line_needle`, at the column where `at` starts on that line (the value, or the key for an
    /// unknown field).
    fn invalid_at(text: &str, line_needle: &str, at: &str) -> (usize, String, String) {
        match parse(text) {
            Err(AirframeError::Invalid {
                line,
                column,
                field,
                message,
                path,
            }) => {
                assert_eq!(path, Path::new("test.toml"));
                let want_line = line_of(text, line_needle);
                let row = text.lines().nth(want_line - 1).unwrap();
                let want_column = row.find(at).unwrap() + 1;
                assert_eq!(
                    (line, column),
                    (want_line, want_column),
                    "{field}: {message}"
                );
                (line, field, message)
            }
            other => panic!("expected an Invalid error, got {other:?}"),
        }
    }

    fn line_of(text: &str, needle: &str) -> usize {
        text.lines().position(|l| l.contains(needle)).unwrap() + 1
    }

    #[test]
    fn embedded_braver_parses_with_table_values() {
        let a = Airframe::default();
        assert_eq!(a.mass.mass_kg, 0.70);
        assert_eq!(a.wing.area_m2, 0.29);
        assert_eq!(a.wing.span_m, 1.32);
        assert!((a.aspect_ratio() - 6.0).abs() < 0.01);
        assert_eq!(a.horizontal_tail.arm_m, 0.66);
        assert_eq!(
            a.atmosphere,
            AtmosphereConfig::Fixed {
                density_kgpm3: 1.1549
            }
        );
    }

    #[test]
    fn unknown_field_is_named_with_its_line() {
        let text = BRAVER_TOML.replace("mass_kg = 0.70", "mass_kg = 0.70\nmas_kg = 0.7");
        let (line, field, message) = invalid_at(&text, "mas_kg = 0.7", "mas_kg");
        assert_eq!(line, line_of(&text, "mas_kg = 0.7"));
        assert_eq!(field, "mass.mas_kg");
        assert!(message.contains("unknown field"), "{message}");
    }

    #[test]
    fn negative_mass_is_named_with_its_line() {
        let text = BRAVER_TOML.replace("mass_kg = 0.70", "mass_kg = -0.70");
        let (line, field, message) = invalid_at(&text, "mass_kg = -0.70", "-0.70");
        assert_eq!(line, line_of(&text, "mass_kg = -0.70"));
        assert_eq!(field, "mass.mass_kg");
        assert!(message.contains("got -0.7"), "{message}");
    }

    #[test]
    fn an_absurd_mass_is_refused_at_load_not_later() {
        let text = BRAVER_TOML.replace("mass_kg = 0.70", "mass_kg = 1e308");
        let (line, field, message) = invalid_at(&text, "mass_kg = 1e308", "1e308");
        assert_eq!(line, line_of(&text, "mass_kg = 1e308"));
        assert_eq!(field, "mass.mass_kg");
        assert!(
            message.contains("must be within [0.01, 150] kg, got 1e308"),
            "{message}"
        );
    }

    #[test]
    fn zero_wing_area_is_named_with_its_line() {
        let text = BRAVER_TOML.replace("area_m2 = 0.29 ", "area_m2 = 0.0 ");
        let (line, field, _) = invalid_at(&text, "area_m2 = 0.0", "0.0");
        assert_eq!(line, line_of(&text, "area_m2 = 0.0"));
        assert_eq!(field, "wing.area_m2");
    }

    #[test]
    fn inertia_not_positive_definite_is_rejected() {
        let text = BRAVER_TOML.replace("ixz_kgm2 = 0.001", "ixz_kgm2 = 0.05");
        let (line, field, message) = invalid_at(&text, "ixz_kgm2 = 0.05", "0.05");
        assert_eq!(field, "mass.ixz_kgm2");
        assert_eq!(line, line_of(&text, "ixz_kgm2 = 0.05"));
        assert!(message.contains("positive definite"), "{message}");
    }

    #[test]
    fn wrong_type_and_missing_field_name_the_field() {
        let text = BRAVER_TOML.replace("span_m = 1.32", "span_m = \"wide\"");
        let (line, field, _) = invalid_at(&text, "span_m = \"wide\"", "\"wide\"");
        assert_eq!(field, "wing.span_m");
        assert_eq!(line, line_of(&text, "span_m = \"wide\""));

        // A missing field is reported at its table's header, with the full dotted name.
        let text = BRAVER_TOML.replace("chord_m = 0.22 ", "# no chord ");
        let (line, field, message) = invalid_at(&text, "[wing]", "[wing]");
        assert_eq!(line, line_of(&text, "[wing]"));
        assert_eq!(field, "wing.chord_m");
        assert!(message.contains("missing field"), "{message}");
    }

    #[test]
    fn missing_file_is_an_io_error_naming_it() {
        let err = Airframe::from_file("/nonexistent/plane.toml").unwrap_err();
        assert!(err.to_string().contains("/nonexistent/plane.toml"));
    }
}
