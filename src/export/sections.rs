//! Marked sections of a generated Markdown document: a document and a section between `<!-- NAME:begin ... -->` and `<!-- NAME:end -->` markers in; the document with the section replaced (or appended), or the section found, out.
//!
//! docs/TRADEOFFS.md is written by two commands: `comb bench --tradeoffs` writes the whole guide and keeps the
//! ground-truth section that `comb ground-truth table --tradeoffs` writes into it.

/// The section of docs/TRADEOFFS.md that `comb ground-truth table --tradeoffs` writes.
pub const GROUND_TRUTH: &str = "ground-truth";

/// The begin marker's prefix of section `name` (the rest of the marker is a comment saying who writes it).
fn begin(name: &str) -> String {
    format!("<!-- {name}:begin")
}

/// The end marker of section `name`.
pub fn end(name: &str) -> String {
    format!("<!-- {name}:end -->")
}

/// Section `name` of `doc`, markers included, if it has one.
pub fn find<'a>(doc: &'a str, name: &str) -> Option<&'a str> {
    let (b, e) = (begin(name), end(name));
    let a = doc.find(&b)?;
    let z = doc[a..].find(&e)? + a;
    Some(&doc[a..z + e.len()])
}

/// `doc` with its section `name` replaced by `section` (which carries its own markers), or `section` appended.
pub fn splice(doc: &str, name: &str, section: &str) -> String {
    match find(doc, name) {
        Some(old) => doc.replacen(old, section.trim_end(), 1),
        None => format!("{}\n\n{}\n", doc.trim_end(), section.trim_end()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splice_replaces_the_section_and_keeps_the_rest() {
        let s = |body: &str| format!("<!-- gt:begin (by x) -->\n{body}\n<!-- gt:end -->\n");
        let first = splice("# Doc\n\ntext\n", "gt", &s("A"));
        assert!(first.starts_with("# Doc\n\ntext\n\n"), "{first}");
        assert_eq!(find(&first, "gt"), Some(s("A").trim_end()));
        let second = splice(&format!("{first}\n## After\n"), "gt", &s("B"));
        assert!(
            second.contains("\nB\n") && !second.contains("\nA\n") && second.contains("## After"),
            "{second}"
        );
        assert_eq!(find("no section", "gt"), None);
    }
}
