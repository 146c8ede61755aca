//! Writes `fmu/<Model>.fmu` for every model: `modelDescription.xml`, the one shared library as
//! `binaries/linux64/<modelIdentifier>.so`, and `documentation/index.html` generated from the
//! model description.

use std::io::Write;
use std::path::{Path, PathBuf};
use suspension_fmu::fmi::ModelInfo;
use suspension_fmu::model_description::{Causality, ModelDescription};

/// The file name of the cdylib cargo builds.
pub const LIBRARY_FILE: &str = "libsuspension_fmu.so";

/// The cdylib built next to the running executable (`target/<profile>/`).
pub fn library_next_to_executable() -> Result<PathBuf, String> {
    let exe = std::env::current_exe()
        .map_err(|e| format!("cannot locate the running executable: {e}"))?;
    let dir = exe.parent().ok_or("the executable has no directory")?;
    // Test and bench binaries live one level deeper, in target/<profile>/deps.
    [dir.join(LIBRARY_FILE), dir.join("..").join(LIBRARY_FILE)]
        .into_iter()
        .find(|p| p.is_file())
        .ok_or_else(|| {
            format!(
                "{LIBRARY_FILE} not found next to {}: build it with `cargo build --release`",
                exe.display()
            )
        })
}

/// Packs every model of the library into `out_dir`; returns the paths written.
pub fn pack_all(library: &Path, out_dir: &Path) -> Result<Vec<PathBuf>, String> {
    suspension_fmu::models::REGISTRY
        .iter()
        .map(|entry| pack_model(entry.info, library, out_dir))
        .collect()
}

/// Packs one model into `out_dir/<modelIdentifier>.fmu`: written in full to a temporary file
/// of this process in the same directory, synced, then renamed over the FMU, so a reader (or
/// an interrupted pack) never sees half an FMU; on failure the temporary file is removed and
/// an existing FMU is left as it was.
pub fn pack_model(info: &ModelInfo, library: &Path, out_dir: &Path) -> Result<PathBuf, String> {
    let binary = std::fs::read(library).map_err(|e| format!("{}: {e}", library.display()))?;
    let description =
        ModelDescription::parse(info.xml).map_err(|e| format!("{}: {e}", info.model_name))?;
    std::fs::create_dir_all(out_dir).map_err(|e| format!("{}: {e}", out_dir.display()))?;
    let path = out_dir.join(format!("{}.fmu", info.model_identifier));
    let partial = out_dir.join(format!(
        ".{}.fmu.{}.partial",
        info.model_identifier,
        std::process::id()
    ));
    let written = write_archive(info, &description, &binary, &partial).and_then(|()| {
        std::fs::rename(&partial, &path).map_err(|e| format!("{}: {e}", path.display()))
    });
    if let Err(e) = written {
        let _ = std::fs::remove_file(&partial);
        return Err(e);
    }
    Ok(path)
}

/// The whole FMU archive into `partial`, flushed to the disk.
fn write_archive(
    info: &ModelInfo,
    description: &ModelDescription,
    binary: &[u8],
    partial: &Path,
) -> Result<(), String> {
    let path = partial;
    let file = std::fs::File::create(partial).map_err(|e| format!("{}: {e}", partial.display()))?;
    let mut zip = zip::ZipWriter::new(file);
    let options = zip::write::SimpleFileOptions::default()
        .compression_method(zip::CompressionMethod::Deflated);
    let documentation = documentation_html(description);
    let entries: [(String, &[u8]); 3] = [
        ("modelDescription.xml".to_string(), info.xml.as_bytes()),
        (
            format!("binaries/linux64/{}.so", info.model_identifier),
            binary,
        ),
        (
            "documentation/index.html".to_string(),
            documentation.as_bytes(),
        ),
    ];
    for (name, bytes) in entries {
        zip.start_file(name.as_str(), options)
            .map_err(|e| format!("{}: {e}", path.display()))?;
        zip.write_all(bytes)
            .map_err(|e| format!("{}: {e}", path.display()))?;
    }
    let file = zip
        .finish()
        .map_err(|e| format!("{}: {e}", path.display()))?;
    file.sync_all()
        .map_err(|e| format!("{}: {e}", path.display()))
}

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn section(causality: Causality) -> &'static str {
    match causality {
        Causality::Input => "Inputs",
        Causality::Output => "Outputs",
        Causality::Parameter => "Parameters",
        Causality::CalculatedParameter => "Calculated parameters",
        Causality::Local => "Locals",
        Causality::Independent => "Independent variable",
    }
}

/// `documentation/index.html`: what the model is, each variable with unit and meaning, and an
/// fmpy example.
pub fn documentation_html(md: &ModelDescription) -> String {
    let mut html = String::new();
    let name = escape(&md.model_name);
    html.push_str(&format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>{name}</title>\n<style>\
         body{{font-family:sans-serif;max-width:60em;margin:2em auto;line-height:1.4}}\
         table{{border-collapse:collapse}}td,th{{border:1px solid #999;padding:0.2em 0.5em;text-align:left}}\
         code,pre{{background:#f4f4f4}}</style></head><body>\n<h1>{name}</h1>\n<p>{}</p>\n",
        escape(md.description.as_deref().unwrap_or(""))
    ));
    html.push_str(&format!(
        "<p>FMI 2.0 Co-Simulation FMU, GUID <code>{}</code>, generated by suspension-fmu.",
        escape(&md.guid)
    ));
    if let Some(exp) = &md.default_experiment {
        html.push_str(&format!(
            " Default experiment: start {} s, stop {} s, step {} s.",
            exp.start_time.unwrap_or(0.0),
            exp.stop_time.unwrap_or(1.0),
            exp.step_size
                .map_or("host's choice".to_string(), |s| s.to_string())
        ));
    }
    html.push_str("</p>\n");
    for causality in [
        Causality::Input,
        Causality::Output,
        Causality::Parameter,
        Causality::CalculatedParameter,
        Causality::Local,
    ] {
        let vars: Vec<_> = md
            .variables
            .iter()
            .filter(|v| v.causality == causality)
            .collect();
        if vars.is_empty() {
            continue;
        }
        html.push_str(&format!(
            "<h2>{}</h2>\n<table><tr><th>name</th><th>type</th><th>unit</th><th>start</th><th>min</th><th>max</th>\
             <th>variability</th><th>value ref.</th><th>meaning</th></tr>\n",
            section(causality)
        ));
        let fmt_bound = |b: Option<f64>| b.map(|x| x.to_string()).unwrap_or_default();
        for v in vars {
            html.push_str(&format!(
                "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
                escape(&v.name),
                v.variable_type.as_str(),
                escape(v.unit.as_deref().unwrap_or("")),
                escape(v.start.as_deref().unwrap_or("")),
                fmt_bound(v.min),
                fmt_bound(v.max),
                v.variability.as_str(),
                v.value_reference,
                escape(v.description.as_deref().unwrap_or(""))
            ));
        }
        html.push_str("</table>\n");
    }
    let first = |c: Causality| {
        md.variables
            .iter()
            .find(|v| v.causality == c)
            .map(|v| v.name.clone())
    };
    let input = first(Causality::Input).unwrap_or_default();
    let output = first(Causality::Output).unwrap_or_default();
    let stop = md
        .default_experiment
        .as_ref()
        .and_then(|e| e.stop_time)
        .unwrap_or(1.0);
    html.push_str(&format!(
        "<h2>Using it from Python (fmpy)</h2>\n<pre>import numpy as np\nfrom fmpy import simulate_fmu\n\n\
         t = np.linspace(0, {stop}, 101)\nsignal = np.array(list(zip(t, np.zeros_like(t))), dtype=[('time', float), ('{input}', float)])\n\
         result = simulate_fmu('{file}.fmu', stop_time={stop}, input=signal, output=['{output}'])\nprint(result['{output}'][-1])\n</pre>\n\
         <p>Log categories: {}.</p>\n</body></html>\n",
        md.log_categories.iter().map(|c| format!("<code>{}</code>", escape(&c.name))).collect::<Vec<_>>().join(", "),
        file = escape(md.model_identifier().unwrap_or(&md.model_name)),
    ));
    html
}
