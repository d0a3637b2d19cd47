//! Which characters of a lesson (or of a file's name) may reach a terminal as they are: not the
//! C0 and C1 controls (ESC, BEL, CSI steer the terminal), and not the invisible format
//! characters (Unicode's Cf category, with the line and paragraph separators), which reorder
//! (U+202E), hide or join text where no one can see it.

/// Whether `c` is a control or an invisible format character: refused in a lesson's text and
/// escaped in every message.
fn is_unprintable(c: char) -> bool {
    c.is_control() || is_format(c)
}

/// Unicode's Cf (format) category, as of Unicode 16, and the line and paragraph separators
/// U+2028 (Zl) and U+2029 (Zp), which break a line where a terminal does not.
fn is_format(c: char) -> bool {
    matches!(
        c as u32,
        0x00AD
            | 0x0600..=0x0605
            | 0x061C
            | 0x06DD
            | 0x070F
            | 0x0890..=0x0891
            | 0x08E2
            | 0x180E
            | 0x200B..=0x200F
            | 0x2028..=0x202E
            | 0x2060..=0x2064
            | 0x2066..=0x206F
            | 0xFEFF
            | 0xFFF9..=0xFFFB
            | 0x110BD
            | 0x110CD
            | 0x13430..=0x1343F
            | 0x1BCA0..=0x1BCA3
            | 0x1D173..=0x1D17A
            | 0xE0001
            | 0xE0020..=0xE007F
    )
}

/// "control character" or "format character", for a message that names one.
pub(super) fn kind(c: char) -> &'static str {
    if c.is_control() {
        "control character"
    } else {
        "invisible format character"
    }
}

/// The zero-width joiner, which joins emoji into one (👩‍💻): the one format character a lesson's
/// text may hold, between two emoji.
const ZERO_WIDTH_JOINER: char = '\u{200D}';

/// Whether `c` is an emoji that a zero-width joiner may join: the pictographic blocks
/// (U+1F000–U+1FAFF; U+2600–U+27BF, ☀ to ➿; U+2B00–U+2BFF) and, before the joiner, the
/// emoji presentation selector U+FE0F (❤️‍🔥).
fn joins(c: char) -> bool {
    matches!(c as u32, 0x1F000..=0x1FAFF | 0x2600..=0x27BF | 0x2B00..=0x2BFF | 0xFE0F)
}

/// The first character of `text` that may not be shown, with its byte offset: a control or
/// format character, but for the newlines and tabs of `multiline` text (and a CRLF file's CR
/// before its newline) and a zero-width joiner between two emoji.
pub(super) fn first_unprintable(text: &str, multiline: bool) -> Option<(usize, char)> {
    let mut previous = None;
    let mut chars = text.char_indices().peekable();
    while let Some((i, c)) = chars.next() {
        let next = chars.peek().map(|&(_, n)| n);
        let allowed = match c {
            '\n' | '\t' => multiline,
            '\r' => multiline && next == Some('\n'),
            ZERO_WIDTH_JOINER => previous.is_some_and(joins) && next.is_some_and(joins),
            _ => !is_unprintable(c),
        };
        if !allowed {
            return Some((i, c));
        }
        previous = Some(c);
    }
    None
}

/// `text` with every control and format character escaped (`\u{1b}`, `\n`, `\u{202e}`): lesson
/// content or a file's name quoted in a message can then never steer the terminal it is printed
/// on, nor reorder the line.
pub fn escape_controls(text: &str) -> String {
    let mut escaped = String::with_capacity(text.len());
    for c in text.chars() {
        if c.is_control() {
            escaped.extend(c.escape_debug());
        } else if is_format(c) {
            escaped.extend(c.escape_unicode());
        } else {
            escaped.push(c);
        }
    }
    escaped
}

/// A path as messages print it: [`escape_controls`] of its text (a name that is not UTF-8 shows
/// U+FFFD where its bytes are not).
pub fn escape_path(path: &std::path::Path) -> String {
    escape_controls(&path.to_string_lossy())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn format_characters_are_unprintable_and_escaped() {
        for c in [
            '\u{202E}',
            '\u{202C}',
            '\u{200D}',
            '\u{2028}',
            '\u{2029}',
            '\u{2066}',
            '\u{2069}',
            '\u{200B}',
            '\u{FEFF}',
            '\u{AD}',
            '\u{E0041}',
        ] {
            let text = format!("a{c}b");
            assert_eq!(first_unprintable(&text, true), Some((1, c)), "{c:?}");
            let escaped = escape_controls(&text);
            assert_eq!(escaped, format!("a\\u{{{:x}}}b", c as u32));
        }
        assert_eq!(
            escape_controls("a\u{1b}]0;x\u{7}\n"),
            "a\\u{1b}]0;x\\u{7}\\n"
        );
        assert_eq!(first_unprintable("é ü ∑ 中文 🙂", false), None);
    }

    #[test]
    fn a_joiner_is_allowed_only_inside_an_emoji_sequence() {
        for emoji in ["👨‍👩‍👧", "❤️‍🔥", "🏳️‍🌈", "👩🏽‍💻"] {
            assert_eq!(first_unprintable(emoji, false), None, "{emoji}");
        }
        for text in [
            "a\u{200D}b",
            "🙂\u{200D}",
            "\u{200D}🙂",
            "🙂\u{200D}\u{200D}🙂",
        ] {
            let at = first_unprintable(text, false).map(|(_, c)| c);
            assert_eq!(at, Some('\u{200D}'), "{text:?}");
        }
    }

    #[test]
    fn newlines_and_tabs_only_in_multiline_text() {
        assert_eq!(first_unprintable("a\r\n\tb", true), None);
        assert_eq!(first_unprintable("a\rb", true), Some((1, '\r')));
        assert_eq!(first_unprintable("a\nb", false), Some((1, '\n')));
    }
}
