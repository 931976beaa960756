//! Generated artefacts are what the code computes: the paper study is run again and
//! `docs/paper-reproduction.md` (all but its timing section) and the README's generated blocks
//! must equal what it renders. Regenerate with
//! `cargo run --release --example paper_study > docs/paper-reproduction.md` and copy the
//! README blocks this test prints on failure.

use boomcuf::studies::markdown::{generated_block, without_section};
use boomcuf::studies::paper::{PaperStudy, COST_HEADING};

fn image(omega: f64, delta: f64) -> String {
    format!("img/campbell_w{omega}_d{delta}.svg")
}

/// The first differing lines of two texts, for the failure message.
fn first_differences(committed: &str, generated: &str) -> String {
    let mut out = String::new();
    let (a, b): (Vec<&str>, Vec<&str>) = (committed.lines().collect(), generated.lines().collect());
    for i in 0..a.len().max(b.len()) {
        let (x, y) = (
            a.get(i).copied().unwrap_or(""),
            b.get(i).copied().unwrap_or(""),
        );
        if x != y {
            out.push_str(&format!(
                "line {}:\n  committed: {x}\n  generated: {y}\n",
                i + 1
            ));
            if out.len() > 4000 {
                break;
            }
        }
    }
    out
}

#[test]
fn committed_paper_reproduction_and_readme_tables_are_what_the_code_computes() {
    let root = env!("CARGO_MANIFEST_DIR");
    let study = PaperStudy::run(2).expect("the paper study runs");

    let committed = std::fs::read_to_string(format!("{root}/docs/paper-reproduction.md"))
        .expect("docs/paper-reproduction.md");
    let generated = study.markdown(&image);
    let (committed, generated) = (
        without_section(&committed, COST_HEADING),
        without_section(&generated, COST_HEADING),
    );
    assert!(
        committed == generated,
        "docs/paper-reproduction.md is stale (regenerate it with `cargo run --release \
         --example paper_study > docs/paper-reproduction.md`):\n{}",
        first_differences(&committed, &generated)
    );

    let readme = std::fs::read_to_string(format!("{root}/README.md")).expect("README.md");
    let mut stale = String::new();
    for (name, block) in study.readme_blocks() {
        match generated_block(&readme, name) {
            Some(text) if text == block.trim_matches('\n') => {}
            Some(text) => stale.push_str(&format!(
                "README block `{name}` is stale:\n{}\nregenerated:\n{block}\n",
                first_differences(text, &block)
            )),
            None => stale.push_str(&format!(
                "README has no block `<!-- generated:{name} -->`; it should be:\n{block}\n"
            )),
        }
    }
    assert!(stale.is_empty(), "{stale}");
}
