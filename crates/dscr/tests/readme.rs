//! The README's library example is the crate's doc test: every line of the README's ```rust
//! block stands, in order, in the crate documentation, where `cargo test --doc` runs it.

#[test]
fn the_readme_example_is_the_crate_doc_test() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("../../README.md")).expect("README.md");
    let lib = std::fs::read_to_string(root.join("src/lib.rs")).expect("src/lib.rs");
    let start = readme
        .find("```rust\n")
        .expect("the README has a rust block")
        + 8;
    let block = &readme[start..];
    let block = &block[..block.find("```").expect("the block ends")];
    let doc: Vec<&str> = lib
        .lines()
        .filter_map(|l| l.strip_prefix("//!"))
        .map(|l| l.strip_prefix(' ').unwrap_or(l))
        .collect();
    let mut from = 0;
    for line in block.lines() {
        let found = doc[from..]
            .iter()
            .position(|d| *d == line)
            .unwrap_or_else(|| panic!("README line not in the crate doc (in order): {line:?}"));
        from += found + 1;
    }
}
