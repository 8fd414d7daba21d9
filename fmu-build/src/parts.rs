//! The parts of the SSP and OSP system files both `main.rs` and `actuated.rs` write: the plant's
//! and the LQR controller's parameter bindings, an .ssv file, a component's connectors, the
//! SSD's head and tail (identifier names, OMSimulator's annotations: `ssd.rs`), and the small
//! helpers every writer uses (the error type, XML attribute reading and escaping).

use std::fmt::Write as _;

/// The result of fmu-build's steps.
pub type R<T> = Result<T, Box<dyn std::error::Error>>;

/// The value of attribute `key` of an XML element (empty if absent).
pub fn attr(e: &quick_xml::events::BytesStart, key: &str) -> String {
    e.attributes()
        .flatten()
        .find(|a| a.key.as_ref() == key.as_bytes())
        .map(|a| a.unescape_value().map(|v| v.into_owned()).unwrap_or_default())
        .unwrap_or_default()
}

/// `s` with the XML special characters escaped (text content).
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;")
}
use waverider::model::Params;
use waverider::settings::ranges::PERTURBATION_NAMES;
use waverider::sim::SimConfig;
use waverider::sim::start::{DESIGN_ALTITUDE, DESIGN_MACH, NOMINAL_PERTURBATION};

/// The closed loop's parameter bindings: the nominal scenario (`waverider::sim::scenario`),
/// Ma 8, 26 km, dv0 = +10 m/s, dalpha0 = +0.01 rad, the flexible plant.
pub fn plant_params() -> Vec<(&'static str, &'static str, String)> {
    let mut p = vec![("mach0", "Real", format!("{DESIGN_MACH:?}")), ("h0", "Real", format!("{DESIGN_ALTITUDE:?}"))];
    for (name, v) in PERTURBATION_NAMES.iter().zip(NOMINAL_PERTURBATION) {
        if v != 0.0 {
            p.push((name, "Real", format!("{v:?}")));
        }
    }
    p.push(("modes", "Integer", Params::default().modes.to_string()));
    p
}

pub fn controller_params() -> Vec<(&'static str, &'static str, String)> {
    vec![("mach0", "Real", format!("{DESIGN_MACH:?}")), ("h0", "Real", format!("{DESIGN_ALTITUDE:?}"))]
}

/// An SSP 1.0 parameter set (.ssv) named `name`, with `description` if given, of the parameters
/// (name, SSV type, value): the one SSV writer of the SSPs' bindings and of FMI-LS-REF's
/// parameter sets (`ls_ref.rs`).
pub fn ssv<'a>(
    name: &str,
    description: Option<&str>,
    params: impl IntoIterator<Item = (&'a str, &'a str, &'a str)>,
) -> String {
    let description = description.map(|d| format!(" description=\"{}\"", esc(d))).unwrap_or_default();
    let mut x = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssv:ParameterSet xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" \
         version=\"1.0\" name=\"{name}\"{description}>\n  <ssv:Parameters>\n"
    );
    for (n, ty, v) in params {
        let _ = writeln!(x, "    <ssv:Parameter name=\"{n}\"><ssv:{ty} value=\"{}\"/></ssv:Parameter>", esc(v));
    }
    x.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    x
}

/// The (name, type, value) triples of a binding list, as [`ssv`] reads them.
pub fn triples<'a>(params: &'a [(&'a str, &'a str, String)]) -> impl Iterator<Item = (&'a str, &'a str, &'a str)> {
    params.iter().map(|(n, ty, v)| (*n, *ty, v.as_str()))
}

pub fn connectors(outputs: &[&str], inputs: &[&str]) -> String {
    let mut x = String::from("        <ssd:Connectors>\n");
    for n in inputs {
        let _ = writeln!(x, "          <ssd:Connector name=\"{n}\" kind=\"input\"><ssc:Real/></ssd:Connector>");
    }
    for n in outputs {
        let _ = writeln!(x, "          <ssd:Connector name=\"{n}\" kind=\"output\"><ssc:Real/></ssd:Connector>");
    }
    x.push_str("        </ssd:Connectors>\n");
    x
}

/// The SSD's root element, named `id` (an identifier: [`crate::ssd::ident`]), up to its system.
pub fn ssd_head(id: &str) -> String {
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" \
         xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" xmlns:oms=\"{}\" version=\"1.0\" name=\"{id}\" \
         generationTool=\"waverider fmu-build\">\n  ",
        crate::ssd::OMS_NAMESPACE
    )
}

/// Closes the system's connections, adds its OMSimulator annotation (a fixed-step master at the
/// loop's step) and the DefaultExperiment over `duration` [s], and closes the SSD.
pub fn ssd_tail(ssd: &mut String, id: &str, duration: f64) {
    ssd.push_str("    </ssd:Connections>\n");
    ssd.push_str(&crate::ssd::system_annotations(SimConfig::default().step));
    ssd.push_str("  </ssd:System>\n");
    ssd.push_str(&crate::ssd::default_experiment(id, 0.0, duration));
    ssd.push_str("</ssd:SystemStructureDescription>\n");
}

/// The order of a [`write_ssp_archive`]'s entries after `SystemStructure.ssd` (kept per archive
/// so that every shipped `.ssp` stays byte for byte what it was).
#[derive(Clone, Copy)]
pub enum Entries {
    /// Per component: its FMU, then its `.ssv` (the climb and the actuated loop).
    PerComponent,
    /// Every component's FMU, then every `.ssv` (the two regulator loops).
    FmusFirst,
}

/// A component of an SSP archive: (instance, FMU, parameter bindings (name, type, value)).
pub type ArchiveComponent<'a> = (&'a str, &'a str, &'a [(&'a str, &'a str, String)]);

/// The SSP archive `out/ssp/<name>.ssp`: `SystemStructure.ssd`, then per component (instance,
/// FMU, parameter bindings) its FMU under `resources/` and its `resources/<instance>.ssv`, in
/// the order `entries` says. The one writer of every `.ssp` fmu-build makes.
pub fn write_ssp_archive(
    out: &std::path::Path,
    name: &str,
    ssd: &str,
    components: &[ArchiveComponent<'_>],
    entries: Entries,
) -> R<std::path::PathBuf> {
    use std::io::Write as _;
    let dir = out.join("ssp");
    std::fs::create_dir_all(&dir)?;
    let path = dir.join(format!("{name}.ssp"));
    let fmu = |fmu: &str| -> R<(String, Vec<u8>)> {
        Ok((format!("resources/{fmu}.fmu"), std::fs::read(out.join(format!("{fmu}.fmu")))?))
    };
    let set = |inst: &str, params: &[(&str, &str, String)]| {
        (format!("resources/{inst}.ssv"), ssv(inst, None, triples(params)).into_bytes())
    };
    let mut files = vec![("SystemStructure.ssd".to_string(), ssd.as_bytes().to_vec())];
    match entries {
        Entries::PerComponent => {
            for (inst, f, params) in components {
                files.push(fmu(f)?);
                files.push(set(inst, params));
            }
        }
        Entries::FmusFirst => {
            for (_, f, _) in components {
                files.push(fmu(f)?);
            }
            files.extend(components.iter().map(|(inst, _, params)| set(inst, params)));
        }
    }
    let mut z = zip::ZipWriter::new(std::fs::File::create(&path)?);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    for (file, bytes) in files {
        z.start_file(file, opts)?;
        z.write_all(&bytes)?;
    }
    z.finish()?;
    Ok(path)
}
