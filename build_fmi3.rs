//! Part of build.rs: renders the FMI 3.0 model description of an FMU from its FMI 2.0
//! `modelDescription/<Name>.xml`, the one hand-reviewed source of both.
//!
//! What changes between the standards, and nothing else:
//! - Root: `fmiVersion="3.0"`, `instantiationToken` = the FMI 2.0 `guid`; capability attributes
//!   renamed (`canGetAndSetFMUState`, `providesDirectionalDerivatives`, ...), and
//!   `providesAdjointDerivatives` = `providesDirectionalDerivatives`. An FMI 2.0 attribute this
//!   file does not know fails the build.
//! - Types: Real → Float64, Integer → Int32, Boolean → Boolean; `elastic_coupling` becomes an
//!   Enumeration of the type `ElasticCoupling` (kinematic = 1, seed_literal = 2), `design_model`
//!   (LqiScheduled) one of the type `DesignModel` (rigid = 1, flexible = 2).
//! - Value references: none. FMI 3.0 has one namespace for all types; the FMI 2.0 descriptions
//!   already use value references unique across types (Real 0 ..= 998, Integer 1000 ..= 1999,
//!   Boolean 2000 ..= 2999, checked by build.rs), so every variable keeps its FMI 2.0 value
//!   reference. `time` (the independent variable FMI 3.0 requires, absent in FMI 2.0) is 999.
//!   build.rs re-reads the rendered description and fails if it disagrees with the FMI 2.0 one.
//! - Scalars named `base[i]` or `base[i,j]` (the controllers' `K`, `x_trim`, `u_trim`) become one
//!   array variable `base` with `<Dimension>`s and the value reference of its first element.
//! - ModelStructure: `Outputs` → `<Output>`, `Derivatives` → `<ContinuousStateDerivative>`,
//!   `InitialUnknowns` → `<InitialUnknown>`, indices mapped to value references, and
//!   `derivative` (an index in FMI 2.0) → the state's value reference.

#[path = "src/fmi/slaves/design_model.rs"]
mod design_model;
use quick_xml::Reader;
use quick_xml::events::Event;
use std::collections::{BTreeMap, HashSet};
use std::fmt::Write as _;
use std::path::Path;

/// The value reference of `time`, FMI 3.0 only; build.rs keeps it free in FMI 2.0.
pub const TIME_VR: u32 = 999;

/// One generated FMI 3.0 variable, for the Rust table.
pub struct Var3 {
    pub name: String,
    pub vr: u32,
    pub ty3: &'static str,
    pub ty: &'static str,
    pub elements: Vec<u32>,
    pub independent: bool,
}

struct Scalar {
    attrs: Vec<(String, String)>,
    ty: String,
    type_attrs: Vec<(String, String)>,
}

impl Scalar {
    fn get(&self, k: &str) -> Option<&str> {
        self.attrs.iter().find(|(a, _)| a == k).map(|(_, v)| v.as_str())
    }
    fn name(&self) -> &str {
        self.get("name").expect("name")
    }
    /// The value reference, the same in both standards.
    fn vr(&self) -> u32 {
        self.get("valueReference").expect("valueReference").parse().expect("integer valueReference")
    }
    /// `K[1,2]` → ("K", [1, 2]).
    fn array_part(&self) -> Option<(String, Vec<usize>)> {
        let n = self.name();
        let open = n.find('[')?;
        if n.contains('(') || !n.ends_with(']') {
            return None;
        }
        let idx = n[open + 1..n.len() - 1].split(',').map(|i| i.trim().parse().expect("array index")).collect();
        Some((n[..open].to_string(), idx))
    }
}

fn attrs(e: &quick_xml::events::BytesStart) -> Vec<(String, String)> {
    e.attributes()
        .flatten()
        .map(|a| (String::from_utf8(a.key.as_ref().to_vec()).unwrap(), a.unescape_value().unwrap().into_owned()))
        .collect()
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

fn section<'a>(text: &'a str, tag: &str) -> &'a str {
    let start = text.find(&format!("<{tag}")).unwrap_or_else(|| panic!("<{tag}> missing"));
    let end_tag = format!("</{tag}>");
    let end = match text[start..].find(&end_tag) {
        Some(e) => start + e + end_tag.len(),
        None => start + text[start..].find("/>").expect("empty element") + 2,
    };
    &text[start..end]
}

/// Root and interface attributes: FMI 2.0 name → FMI 3.0 name (None: dropped).
fn capability(k: &str) -> Option<&'static str> {
    match k {
        "modelIdentifier" => Some("modelIdentifier"),
        "canHandleVariableCommunicationStepSize" => Some("canHandleVariableCommunicationStepSize"),
        "canGetAndSetFMUstate" => Some("canGetAndSetFMUState"),
        "canSerializeFMUstate" => Some("canSerializeFMUState"),
        "providesDirectionalDerivative" => Some("providesDirectionalDerivatives"),
        "canNotUseMemoryManagementFunctions" | "completedIntegratorStepNotNeeded" => None,
        other => panic!("FMI 2.0 capability attribute {other} has no FMI 3.0 rendering in build_fmi3.rs"),
    }
}

/// The FMI 2.0 Integers rendered as FMI 3.0 Enumerations: variable name → (type name, items
/// (name, value, description)).
type Items = &'static [(&'static str, i32, &'static str)];
fn enumeration_of(name: &str) -> Option<(&'static str, Items)> {
    match name {
        "elastic_coupling" => {
            Some(("ElasticCoupling", &[("kinematic", 1, "MODEL.md S-8.5"), ("seed_literal", 2, "MODEL.md S-8.5a")]))
        }
        "design_model" => Some((
            "DesignModel",
            &[
                ("rigid", design_model::DESIGN_RIGID, "rigid design model (5 states)"),
                ("flexible", design_model::DESIGN_FLEXIBLE, "flexible design model (11 states, 3 modes)"),
            ],
        )),
        _ => None,
    }
}

/// The FMUs whose outputs depend on time itself (the independent variable, not only through
/// inputs and states): the Command's v_ref and h_ref are r(t), the rate-limited profile. FMI 2.0
/// descriptions declare no independent variable (time is implicit, FMI 2.0.5 §2.2.7), so the
/// hand-reviewed FMI 2.0 file says it by leaving `dependencies` out (all knowns, FMI 2.0.5
/// §2.2.8; issue 22 follow-up); the FMI 3.0 `<Output>`s of these FMUs list `time` (999) besides
/// what the FMI 2.0 `dependencies` give, or all inputs and states and `time` where they are left
/// out (issue 22 item 5; FMI 3.0.2 §2.4.8: the knowns an output may depend on are the inputs,
/// the continuous states and the independent variable).
/// tests/python/test_fmi3.py checks every FMU's declared dependencies against the FMU.
const TIME_DEPENDENT_OUTPUTS: &[&str] = &["Command"];

/// The FMI 3.0 description of the FMI 2.0 file at `path` as it is (tests/build_checks.rs; build.rs
/// renders the file with its InitialUnknowns' dependencies filled in, [`render_text`]).
#[allow(dead_code)]
pub fn render(path: &Path) -> (String, Vec<Var3>) {
    render_text(path, &std::fs::read_to_string(path).unwrap())
}

/// [`render`] of the FMI 2.0 description `text` (read from `path`, and with build_deps.rs's
/// InitialUnknown dependencies filled in, in build.rs).
pub fn render_text(path: &Path, text: &str) -> (String, Vec<Var3>) {
    let time_dependent = path.file_stem().and_then(|s| s.to_str()).is_some_and(|s| TIME_DEPENDENT_OUTPUTS.contains(&s));
    let mut reader = Reader::from_str(text);
    let mut root = Vec::new();
    let mut me = Vec::new();
    let mut cs = Vec::new();
    let mut scalars: Vec<Scalar> = Vec::new();
    let mut in_var = false;
    // (section, index, dependencies)
    let mut structure: Vec<(String, usize, Option<String>)> = Vec::new();
    let mut current_section = String::new();
    loop {
        match reader.read_event() {
            Ok(Event::Start(e)) | Ok(Event::Empty(e)) => match e.name().as_ref() {
                b"fmiModelDescription" => root = attrs(&e),
                b"ModelExchange" => me = attrs(&e),
                b"CoSimulation" => cs = attrs(&e),
                b"ScalarVariable" => {
                    scalars.push(Scalar { attrs: attrs(&e), ty: String::new(), type_attrs: Vec::new() });
                    in_var = true;
                }
                t @ (b"Real" | b"Integer" | b"Boolean" | b"String") if in_var => {
                    let s = scalars.last_mut().unwrap();
                    s.ty = String::from_utf8(t.to_vec()).unwrap();
                    s.type_attrs = attrs(&e);
                }
                t @ (b"Outputs" | b"Derivatives" | b"InitialUnknowns") => {
                    current_section = String::from_utf8(t.to_vec()).unwrap()
                }
                b"Unknown" => {
                    let a = attrs(&e);
                    let get = |k: &str| a.iter().find(|(x, _)| x == k).map(|(_, v)| v.clone());
                    let index = get("index").expect("index").parse().expect("index");
                    structure.push((current_section.clone(), index, get("dependencies")));
                }
                _ => {}
            },
            Ok(Event::End(e)) if e.name().as_ref() == b"ScalarVariable" => in_var = false,
            Ok(Event::Eof) => break,
            Err(e) => panic!("{}: {e}", path.display()),
            _ => {}
        }
    }
    let get = |a: &[(String, String)], k: &str| a.iter().find(|(x, _)| x == k).map(|(_, v)| v.clone());

    // FMI 3.0 variables: scalars, and arrays grouped from `base[...]` scalars.
    struct Group {
        first: usize,
        members: Vec<(Vec<usize>, usize)>,
    }
    let mut groups: BTreeMap<String, Group> = BTreeMap::new();
    for (i, s) in scalars.iter().enumerate() {
        if let Some((base, idx)) = s.array_part() {
            groups.entry(base).or_insert(Group { first: i, members: Vec::new() }).members.push((idx, i));
        }
    }
    // FMI 2.0 index (1-based) → FMI 3.0 value reference.
    let vr_of_index = |i: usize| -> u32 {
        let s = &scalars[i - 1];
        match s.array_part() {
            Some((base, _)) => scalars[groups[&base].first].vr(),
            None => s.vr(),
        }
    };

    let mut vars = vec![Var3 {
        name: "time".into(),
        vr: TIME_VR,
        ty3: "Float64",
        ty: "Real",
        elements: Vec::new(),
        independent: true,
    }];
    let mut xml_vars = format!(
        "  <Float64 name=\"time\" valueReference=\"{TIME_VR}\" causality=\"independent\" variability=\"continuous\" description=\"simulation time (s)\"/>\n"
    );
    for (i, s) in scalars.iter().enumerate() {
        let (name, vr, elements, dims, description) = match s.array_part() {
            Some((base, _)) => {
                let g = &groups[&base];
                if g.first != i {
                    continue;
                }
                let mut members = g.members.clone();
                members.sort();
                let rank = members[0].0.len();
                let dims: Vec<usize> = (0..rank).map(|d| members.iter().map(|m| m.0[d]).max().unwrap()).collect();
                assert_eq!(
                    members.len(),
                    dims.iter().product::<usize>(),
                    "{}: {base} is not a full array",
                    path.display()
                );
                for m in &members {
                    let e = &scalars[m.1];
                    for k in ["causality", "variability", "initial"] {
                        assert_eq!(
                            e.get(k),
                            s.get(k),
                            "{}: {} differs from {} in {k}",
                            path.display(),
                            e.name(),
                            s.name()
                        );
                    }
                    assert_eq!(e.ty, s.ty, "{}: {} type", path.display(), e.name());
                }
                let elements: Vec<u32> = members.iter().map(|m| scalars[m.1].vr()).collect();
                let shape = dims.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(" x ");
                let description = format!(
                    "the FMI 2.0 scalars {base}[...] as one {shape} array (row-major); {}: {}",
                    s.name(),
                    s.get("description").unwrap_or("")
                );
                (base, s.vr(), elements, dims, description)
            }
            None => {
                (s.name().to_string(), s.vr(), vec![s.vr()], Vec::new(), s.get("description").unwrap_or("").to_string())
            }
        };
        let enumeration = enumeration_of(&name);
        let ty3 = match (s.ty.as_str(), enumeration.is_some()) {
            ("Real", _) => "Float64",
            ("Integer", true) => "Enumeration",
            ("Integer", false) => "Int32",
            ("Boolean", _) => "Boolean",
            (t, _) => panic!("{}: {t} variables have no FMI 3.0 rendering", path.display()),
        };
        let mut line = format!("  <{ty3} name=\"{}\" valueReference=\"{vr}\"", esc(&name));
        if let Some((ty, _)) = enumeration {
            write!(line, " declaredType=\"{ty}\"").unwrap();
        }
        for k in ["causality", "variability", "initial"] {
            if let Some(v) = s.get(k) {
                write!(line, " {k}=\"{}\"", esc(v)).unwrap();
            }
        }
        write!(line, " description=\"{}\"", esc(&description)).unwrap();
        for (k, v) in &s.type_attrs {
            match k.as_str() {
                "derivative" => {
                    write!(line, " derivative=\"{}\"", vr_of_index(v.parse().expect("derivative index"))).unwrap()
                }
                "start" if !dims.is_empty() => panic!("{}: array {name} with start values", path.display()),
                "unit" | "displayUnit" | "start" | "nominal" | "min" | "max" => {
                    write!(line, " {k}=\"{}\"", esc(v)).unwrap()
                }
                other => panic!("{}: attribute {other} of {} has no FMI 3.0 rendering", path.display(), s.name()),
            }
        }
        if dims.is_empty() {
            line.push_str("/>\n");
        } else {
            line.push_str(">\n");
            for d in &dims {
                writeln!(line, "    <Dimension start=\"{d}\"/>").unwrap();
            }
            writeln!(line, "  </{ty3}>").unwrap();
        }
        xml_vars.push_str(&line);
        let ty = match s.ty.as_str() {
            "Real" => "Real",
            "Integer" => "Integer",
            _ => "Boolean",
        };
        vars.push(Var3 { name, vr, ty3, ty, elements, independent: false });
    }
    let mut seen = HashSet::new();
    for v in &vars {
        assert!(seen.insert(v.vr), "{}: FMI 3.0 value reference {} of {} is not unique", path.display(), v.vr, v.name);
    }
    vars.sort_by_key(|v| v.vr);

    // ModelStructure.
    let mut ms = String::from("<ModelStructure>\n");
    for (section, tag) in
        [("Outputs", "Output"), ("Derivatives", "ContinuousStateDerivative"), ("InitialUnknowns", "InitialUnknown")]
    {
        let mut done = HashSet::new();
        for (sec, index, deps) in structure.iter().filter(|u| u.0 == section) {
            let _ = sec;
            let vr = vr_of_index(*index);
            if !done.insert(vr) {
                continue;
            }
            write!(ms, "  <{tag} valueReference=\"{vr}\"").unwrap();
            if let Some(d) = deps {
                let mut list: Vec<u32> = Vec::new();
                for i in d.split_whitespace().map(|i| i.parse::<usize>().expect("dependency index")) {
                    let v = vr_of_index(i);
                    if !list.contains(&v) {
                        list.push(v);
                    }
                }
                if section == "Outputs" && time_dependent {
                    list.push(TIME_VR);
                }
                let list: Vec<String> = list.iter().map(|v| v.to_string()).collect();
                write!(ms, " dependencies=\"{}\"", list.join(" ")).unwrap();
            } else if section == "Outputs" && time_dependent {
                // No FMI 2.0 `dependencies`: all knowns (FMI 2.0.5 §2.2.8), written out for FMI 3.0
                // as the inputs, the continuous states and time.
                let states: HashSet<usize> = scalars
                    .iter()
                    .filter_map(|s| s.type_attrs.iter().find(|(k, _)| k == "derivative"))
                    .map(|(_, v)| v.parse().expect("derivative index"))
                    .collect();
                let mut list: Vec<u32> = Vec::new();
                for (i, s) in scalars.iter().enumerate() {
                    let v = vr_of_index(i + 1);
                    if (s.get("causality") == Some("input") || states.contains(&(i + 1))) && !list.contains(&v) {
                        list.push(v);
                    }
                }
                list.push(TIME_VR);
                let list: Vec<String> = list.iter().map(|v| v.to_string()).collect();
                write!(ms, " dependencies=\"{}\"", list.join(" ")).unwrap();
            }
            ms.push_str("/>\n");
        }
    }
    ms.push_str("</ModelStructure>\n");

    // Root and interfaces.
    let mut xml =
        String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<fmiModelDescription\n  fmiVersion=\"3.0\"");
    for (k, v) in &root {
        let k3 = match k.as_str() {
            "fmiVersion" => {
                assert_eq!(v, "2.0");
                continue;
            }
            "guid" => "instantiationToken",
            "numberOfEventIndicators" => continue,
            "modelName"
            | "description"
            | "author"
            | "version"
            | "copyright"
            | "license"
            | "generationTool"
            | "variableNamingConvention" => k.as_str(),
            other => panic!("{}: root attribute {other} has no FMI 3.0 rendering", path.display()),
        };
        write!(xml, "\n  {k3}=\"{}\"", esc(v)).unwrap();
    }
    xml.push_str(">\n");
    let directional = get(&cs, "providesDirectionalDerivative").unwrap_or_default();
    for (tag, a, extra) in [
        ("ModelExchange", &me, "needsCompletedIntegratorStep=\"false\""),
        ("CoSimulation", &cs, "hasEventMode=\"false\"\n  mightReturnEarlyFromDoStep=\"false\""),
    ] {
        write!(xml, "<{tag}").unwrap();
        for (k, v) in a.iter() {
            if let Some(k3) = capability(k) {
                write!(xml, "\n  {k3}=\"{}\"", esc(v)).unwrap();
            }
        }
        write!(xml, "\n  providesAdjointDerivatives=\"{directional}\"\n  {extra}/>\n").unwrap();
    }
    xml.push_str(section(text, "UnitDefinitions"));
    xml.push('\n');
    let enums: Vec<_> = scalars.iter().filter_map(|s| enumeration_of(s.name())).collect();
    if !enums.is_empty() {
        xml.push_str("<TypeDefinitions>\n");
        for (ty, items) in enums {
            writeln!(xml, "  <EnumerationType name=\"{ty}\">").unwrap();
            for (name, value, description) in items {
                writeln!(xml, "    <Item name=\"{name}\" value=\"{value}\" description=\"{description}\"/>").unwrap();
            }
            xml.push_str("  </EnumerationType>\n");
        }
        xml.push_str("</TypeDefinitions>\n");
    }
    xml.push_str(&section(text, "LogCategories").replace("every fmi2 call", "every FMI call"));
    xml.push('\n');
    xml.push_str(section(text, "DefaultExperiment"));
    xml.push_str("\n<ModelVariables>\n");
    xml.push_str(&xml_vars);
    xml.push_str("</ModelVariables>\n");
    xml.push_str(&ms);
    xml.push_str("</fmiModelDescription>\n");
    (xml, vars)
}
