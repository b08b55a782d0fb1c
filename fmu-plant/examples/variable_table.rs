//! Print the README's variable table (markdown) from the FMU's variable table:
//! `cargo run --release -p hydroarm-fmu-plant --example variable_table`.
fn main() {
    print!("{}", hydroarm_plant::variables::markdown_table());
}
