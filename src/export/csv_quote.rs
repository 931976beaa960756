//! The one CSV quoting rule (RFC 4180) of the crate's CSV files: the Campbell diagram's
//! (`campbell::csv`) and a trade study's table (`trade::table`).
//!
//! Why a function and not the `csv` crate: quoting a field is all either writer needs (their
//! rows are plain `String`s joined by commas and ended by CRLF), and the crate would be a
//! dependency for these few lines; this is the rule both files were written with, so their
//! bytes are unchanged.

/// A text field, quoted (with quotes doubled) when it holds a comma, a quote or a line
/// break; as it is otherwise.
pub fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\r', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}
