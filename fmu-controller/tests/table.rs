//! The README's variable table is the one generated from the declarations.

/// The README holds the current generated table (one row per declaration).
#[test]
fn readme_lists_every_variable() {
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).unwrap();
    let table = hydroarm_controller::markdown_table().unwrap();
    assert!(
        readme.contains(&table),
        "README.md's variable table is out of date: regenerate it with\n  cargo run --release -p hydroarm-fmu-controller --example controller_variable_table\n"
    );
    for name in
        ["`q[1..7]`", "`cyl{i}.F`, i = 2..6", "`F_RL[1..7]`", "`rl_layer[1..7]`", "`wp[8].q[1..7]`", "`t_seg[7]`"]
    {
        assert!(readme.contains(name), "{name} not in README");
    }
}
