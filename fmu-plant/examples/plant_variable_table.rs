//! Print the README's variable table (markdown), generated from the declarations.
fn main() {
    print!("{}", hydroarm_plant::markdown_table().expect("valid declarations"));
}
