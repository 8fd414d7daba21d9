//! Part of build.rs: the `dependencies` of the InitialUnknowns (issue 24), generated from the
//! hand-reviewed FMI 2.0 file itself: its variables' causalities, its states (the `derivative`
//! attributes) and the dependencies its `Outputs` and `Derivatives` declare. The filled FMI 2.0
//! description is what the FMU carries (`FMI2_XML`) and what the FMI 3.0 description is rendered
//! from, so both standards declare the same.
//!
//! FMI 2.0.5 §2.2.8: the knowns of an InitialUnknown are the inputs, the variables with
//! initial="exact" (here: the parameters) and the independent variable; without `dependencies` it
//! depends on all of them. Without a declared dependency on the inputs, a host that connects an
//! output to an input (OMSimulator) sees an algebraic loop at initialization where there is none.
//! The rule, per InitialUnknown:
//! - a state or a calculated parameter: the parameters (at initialization the states are computed
//!   from them, the plant's by its trim; never from the inputs);
//! - an output or a derivative: the inputs its `Outputs`/`Derivatives` entry lists, and the
//!   parameters in place of the states it lists (no list: all inputs and states, so all inputs);
//!   an output whose `Outputs` entry has no list (the Command's references: they depend on time,
//!   which FMI 2.0 cannot name) keeps none here either.
//! Every parameter is listed, a superset where one does not change a value (the plant's
//! `tolerance`); what is declared absent, the inputs of the states and calculated parameters, is
//! tested against the FMUs (tests/python/test_dependencies.py).
//! A hand-written `dependencies` on an InitialUnknown is kept as written.

use quick_xml::Reader;
use quick_xml::events::Event;
use std::collections::{BTreeSet, HashMap, HashSet};

/// `text` (an FMI 2.0 description) with every InitialUnknown's `dependencies` filled in.
pub fn with_initial_dependencies(text: &str) -> String {
    let mut causality: Vec<String> = Vec::new();
    let mut states: HashSet<usize> = HashSet::new();
    // section -> index -> dependencies (None: the attribute is left out)
    let mut structure: HashMap<String, Vec<(usize, Option<Vec<usize>>)>> = HashMap::new();
    let mut section = String::new();
    let mut reader = Reader::from_str(text);
    loop {
        match reader.read_event().expect("model description XML") {
            Event::Start(e) | Event::Empty(e) => {
                let get = |k: &str| {
                    e.attributes()
                        .flatten()
                        .find(|a| a.key.as_ref() == k.as_bytes())
                        .map(|a| a.unescape_value().unwrap().into_owned())
                };
                match e.name().as_ref() {
                    b"ScalarVariable" => causality.push(get("causality").unwrap_or_else(|| "local".into())),
                    b"Real" => {
                        if let Some(d) = get("derivative") {
                            states.insert(d.parse().expect("derivative index"));
                        }
                    }
                    t @ (b"Outputs" | b"Derivatives" | b"InitialUnknowns") => {
                        section = String::from_utf8_lossy(t).into_owned()
                    }
                    b"Unknown" => {
                        let index: usize = get("index").expect("Unknown index").parse().expect("Unknown index");
                        let deps = get("dependencies")
                            .map(|d| d.split_whitespace().map(|i| i.parse().expect("dependency index")).collect());
                        structure.entry(section.clone()).or_default().push((index, deps));
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let of = |i: usize| causality[i - 1].as_str();
    let n = causality.len();
    let inputs: BTreeSet<usize> = (1..=n).filter(|&i| of(i) == "input").collect();
    let parameters: BTreeSet<usize> = (1..=n).filter(|&i| of(i) == "parameter").collect();
    let entry = |sec: &str, i: usize| structure.get(sec).and_then(|v| v.iter().find(|u| u.0 == i)).map(|u| u.1.clone());
    let rule = |i: usize| -> Option<BTreeSet<usize>> {
        if states.contains(&i) || of(i) == "calculatedParameter" {
            return Some(parameters.clone());
        }
        let listed = if let Some(deps) = entry("Outputs", i) {
            deps?
        } else if let Some(deps) = entry("Derivatives", i) {
            deps.unwrap_or_else(|| inputs.iter().chain(&states).copied().collect())
        } else {
            panic!("InitialUnknown {i} is neither a state, a calculated parameter, an output nor a derivative")
        };
        Some(listed.into_iter().filter(|k| inputs.contains(k)).chain(parameters.iter().copied()).collect())
    };

    // Rewrite the InitialUnknowns section, one `<Unknown index="i"/>` at a time.
    let start = text.find("<InitialUnknowns>").expect("an InitialUnknowns section");
    let end = text[start..].find("</InitialUnknowns>").expect("</InitialUnknowns>") + start;
    let mut out = String::from(&text[..start]);
    let mut rest = &text[start..end];
    while let Some(p) = rest.find("<Unknown index=\"") {
        out.push_str(&rest[..p]);
        let close = rest[p..].find("/>").expect("<Unknown .../>") + p + 2;
        let element = &rest[p..close];
        let index: usize = element["<Unknown index=\"".len()..].split('"').next().unwrap().parse().expect("index");
        match (element.contains("dependencies="), rule(index)) {
            (false, Some(deps)) => {
                let list: Vec<String> = deps.iter().map(|d| d.to_string()).collect();
                out.push_str(&format!("<Unknown index=\"{index}\" dependencies=\"{}\"/>", list.join(" ")));
            }
            _ => out.push_str(element),
        }
        rest = &rest[close..];
    }
    out.push_str(rest);
    out.push_str(&text[end..]);
    out
}
