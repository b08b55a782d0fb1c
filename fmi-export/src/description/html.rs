//! documentation/index.html: the model and a table of every variable.
use crate::model::FmuModel;
use crate::variable::Kind;

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// documentation/index.html: the model and a table of every variable.
pub fn documentation_html<M: FmuModel>() -> Result<String, String> {
    let (info, vars) = (M::info(), super::variables::<M>()?);
    let guid = super::guid_of(&info, &vars)?;
    let mut h = String::new();
    h.push_str("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>");
    h.push_str(&esc(info.model_name));
    h.push_str("</title><style>table{border-collapse:collapse}td,th{border:1px solid #999;padding:2px 6px;font-family:sans-serif;font-size:90%}</style></head><body>\n");
    h.push_str(&format!(
        "<h1>{}</h1>\n<p>{}</p>\n<p>FMI 2.0 Co-Simulation, model identifier <code>{}</code>, GUID <code>{}</code>, version {}.</p>\n",
        esc(info.model_name),
        esc(info.description),
        esc(info.model_identifier),
        esc(&guid),
        esc(info.version)
    ));
    h.push_str(&format!(
        "<p>Default experiment: start {} s, stop {} s, step {} s. Variable communication step size: {}.</p>\n",
        info.start_time, info.stop_time, info.step_size, info.can_handle_variable_step
    ));
    for t in &info.enum_types {
        h.push_str(&format!("<h2>Enumeration {}</h2>\n<p>{}</p>\n<ul>\n", esc(t.name), esc(t.description)));
        for (n, v, d) in &t.items {
            h.push_str(&format!("<li><code>{}</code> = {v}: {}</li>\n", esc(n), esc(d)));
        }
        h.push_str("</ul>\n");
    }
    h.push_str("<h2>Variables</h2>\n<table>\n<tr><th>name</th><th>vr</th><th>type</th><th>causality</th><th>variability</th><th>initial</th><th>start</th><th>unit</th><th>min</th><th>max</th><th>description</th></tr>\n");
    for v in &vars {
        let (ty, start, unit, min, max) = match &v.kind {
            Kind::Real { start, unit, min, max } => (
                "Real".to_string(),
                start.map(|x| x.to_string()),
                unit.map(str::to_string),
                min.map(|x| x.to_string()),
                max.map(|x| x.to_string()),
            ),
            Kind::Integer { start, min, max } => (
                "Integer".into(),
                start.map(|x| x.to_string()),
                None,
                min.map(|x| x.to_string()),
                max.map(|x| x.to_string()),
            ),
            Kind::Boolean { start } => ("Boolean".into(), start.map(|x| x.to_string()), None, None, None),
            Kind::String { start } => ("String".into(), start.clone(), None, None, None),
            Kind::Enumeration { declared_type, start } => {
                (format!("Enumeration {declared_type}"), start.map(|x| x.to_string()), None, None, None)
            }
        };
        let o = |x: Option<String>| esc(&x.unwrap_or_default());
        h.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            esc(&v.name),
            v.vr,
            esc(&ty),
            v.causality.as_str(),
            v.variability.as_str(),
            v.initial.map(|i| i.as_str()).unwrap_or(""),
            o(start),
            o(unit),
            o(min),
            o(max),
            esc(&v.description)
        ));
    }
    h.push_str("</table>\n</body></html>\n");
    Ok(h)
}
