//! The `[gains]` table: the attitude law and every gain of the parameter table by its TOML
//! name, as written; read and written by hand so that a gain left out is the law's own default.

use super::*;

/// The `[gains]` table of the fly configuration, of a scenario, of `braver sim --config` and of
/// Python's `gains=`: the law, and every parameter of [`crate::core::params::PARAMS`] that is one
/// of the gains ([`Param::in_gains_table`]) by its name and in its unit, as written and not yet
/// checked ([`GainsConfig::gains`] checks them). An attitude gain left out is the chosen law's
/// own default (roll 100, 4.8 and pitch 20, 4.8 for `natural-damping`; 9, 4.8 on both axes for
/// `paper`); any other gain left out is the controller's default.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GainsConfig {
    /// How the attitude law meets the airframe's moments: `natural-damping` (keeps the
    /// airplane's roll and pitch rate damping; the default) or `paper` (cancels them all, as
    /// the paper's (10); fly it with roll and pitch k_s1 = 9).
    pub attitude_law: AttitudeLaw,
    /// The parameters' values in [`params::gains_table`] order.
    values: [f64; GAINS_TABLE_LEN],
}

impl Default for GainsConfig {
    fn default() -> Self {
        Self::from_gains(&Gains::default())
    }
}

impl GainsConfig {
    /// The gains by name (the inverse of [`GainsConfig::gains`], which checks them).
    pub fn from_gains(g: &Gains) -> Self {
        let mut values = [f64::NAN; GAINS_TABLE_LEN];
        for (v, p) in values.iter_mut().zip(params::gains_table()) {
            *v = p.get(g).unwrap_or(f64::NAN);
        }
        Self {
            attitude_law: g.law,
            values,
        }
    }

    /// The table of `law` with the values given, the others the law's or the controller's
    /// defaults.
    fn given(law: AttitudeLaw, given: [Option<f64>; GAINS_TABLE_LEN]) -> Self {
        let defaults = Self::from_gains(&law_defaults(law));
        let mut values = defaults.values;
        for (v, g) in values.iter_mut().zip(given) {
            *v = g.unwrap_or(*v);
        }
        Self {
            attitude_law: law,
            values,
        }
    }

    /// Every parameter of the table with its value.
    pub fn entries(&self) -> impl Iterator<Item = (&'static Param, f64)> + '_ {
        params::gains_table().zip(self.values.iter().copied())
    }

    /// The value of the parameter `name`, in its unit.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.entries().find(|(p, _)| p.name == name).map(|(_, v)| v)
    }

    /// Sets the parameter `name` to `v`, in its unit, unchecked.
    pub fn set(&mut self, name: &str, v: f64) -> Result<(), String> {
        let i = params::gains_table()
            .position(|p| p.name == name)
            .ok_or_else(|| format!("no gain {name:?} in the [gains] table"))?;
        self.values[i] = v;
        Ok(())
    }

    /// The controller's gains, or the first field out of range.
    pub fn gains(&self) -> Result<Gains, (String, String)> {
        let mut g = law_defaults(self.attitude_law);
        for (p, v) in self.entries() {
            p.set(&mut g, v);
        }
        // Checked once all are set, so that the refusal of an attitude gain gives its pair as
        // written.
        for (p, v) in self.entries() {
            p.check(v, &g)
                .map_err(|e| (format!("gains.{}", p.name), e))?;
        }
        Ok(g)
    }
}

/// The controller's default gains flying `law`, with the law's own attitude gains.
pub(super) fn law_defaults(law: AttitudeLaw) -> Gains {
    Gains {
        law,
        attitude: law.default_gains(),
        ..Gains::default()
    }
}

/// The law's key in the `[gains]` table.
const LAW_KEY: &str = "attitude_law";

/// Every key of the `[gains]` table, the law's first, as an unknown key's error lists them.
static GAINS_TABLE_KEYS: [&str; GAINS_TABLE_LEN + 1] = {
    let mut keys = [LAW_KEY; GAINS_TABLE_LEN + 1];
    let (mut i, mut k) = (0, 1);
    while i < PARAMS.len() {
        if matches!(PARAMS[i].place, Place::Gains { .. }) {
            keys[k] = PARAMS[i].name;
            k += 1;
        }
        i += 1;
    }
    keys
};

impl Serialize for GainsConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::SerializeStruct;
        let mut table = s.serialize_struct("GainsConfig", GAINS_TABLE_KEYS.len())?;
        table.serialize_field(LAW_KEY, &self.attitude_law)?;
        for (p, v) in self.entries() {
            table.serialize_field(p.name, &v)?;
        }
        table.end()
    }
}

/// A key of the `[gains]` table: the law, or a parameter by its place in the table.
enum GainsKey {
    Law,
    Gain(usize),
}

impl<'de> Deserialize<'de> for GainsKey {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct KeyVisitor;
        impl serde::de::Visitor<'_> for KeyVisitor {
            type Value = GainsKey;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a key of the [gains] table")
            }
            fn visit_str<E: serde::de::Error>(self, key: &str) -> Result<GainsKey, E> {
                if key == LAW_KEY {
                    return Ok(GainsKey::Law);
                }
                params::gains_table()
                    .position(|p| p.name == key)
                    .map(GainsKey::Gain)
                    .ok_or_else(|| E::unknown_field(key, &GAINS_TABLE_KEYS))
            }
        }
        // The key is read through its own visitor so that the error of an unknown one is
        // placed at the key, as a derived table's is.
        d.deserialize_identifier(KeyVisitor)
    }
}

impl<'de> Deserialize<'de> for GainsConfig {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct TableVisitor;
        impl<'de> serde::de::Visitor<'de> for TableVisitor {
            type Value = GainsConfig;
            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("the [gains] table")
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut map: A,
            ) -> Result<GainsConfig, A::Error> {
                let mut law = None;
                let mut given = [None; GAINS_TABLE_LEN];
                while let Some(key) = map.next_key::<GainsKey>()? {
                    let (name, duplicate) = match key {
                        GainsKey::Law => (LAW_KEY, law.replace(map.next_value()?).is_some()),
                        GainsKey::Gain(i) => (
                            GAINS_TABLE_KEYS[i + 1],
                            given[i].replace(map.next_value()?).is_some(),
                        ),
                    };
                    if duplicate {
                        return Err(serde::de::Error::duplicate_field(name));
                    }
                }
                Ok(GainsConfig::given(law.unwrap_or_default(), given))
            }
        }
        d.deserialize_map(TableVisitor)
    }
}
