//! Type errors in the lesson's words: serde says `invalid type: string "heavy", expected f64`;
//! the author wants `body "bob": mass must be a number (it is the string "heavy")`.
//!
//! Only on an error is the text parsed a second time, into toml's spanned document, to find the
//! key whose value the error's span points at and the table (with its body or spring) it is in.

use std::ops::Range;

use toml::Spanned;
use toml::de::{DeTable, DeValue};

/// One step of the way from the document to a value: a key of a table or an item of a list.
enum Step<'a> {
    Key(&'a str),
    Item(usize),
}

/// The message for a wrong type at `span`, or `None` when `message` is not a type error or the
/// value cannot be found (then toml's message stands).
pub(super) fn wrong_type(text: &str, span: &Range<usize>, message: &str) -> Option<String> {
    // Serde's words for a wrong type: a field's, an enum's given no string, an untagged enum's
    // (`value`) given neither of its kinds.
    let wrong = message.starts_with("invalid type:")
        || message == "wanted string or table"
        || message.starts_with("data did not match any variant of untagged enum");
    if !wrong {
        return None;
    }
    let document = DeTable::parse(text).ok()?;
    let document = document.get_ref();
    let mut path = Vec::new();
    let value = document
        .iter()
        .find_map(|(k, v)| within(k.get_ref(), v, span, &mut path))?;
    let (key, what) = match path.as_slice() {
        [.., Step::Key(key), Step::Item(i)] => {
            (*key, format!("item {} is {}", i + 1, describe(value)))
        }
        [.., Step::Key(key)] => (*key, format!("it is {}", describe(value))),
        _ => return None,
    };
    let owner = owner(document, &path).unwrap_or_default();
    Some(format!("{owner}{key} must be {} ({what})", expected(key)?))
}

/// The deepest value, `key`'s `value` or one inside it, whose span holds `span`, with the way to
/// it in `path`. A table's span is only its header, so its keys are searched one by one; lists are
/// entered only where the schema has lists (`[[lesson]]` is one value, wrong as a whole).
fn within<'t, 'i>(
    key: &'t str,
    value: &'t Spanned<DeValue<'i>>,
    span: &Range<usize>,
    path: &mut Vec<Step<'t>>,
) -> Option<&'t Spanned<DeValue<'i>>> {
    path.push(Step::Key(key));
    let inner = match value.get_ref() {
        DeValue::Table(table) => table
            .iter()
            .find_map(|(k, v)| within(k.get_ref(), v, span, path)),
        DeValue::Array(items) if is_list(key) || is_array_of_tables(key) => {
            items.iter().enumerate().find_map(|(i, item)| {
                path.push(Step::Item(i));
                let found = match item.get_ref() {
                    DeValue::Table(table) => table
                        .iter()
                        .find_map(|(k, v)| within(k.get_ref(), v, span, path)),
                    _ => None,
                }
                .or_else(|| holds(item, span).then_some(item));
                if found.is_none() {
                    path.pop();
                }
                found
            })
        }
        _ => None,
    };
    let found = inner.or_else(|| holds(value, span).then_some(value));
    if found.is_none() {
        path.pop();
    }
    found
}

fn holds(value: &Spanned<DeValue>, span: &Range<usize>) -> bool {
    value.span().start <= span.start && span.end <= value.span().end
}

/// The schema's arrays of tables.
fn is_array_of_tables(key: &str) -> bool {
    matches!(key, "body" | "spring" | "chain" | "expect")
}

/// Keys whose value is a list, so that an item of theirs is named as an item.
fn is_list(key: &str) -> bool {
    matches!(key, "position" | "velocity" | "gravity" | "between")
}

/// "body \"bob\": ", "spring \"a\"–\"b\": ", "chain \"a\"–\"b\": ", "expectation: ": the words
/// validation uses.
fn owner(document: &DeTable, path: &[Step]) -> Option<String> {
    let [Step::Key(table), Step::Item(i), ..] = path else {
        return None;
    };
    match *table {
        "body" | "spring" | "chain" => {}
        "expect" => return Some("expectation: ".into()),
        _ => return None,
    }
    let entry = document
        .iter()
        .find(|(k, _)| k.get_ref() == table)?
        .1
        .get_ref()
        .get(*i)?
        .get_ref();
    let text = |key: &str| entry.get(key)?.get_ref().as_str().map(|s| format!("{s:?}"));
    match *table {
        "body" => Some(format!("body {}: ", text("name")?)),
        _ => {
            let (a, b) = match entry.get("between") {
                Some(ends) => {
                    let ends = ends.get_ref();
                    let end = |i| ends.get(i)?.get_ref().as_str().map(|s| format!("{s:?}"));
                    (end(0)?, end(1)?)
                }
                None => (text("from")?, text("to")?),
            };
            Some(format!("{table} {a}–{b}: "))
        }
    }
}

/// What a key of the schema holds, in the words of docs/lessons.md.
fn expected(key: &str) -> Option<&'static str> {
    Some(match key {
        "dt" | "duration" | "drag" | "mass" | "stiffness" | "rest_length" | "damping" | "at"
        | "tolerance" | "below" | "above" => "a number",
        "dimensions" | "count" | "steps" => "a whole number",
        "integrator" => "a method's name or \"all\", a string",
        "versus" => "a method's name, a string",
        "quantity" => "a quantity's name, a string",
        "value" => "a number, or true or false for quantity \"overflowed\"",
        "position" | "velocity" | "gravity" => "a list of numbers",
        "between" => "a list of two body names",
        "id" | "title" | "summary" | "text" | "name" | "from" | "to" => "a string",
        "fixed" => "true or false",
        "view" => "one of \"xy\", \"phase\" and \"xt\"",
        "exact" => "\"free-fall\" or \"harmonic\"",
        "lesson" | "sim" => "one table ([lesson], [sim])",
        "body" | "spring" | "chain" | "expect" => "an array of tables",
        _ => return None,
    })
}

/// A value as the author wrote it: `the string "heavy"`, `the number 1.5`, `a table`.
fn describe(value: &Spanned<DeValue>) -> String {
    match value.get_ref() {
        DeValue::String(s) => format!("the string {s:?}"),
        DeValue::Integer(n) => format!("the whole number {}", n.as_str()),
        DeValue::Float(x) => format!("the number {}", x.as_str()),
        DeValue::Boolean(b) => b.to_string(),
        DeValue::Datetime(d) => format!("the date-time {d}"),
        DeValue::Array(items) if items.iter().all(|v| v.get_ref().as_table().is_some()) => {
            "an array of tables".into()
        }
        DeValue::Array(_) => "a list".into(),
        DeValue::Table(_) => "a table".into(),
    }
}
