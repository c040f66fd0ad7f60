//! The flight options of `braver sim` as clap flags, built from the one table of options
//! ([`braver_sim::scenario::overrides::OVERRIDES`]): its flags, value kinds and docs, with the
//! default scenario's values as the defaults shown in `--help`.

use braver_sim::scenario::Scenario;
use braver_sim::scenario::overrides::{Kind, OVERRIDES, OptionError, Override, Value};
use clap::{Arg, ArgAction, ArgMatches, Command, value_parser};

/// The options given on the command line, in the table's order.
#[derive(Debug, Clone, Default)]
pub struct OverrideArgs {
    /// Each given option and its value.
    pub given: Vec<(&'static Override, Value)>,
}

impl OverrideArgs {
    /// Sets every given option on `scenario`.
    pub fn apply(&self, scenario: &mut Scenario) -> Result<(), OptionError> {
        for (o, v) in &self.given {
            o.set(scenario, v.clone())?;
        }
        Ok(())
    }
}

impl clap::FromArgMatches for OverrideArgs {
    fn from_arg_matches(matches: &ArgMatches) -> Result<Self, clap::Error> {
        let mut args = Self::default();
        args.update_from_arg_matches(matches)?;
        Ok(args)
    }

    fn update_from_arg_matches(&mut self, m: &ArgMatches) -> Result<(), clap::Error> {
        for o in &OVERRIDES {
            let id = o.keyword;
            let value = match o.kind {
                Kind::Switch(set) => m.get_flag(id).then_some(Value::Bool(set)),
                Kind::Number => m.get_one::<f64>(id).map(|x| Value::Number(*x)),
                Kind::Integer => m.get_one::<u64>(id).map(|n| Value::Integer(*n)),
                Kind::Choice(_) => m.get_one::<String>(id).map(|s| Value::Name(s.clone())),
                Kind::Triple => match m.get_many::<f64>(id) {
                    None => None,
                    Some(values) => {
                        let v: Vec<f64> = values.copied().collect();
                        let [n, e, d] = v[..] else {
                            return Err(clap::Error::raw(
                                clap::error::ErrorKind::InvalidValue,
                                format!(
                                    "{} takes three numbers north,east,down in {}, got {v:?}\n",
                                    o.flag, o.unit
                                ),
                            ));
                        };
                        Some(Value::Triple([n, e, d]))
                    }
                },
            };
            if let Some(v) = value {
                self.given.retain(|(g, _)| g.keyword != id);
                self.given.push((o, v));
            }
        }
        Ok(())
    }
}

impl clap::Args for OverrideArgs {
    fn augment_args(cmd: Command) -> Command {
        let defaults = Scenario::default();
        OVERRIDES.iter().fold(cmd, |cmd, o| {
            let unit = if o.unit.is_empty() {
                String::new()
            } else {
                format!(", {}", o.unit)
            };
            let shown = match o.kind {
                Kind::Switch(_) => String::new(),
                _ => format!(" [default: {}]", o.get(&defaults)),
            };
            let arg = Arg::new(o.keyword)
                .long(&o.flag[2..])
                .help(format!("{}{unit}{shown}", o.doc));
            let arg = match o.kind {
                Kind::Number => arg
                    .value_parser(value_parser!(f64))
                    .allow_negative_numbers(true)
                    .value_name("X"),
                Kind::Integer => arg
                    .value_parser(value_parser!(u64))
                    .allow_negative_numbers(true)
                    .value_name("N"),
                Kind::Switch(_) => arg.action(ArgAction::SetTrue),
                Kind::Choice(_) => arg.value_name("NAME"),
                Kind::Triple => arg
                    .value_parser(value_parser!(f64))
                    .value_delimiter(',')
                    .allow_hyphen_values(true)
                    .value_name("N,E,D"),
            };
            cmd.arg(arg)
        })
    }

    fn augment_args_for_update(cmd: Command) -> Command {
        Self::augment_args(cmd)
    }
}
