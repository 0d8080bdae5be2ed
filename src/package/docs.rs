//! `documentation/index.html` of an FMU: the model's own text (equations, reference) and a
//! table of every variable generated from the same declaration as modelDescription.xml.

use super::{Platform, Standard};
use model_description::{Causality, Kind, ModelDescription};

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn causality(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculated parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
        Causality::Independent => "independent",
    }
}

/// The whole page. `body_html` is the model's hand-written part (trusted HTML from the FMU
/// crate); everything from the description is escaped.
///
/// `(standard, token)` say what the archive is and what identifies its build: ("FMI 2.0",
/// "GUID") or ("FMI 3.0", "instantiationToken"), with `guid` the GUID or the token;
/// `platforms_html` is [`platforms_html`] of the archive's binaries.
pub fn index_html(
    md: &ModelDescription,
    (standard, token): (&str, &str),
    guid: &str,
    body_html: &str,
    platforms_html: &str,
) -> String {
    let rows = variable_rows(md);
    let enums = enumeration_sections(md);
    let de = &md.default_experiment;
    format!(
        r#"<!DOCTYPE html>
<html lang="en">
<head><meta charset="utf-8"><title>{name}</title>
<meta name="viewport" content="width=device-width, initial-scale=1">
<style>
body{{font-family:sans-serif;max-width:60em;margin:auto;padding:0 1em}}
math[display=block]{{margin:0.8em 0;overflow-x:auto;overflow-y:hidden}} mtable{{math-style:normal}} mtd{{padding:0.2em 0.6em 0.2em 0;text-align:left}}
table{{border-collapse:collapse}} td,th{{border:1px solid #999;padding:2px 6px;text-align:left;vertical-align:top;overflow-wrap:anywhere}}
table.variables{{width:100%;table-layout:fixed}} table.variables td:nth-child(2){{text-align:right}}
pre{{background:#f4f4f4;padding:6px;overflow-x:auto}}
</style>
</head>
<body>
<h1>{name}</h1>
<p>{description}</p>
<p>{interfaces}, modelIdentifier <code>{id}</code>, {token} <code>{guid}</code>, version {version}.
Default experiment: {start:?} s to {stop:?} s, communication step {step:?} s.</p>
{platforms_html}
{body_html}
<h2>Variables</h2>
<table class="variables">
<colgroup><col style="width:17%"><col style="width:6%"><col style="width:10%"><col style="width:9%"><col style="width:7%"><col style="width:9%"><col style="width:12%"><col style="width:30%"></colgroup>
<tr><th>name</th><th>value ref.</th><th>causality</th><th>type</th><th>unit</th><th>default</th><th>bounds</th><th>description</th></tr>
{rows}</table>
{enums}
</body>
</html>
"#,
        name = escape(md.model_name),
        description = escape(md.description),
        interfaces = interfaces(md, standard),
        id = escape(md.model_identifier),
        guid = escape(guid),
        version = escape(md.version),
        start = de.start_time,
        stop = de.stop_time,
        step = de.step_size,
    )
}

/// The section that lists the archive's binaries: each platform's file and how the project
/// tests it.
pub fn platforms_html(
    standard: Standard,
    model_identifier: &str,
    platforms: &[Platform],
) -> String {
    let mut items = String::new();
    for p in platforms {
        if let Some(entry) = p.binary_entry(standard, model_identifier) {
            items.push_str(&format!(
                "<li><code>{}</code> ({}): {}</li>\n",
                escape(&entry),
                p.name(),
                escape(p.tested_with())
            ));
        }
    }
    let aarch64 = match standard {
        Standard::Fmi2 => {
            "<p>FMI 2.0 names no aarch64 platform: the aarch64 Linux binary is in the FMI 3.0 \
             archive only.</p>\n"
        }
        Standard::Fmi3 => "",
    };
    format!(
        "<h2>Platforms</h2>\n<p>Binaries, all built from the same sources, exporting the \
         standard's functions only, linked for glibc 2.17 or later on Linux:</p>\n<ul>\n{items}</ul>\n{aarch64}"
    )
}

/// One table row per variable: name, value reference, causality, type, unit, default, bounds,
/// description.
fn variable_rows(md: &ModelDescription) -> String {
    let mut rows = String::new();
    for (vr, v) in md.variables.iter().enumerate() {
        let (ty, unit) = match v.kind {
            Kind::Real { unit } => ("Real", unit.unwrap_or("")),
            Kind::Integer => ("Integer", ""),
            Kind::Boolean => ("Boolean", ""),
            Kind::Enumeration { type_name } => (type_name, ""),
        };
        let start = match (v.start, v.kind) {
            (None, _) => "(calculated)".to_owned(),
            (Some(s), Kind::Boolean) => (s != 0.0).to_string(),
            (Some(s), Kind::Integer | Kind::Enumeration { .. }) => format!("{}", s as i64),
            (Some(s), _) => format!("{s:?}"),
        };
        let bounds = match (v.min, v.max) {
            (None, None) => String::new(),
            (lo, hi) => format!(
                "[{}, {}]",
                lo.map_or("-inf".into(), |x| format!("{x:?}")),
                hi.map_or("inf".into(), |x| format!("{x:?}"))
            ),
        };
        rows.push_str(&format!(
            "<tr><td><code>{}</code></td><td>{vr}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
            escape(v.name),
            causality(v.causality),
            escape(ty),
            escape(unit),
            escape(&start),
            escape(&bounds),
            escape(v.description)
        ));
    }
    rows
}

/// One heading and item list per enumeration type.
fn enumeration_sections(md: &ModelDescription) -> String {
    let mut enums = String::new();
    for e in &md.enumerations {
        enums.push_str(&format!(
            "<h3>{}</h3><p>{}</p><ol>",
            escape(e.name),
            escape(e.description)
        ));
        for (name, d) in e.items {
            enums.push_str(&format!(
                "<li><code>{}</code>: {}</li>",
                escape(name),
                escape(d)
            ));
        }
        enums.push_str("</ol>\n");
    }
    enums
}

/// The interfaces the binary implements, as the description declares them (`standard` is
/// "FMI 2.0" or "FMI 3.0": both archives of an FMU declare the same interfaces).
fn interfaces(md: &ModelDescription, standard: &str) -> String {
    match &md.model_exchange {
        None => format!("{standard} co-simulation"),
        Some(me) => {
            let states: Vec<&str> = md
                .derivatives()
                .map(|(_, _, s)| md.variables[s as usize].name)
                .collect();
            format!(
                "{standard} co-simulation and model exchange (one binary; continuous states {}, \
                 time events only, no event indicators{})",
                escape(&states.join(", ")),
                if me.provides_directional_derivative {
                    ", directional derivatives"
                } else {
                    ""
                }
            )
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{Platform, Standard, interfaces, platforms_html};

    #[test]
    fn the_platforms_section_names_each_binary_of_the_archive() {
        let all = Platform::ALL;
        let fmi2 = platforms_html(Standard::Fmi2, "M", &all);
        assert!(
            fmi2.contains("<code>binaries/linux64/M.so</code>"),
            "{fmi2}"
        );
        assert!(fmi2.contains("<code>binaries/win64/M.dll</code>") && fmi2.contains("wine"));
        assert!(!fmi2.contains("binaries/aarch64-linux") && fmi2.contains("FMI 3.0 archive only"));
        let fmi3 = platforms_html(Standard::Fmi3, "M", &all);
        for entry in [
            "x86_64-linux/M.so",
            "x86_64-windows/M.dll",
            "aarch64-linux/M.so",
        ] {
            assert!(
                fmi3.contains(&format!("<code>binaries/{entry}</code>")),
                "{fmi3}"
            );
        }
        assert!(fmi3.contains("qemu-aarch64"));
        let linux_only = platforms_html(Standard::Fmi3, "M", &[Platform::Linux64]);
        assert!(!linux_only.contains("windows"), "{linux_only}");
    }

    #[test]
    fn every_archive_names_both_interfaces_and_its_states() {
        let plant = fmu_plant::fmu_info();
        let controller = fmu_controller::fmu_info();
        for standard in ["FMI 2.0", "FMI 3.0"] {
            let both = format!("{standard} co-simulation and model exchange");
            let p = interfaces(&plant.description, standard);
            assert!(p.starts_with(&both), "{p}");
            assert!(p.contains("continuous states x, v, z") && p.contains("directional"));
            let c = interfaces(&controller.description, standard);
            assert!(c.starts_with(&both), "{c}");
            assert!(c.contains("states.w, states.z_hat") && !c.contains("directional"));
        }
    }
}
