//! What parsing a lesson file may cost, counted from toml's parser events before toml builds a
//! thing: a number or a string costs about 150 bytes once built, a list that holds anything
//! about 500, a table about 1.3 KiB, and a dotted key opens a table in two bytes
//! (`{a.b.c.d.e.f.g.h.i.j=1}`: 10 tables in 24 bytes), so that 4 MiB of them once took 2 GB.

use toml_parser::parser::{EventReceiver, parse_document};
use toml_parser::{ErrorSink, Span};

use super::LessonError;
use super::source::Source;

/// The most a lesson file may hold, counting each number, string, boolean or date as 1, each
/// list as [`LIST_COST`] and each table as [`TABLE_COST`]: as many numbers as a 4 MiB file of
/// one dense array holds, whose parse peaks at 314 MiB, the most of any shape measured within
/// this budget (docs/lessons.md, "Limits"). A 4 MiB file of the shortest bodies counts 1.4 M.
pub const PARSE_BUDGET: usize = 1 << 21;

/// A list costs about three numbers.
pub const LIST_COST: usize = 3;

/// A table (a `[header]` or `[[header]]`, an inline table, each part of a dotted key but the
/// last) costs about nine numbers.
pub const TABLE_COST: usize = 9;

/// Counts what the source holds; refuses it at the first value or table beyond
/// [`PARSE_BUDGET`]. Syntax errors are left to toml, whose messages say them.
pub(super) fn within(src: &Source) -> Result<(), LessonError> {
    match counted(src.text).beyond {
        None => Ok(()),
        Some(offset) => Err(src.error(
            offset..offset,
            format!(
                "the file holds more than a lesson file may: {PARSE_BUDGET} numbers, a list \
                 counting as {LIST_COST} and a table as {TABLE_COST} (a [header], an inline table, \
                 each dot of a dotted key); this is the first beyond"
            ),
        )),
    }
}

fn counted(text: &str) -> Count {
    let tokens = toml_parser::Source::new(text).lex().into_vec();
    let mut count = Count {
        spent: 0,
        beyond: None,
    };
    parse_document(&tokens, &mut count, &mut ());
    count
}

struct Count {
    spent: usize,
    beyond: Option<usize>,
}

impl Count {
    /// Spends `cost` on what begins at `span`; past the budget, counting stops (the parse goes
    /// on, unheard).
    fn spend(&mut self, cost: usize, span: Span) {
        if self.beyond.is_none() {
            self.spent += cost;
            if self.spent > PARSE_BUDGET {
                self.beyond = Some(span.start());
            }
        }
    }
}

impl EventReceiver for Count {
    fn std_table_open(&mut self, span: Span, _error: &mut dyn ErrorSink) {
        self.spend(TABLE_COST, span);
    }

    fn array_table_open(&mut self, span: Span, _error: &mut dyn ErrorSink) {
        self.spend(TABLE_COST, span);
    }

    fn inline_table_open(&mut self, span: Span, _error: &mut dyn ErrorSink) -> bool {
        self.spend(TABLE_COST, span);
        true
    }

    // Each dot of a dotted key opens (or reopens) a table: counted whether or not it is new.
    fn key_sep(&mut self, span: Span, _error: &mut dyn ErrorSink) {
        self.spend(TABLE_COST, span);
    }

    fn array_open(&mut self, span: Span, _error: &mut dyn ErrorSink) -> bool {
        self.spend(LIST_COST, span);
        true
    }

    fn scalar(
        &mut self,
        span: Span,
        _encoding: Option<toml_parser::decoder::Encoding>,
        _error: &mut dyn ErrorSink,
    ) {
        self.spend(1, span);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_and_tables_are_counted() {
        let spent = |text: &str| counted(text).spent;
        // Tables: [a], [[b]] twice, the dot of d.e and two inline tables; 1.5, the list and 1.
        assert_eq!(
            spent("[a]\nx = 1.5\n[[b]]\n[[b]]\nc = [{d.e = 1}, {}]\n"),
            6 * TABLE_COST + LIST_COST + 2
        );
        // Dots and brackets in strings and comments are no tables.
        assert_eq!(
            spent("s = \"a.b{c}[d]\" # e.f {g}\nt = [1, 2.5e3]\n"),
            LIST_COST + 3
        );
    }

    #[test]
    fn the_first_value_beyond_the_budget_is_located() {
        let numbers = PARSE_BUDGET - LIST_COST;
        let text = "x = [".to_owned() + &"1,".repeat(numbers + 1) + "]";
        assert_eq!(counted(&text).beyond, Some(5 + 2 * numbers));
        let text = "x = [".to_owned() + &"1,".repeat(numbers) + "]";
        assert_eq!(counted(&text).beyond, None);
    }
}
