//! Cutting generated parts out of Markdown documents: the sections left out of a check and
//! the README's generated blocks.

/// The text of a document without the section headed `heading` (up to the next `## `).
pub fn without_section(markdown: &str, heading: &str) -> String {
    let mut out = String::new();
    let mut skipping = false;
    for line in markdown.lines() {
        if line.starts_with("## ") {
            skipping = line.trim() == heading;
        }
        if !skipping {
            out.push_str(line);
            out.push('\n');
        }
    }
    out
}

/// The Markdown between `<!-- generated:NAME -->` and `<!-- end:NAME -->` of a document.
pub fn generated_block<'a>(document: &'a str, name: &str) -> Option<&'a str> {
    let start_tag = format!("<!-- generated:{name} -->");
    let end_tag = format!("<!-- end:{name} -->");
    let start = document.find(&start_tag)? + start_tag.len();
    let end = document[start..].find(&end_tag)? + start;
    Some(document[start..end].trim_matches('\n'))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sections_and_blocks_are_cut_where_marked() {
        let doc = "# T\n## 1. A\na\n## 9. Cost\nt 1 s\n## 10. B\nb\n";
        assert_eq!(
            without_section(doc, "## 9. Cost"),
            "# T\n## 1. A\na\n## 10. B\nb\n"
        );
        let readme = "x\n<!-- generated:static -->\n| a |\n<!-- end:static -->\ny";
        assert_eq!(generated_block(readme, "static"), Some("| a |"));
        assert_eq!(generated_block(readme, "other"), None);
    }
}
