//! What a flag's value may be: the parsers and value types the subcommands share, the methods'
//! built from the core's list of methods and their names.

use std::sync::LazyLock;

use clap::builder::{
    EnumValueParser, PossibleValue, PossibleValuesParser, StringValueParser, TypedValueParser,
};
use clap::{Args, ValueEnum};

use crate::core::integrator::DEFAULT_SUBSTEPS;
use crate::core::{ContactModel, Integrator, VerletStart};
use crate::lesson::{MAX_BODIES, SMALLEST_POSITIVE};
use crate::scene::MAX_STEPS;

/// The explicit methods by name, comma-separated: the report's default (the stiff methods are
/// swept when asked for).
pub(super) static EXPLICIT_METHODS: LazyLock<String> =
    LazyLock::new(|| listed(&Integrator::EXPLICIT));

/// The width of a table's column of method names: the longest of `methods`' names and a space,
/// and at least 14 ("integrator" and room), so that the explicit methods' tables keep their
/// layout.
pub(super) fn method_column(methods: impl IntoIterator<Item = Integrator>) -> usize {
    methods
        .into_iter()
        .map(|m| m.name().chars().count() + 1)
        .fold(14, usize::max)
}

fn listed(methods: &[Integrator]) -> String {
    let names: Vec<&str> = methods.iter().map(|m| m.name()).collect();
    names.join(",")
}

/// One method named on the command line, or `all` (the three).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MethodChoice {
    One(Integrator),
    All,
}

/// `--substeps`: XPBD's substeps a step, for the commands that take a list of methods.
#[derive(Clone, Copy, Debug, Args)]
pub struct Substeps {
    /// XPBD's substeps a step (each one projection of every spring).
    #[arg(long = "substeps", value_name = "N", default_value_t = DEFAULT_SUBSTEPS, value_parser = clap::value_parser!(u32).range(1..=10_000))]
    pub count: u32,
}

/// "xpbd: 20 substeps a step", for a table of `methods` that has XPBD.
pub(super) fn substeps_line(methods: impl IntoIterator<Item = Integrator>) -> Option<String> {
    methods.into_iter().find_map(|method| match method {
        Integrator::Xpbd { substeps } => {
            Some(format!("{}: {substeps} substeps a step", method.name()))
        }
        _ => None,
    })
}

impl MethodChoice {
    /// The methods a comma-separated list names, each once, in the order first named; Verlet
    /// started by `start`, XPBD taking `substeps`.
    pub fn integrators(
        choices: &[Self],
        start: VerletStart,
        substeps: Substeps,
    ) -> Vec<Integrator> {
        let mut methods: Vec<Integrator> = Vec::new();
        for choice in choices {
            let named = match *choice {
                Self::One(integrator) => {
                    vec![integrator.starting(start).with_substeps(substeps.count)]
                }
                Self::All => Integrator::all(start).to_vec(),
            };
            for method in named {
                if !methods.contains(&method) {
                    methods.push(method);
                }
            }
        }
        methods
    }
}

/// A table for people, or the same numbers as JSON (`bench` and `stability`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum TableFormat {
    Text,
    Json,
}

/// The panic of a parser built from a list of names, given a name it admitted.
const LISTED: &str = "the parser admits only listed names";

/// A method by its contract name.
pub(super) fn method() -> impl TypedValueParser<Value = Integrator> {
    Named(
        PossibleValuesParser::new(Integrator::EVERY.map(Integrator::name))
            .map(|name| Integrator::from_name(&name).expect(LISTED)),
    )
}

/// A method by its contract name, or `all` (the three).
pub(super) fn method_choice() -> impl TypedValueParser<Value = MethodChoice> {
    let names = Integrator::EVERY
        .map(Integrator::name)
        .into_iter()
        .chain([Integrator::THREE_NAME]);
    Named(
        PossibleValuesParser::new(names)
            .map(|name| Integrator::from_name(&name).map_or(MethodChoice::All, MethodChoice::One)),
    )
}

/// How Verlet starts, by name, each described in `--help`.
pub(super) fn verlet_start() -> impl TypedValueParser<Value = VerletStart> {
    let starts =
        VerletStart::ALL.map(|start| PossibleValue::new(start.name()).help(start.summary()));
    Named(
        PossibleValuesParser::new(starts).map(|name| VerletStart::from_name(&name).expect(LISTED)),
    )
}

/// `--contact`: a contact model by name.
pub(super) fn contact_model() -> impl TypedValueParser<Value = ContactModel> {
    let models =
        ContactModel::ALL.map(|model| PossibleValue::new(model.name()).help(model.summary()));
    Named(
        PossibleValuesParser::new(models).map(|name| ContactModel::from_name(&name).expect(LISTED)),
    )
}

/// A parser of names, for which an empty value (`--integrator verlet,` has one after its
/// comma, `--integrator=` is one) is a bad value like an unknown name (exit 1), where clap's
/// own parser of names takes it for a missing value (exit 2).
#[derive(Clone)]
pub(super) struct Named<P>(P);

/// A choice among a value enum's names, an empty one a bad value (see [`Named`]).
pub(super) fn choice<E: ValueEnum + Clone + Send + Sync + 'static>() -> Named<EnumValueParser<E>> {
    Named(EnumValueParser::new())
}

impl<P: TypedValueParser> TypedValueParser for Named<P> {
    type Value = P::Value;

    fn parse_ref(
        &self,
        command: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<Self::Value, clap::Error> {
        if value.is_empty() {
            // Said as every other bad value is: "invalid value '' for '--flag': …".
            let empty = |_: String| {
                Err::<Self::Value, _>("expected a name, not an empty one (a stray comma?)")
            };
            return StringValueParser::new()
                .try_map(empty)
                .parse_ref(command, arg, value);
        }
        self.0.parse_ref(command, arg, value)
    }

    fn possible_values(&self) -> Option<Box<dyn Iterator<Item = PossibleValue> + '_>> {
        self.0.possible_values()
    }
}

/// The app's theme by name, an empty one a bad value (see [`Named`]).
pub(super) fn theme() -> impl TypedValueParser<Value = crate::palette::Theme> {
    Named(PossibleValuesParser::new(["dark", "light"]).map(|name| name.parse().expect(LISTED)))
}

pub(super) fn step_count(text: &str) -> Result<u64, String> {
    match text.parse::<u64>() {
        Ok(n) if n <= MAX_STEPS => Ok(n),
        _ => Err(format!(
            "expected a whole number of steps from 0 to {MAX_STEPS}"
        )),
    }
}

pub(super) fn sampling_interval(text: &str) -> Result<u64, String> {
    match text.parse::<u64>() {
        Ok(n) if n >= 1 => Ok(n),
        _ => Err("expected a whole number of steps >= 1".into()),
    }
}

/// Bodies of the benchmark chain: as many as a lesson may have (about 140 bytes each).
pub(super) fn body_count(text: &str) -> Result<usize, String> {
    match text.parse::<usize>() {
        Ok(n) if (3..=MAX_BODIES).contains(&n) => Ok(n),
        _ => Err(format!(
            "expected a whole number of bodies from 3 to {MAX_BODIES}"
        )),
    }
}

pub(super) fn bench_steps(text: &str) -> Result<u64, String> {
    match text.parse::<u64>() {
        Ok(n) if (1..=MAX_STEPS).contains(&n) => Ok(n),
        _ => Err(format!(
            "expected a whole number of steps from 1 to {MAX_STEPS}"
        )),
    }
}

pub(super) fn non_negative(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= 0.0 => Ok(x),
        _ => Err("expected a finite number >= 0".into()),
    }
}

pub(super) fn terminal_size(text: &str) -> Result<(u16, u16), String> {
    let parsed = text
        .split_once(['x', 'X'])
        .and_then(|(w, h)| Some((w.parse::<u16>().ok()?, h.parse::<u16>().ok()?)));
    match parsed {
        Some((w, h)) if (1..=1000).contains(&w) && (1..=1000).contains(&h) => Ok((w, h)),
        _ => Err("expected WIDTHxHEIGHT, each from 1 to 1000, e.g. 120x40".into()),
    }
}

/// At most an hour: a recording is for slides, and its size grows with every frame.
pub(super) fn recording_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && (0.0..=3600.0).contains(&x) => Ok(x),
        _ => Err("expected seconds from 0 to 3600".into()),
    }
}

/// A long run of at least 10² periods and at most 10⁹.
pub(super) fn long_periods(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if (100.0..=1e9).contains(&x) => Ok(x),
        _ => Err("expected a number of periods from 100 to 1e9".into()),
    }
}

/// dt or a duration: the rule of a lesson file's (finite, at least [`SMALLEST_POSITIVE`]).
pub(super) fn positive_seconds(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(x) if x.is_finite() && x >= SMALLEST_POSITIVE => Ok(x),
        _ => Err(format!(
            "expected a finite number of seconds, at least {SMALLEST_POSITIVE:e}"
        )),
    }
}
