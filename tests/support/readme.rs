//! The README's code lines, as the README tests read them.

/// README.md.
pub fn text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).expect("README.md")
}

/// The indented code lines (four spaces stripped), with their line numbers.
pub fn code_lines(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .filter_map(|(i, l)| l.strip_prefix("    ").map(|c| (i + 1, c.to_string())))
        .collect()
}

/// A command line without its trailing `# comment`.
pub fn without_comment(line: &str) -> &str {
    line.find("  #").map_or(line, |i| &line[..i]).trim_end()
}

/// What the README prints below the command at `lines[i]`: the code lines right below it, up
/// to a blank line, a gap in the line numbers or the next `$` command.
pub fn shown_below(lines: &[(usize, String)], i: usize) -> Vec<&str> {
    let n = lines[i].0;
    lines[i + 1..]
        .iter()
        .enumerate()
        .take_while(|(k, (m, l))| *m == n + 1 + k && !l.starts_with("$ ") && !l.is_empty())
        .map(|(_, (_, l))| l.as_str())
        .collect()
}
