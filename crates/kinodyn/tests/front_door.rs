//! The quickstart example is the code the README (the crate's front page)
//! shows, so the doc test of the README runs it.

#[test]
fn the_readme_shows_the_quickstart_example() {
    let dir = env!("CARGO_MANIFEST_DIR");
    let example = std::fs::read_to_string(format!("{dir}/examples/quickstart.rs")).unwrap();
    let readme = std::fs::read_to_string(format!("{dir}/README.md")).unwrap();
    let code = &example[example.find("use kinodyn::prelude::*;").unwrap()..];
    assert!(
        readme.contains(&format!("```rust\n{code}```")),
        "the README's quickstart differs from examples/quickstart.rs:\n{code}"
    );
}
