//! The variable table of a README, one row per declaration (an array is one row), generated
//! from the declarations so that a README test can check it is current.
use crate::model::FmuModel;
use crate::table::Table;
use crate::variable::{Kind, Variable};

/// `x` as the XML writes it (shortest round-trip form).
fn num(x: f64) -> String {
    x.to_string()
}

fn start_text(v: &Variable) -> Option<String> {
    match &v.kind {
        Kind::Real { start, .. } => start.map(num),
        Kind::Integer { start, .. } | Kind::Enumeration { start, .. } => start.map(|s| s.to_string()),
        Kind::Boolean { start } => start.map(|s| s.to_string()),
        Kind::String { start } => start.as_ref().map(|s| format!("\"{s}\"")),
    }
}

fn type_text(v: &Variable) -> String {
    match &v.kind {
        Kind::Real { .. } => "Real".into(),
        Kind::Integer { .. } => "Integer".into(),
        Kind::Enumeration { declared_type, .. } => declared_type.to_string(),
        Kind::Boolean { .. } => "Boolean".into(),
        Kind::String { .. } => "String".into(),
    }
}

fn range_text(v: &Variable) -> String {
    let (min, max) = match &v.kind {
        Kind::Real { min, max, .. } => (min.map(num), max.map(num)),
        Kind::Integer { min, max, .. } => (min.map(|x| x.to_string()), max.map(|x| x.to_string())),
        _ => (None, None),
    };
    match (min, max) {
        (None, None) => String::new(),
        (a, b) => format!("{} .. {}", a.unwrap_or_default(), b.unwrap_or_default()),
    }
}

/// The markdown table of `M`'s variables: name (arrays as `q[1..7]`, or the name pattern
/// with its element numbers), value references, type, causality, variability, unit, start
/// (one value, or the elements' in order), range, description (`{i}`: the element number).
pub fn markdown_table<M: FmuModel>() -> Result<String, String> {
    let t = Table::<M>::new().map_err(|e| e.join("; "))?;
    let mut s = String::from(
        "| name | vr | type | causality | variability | unit | start | range | description |\n\
         |---|---|---|---|---|---|---|---|---|\n",
    );
    let mut k = 0;
    while k < t.vars.len() {
        let di = t.places[k].0;
        let d = &t.decls[di as usize];
        let n = t.places[k..].iter().take_while(|p| p.0 == di).count();
        let (first, last) = (&t.vars[k], &t.vars[k + n - 1]);
        let name = match d.len {
            None => format!("`{}`", d.name),
            Some(_) if d.name.contains("{i}") => format!("`{}`, i = {}..{}", d.name, d.first, d.first + n - 1),
            Some(_) => format!("`{}[{}..{}]`", d.name, d.first, d.first + n - 1),
        };
        let vr = if n == 1 { first.vr.to_string() } else { format!("{}..{}", first.vr, last.vr) };
        let starts: Vec<String> = t.vars[k..k + n].iter().filter_map(start_text).collect();
        let start = if starts.iter().all(|x| *x == starts[0]) {
            starts.first().cloned().unwrap_or_default()
        } else {
            starts.join(", ")
        };
        let unit = match &first.kind {
            Kind::Real { unit, .. } => unit.unwrap_or(""),
            _ => "",
        };
        let description = d.description.replace("{i}", "i").replace('|', "\\|");
        s.push_str(&format!(
            "| {name} | {vr} | {} | {} | {} | {unit} | {start} | {} | {description} |\n",
            type_text(first),
            first.causality.as_str(),
            first.variability.as_str(),
            range_text(first),
        ));
        k += n;
    }
    Ok(s)
}
