//! Part of build.rs: the `dependencies` of the InitialUnknowns (issue 24), generated from the
//! hand-reviewed FMI 2.0 file itself: its variables' causalities, its states (the `derivative`
//! attributes), the dependencies its `Outputs` and `Derivatives` declare, and the ones written by
//! hand on its states' and calculated parameters' InitialUnknowns. The filled FMI 2.0 description
//! is what the FMU carries (`FMI2_XML`) and what the FMI 3.0 description is rendered from, so both
//! standards declare the same.
//!
//! FMI 2.0.5 §2.2.8: the knowns of an InitialUnknown are the inputs, the variables with
//! initial="exact" (here: the parameters) and the independent variable; without `dependencies` it
//! depends on all of them. Without a declared dependency on the inputs, a host that connects an
//! output to an input (OMSimulator) sees an algebraic loop at initialization where there is none.
//! The rule, per InitialUnknown:
//! - a state or a calculated parameter: its hand-written list where the file has one (the plant:
//!   the start equations, v = mach0 a(h0) + dv0, h = h0 + dh0, q = dq0, the eta_dot 0, alpha,
//!   theta and the eta from the trim, which reads every vehicle parameter but the damping `zeta`;
//!   each list is the finite-difference sparsity measured through the FMU, below), else every
//!   parameter;
//! - an output or a derivative: the inputs its `Outputs`/`Derivatives` entry lists, the inputs the
//!   starts of the states it lists read (the Actuators start at rest at their commands) and, where
//!   the file carries the comment [`THROUGH_STATES`], the parameters of those states' lists (the
//!   plant: its equations read the parameters only through what the states' lists hold; its
//!   forces read the geometry the trim reads, and `zeta` multiplies eta_dot, 0 at every start);
//!   elsewhere every parameter (the Command's shaped_end, the LQI's flyable_points and
//!   closed_loop_max_re; the other FMUs' outputs and derivatives carry hand-written lists, kept
//!   as written). No list on the entry: all inputs and states. An output whose
//!   `Outputs` entry has no list (the Command's references: they depend on time, which FMI 2.0
//!   cannot name) keeps none here either.
//!
//! Measured, not only read: tests/python/test_dependencies.py takes the finite-difference sparsity
//! of every InitialUnknown in every known (each parameter and input changed in its own instance,
//! at the default start and at a perturbed one) and of every Output and Derivative in every state
//! and input (Model Exchange): a change that is not declared fails, and so does a declared
//! dependency that moves nothing at all at any of its points, except the plant's `gamma` and
//! `der(h)` on the trim's parameters (and the exceptions the test names). Those two are
//! declared through alpha and theta, while theta - alpha at every start is dtheta0 - dalpha0 (the
//! trim is level: theta* = alpha*), so the trim's parameters reach them at round-off only.
//! A hand-written `dependencies` on an output's or a derivative's InitialUnknown is kept as written.

use quick_xml::Reader;
use quick_xml::events::Event;
use std::collections::{BTreeSet, HashMap, HashSet};

/// The comment by which a description says that its outputs and derivatives read the parameters
/// only through its states' InitialUnknowns (the plant's, in its InitialUnknowns section).
pub const THROUGH_STATES: &str = "build_deps: the outputs read the parameters through the states";

/// One ModelStructure section's unknowns: (index, dependencies; None: the attribute is left out).
type Unknowns = Vec<(usize, Option<Vec<usize>>)>;

/// `text` (an FMI 2.0 description) with every InitialUnknown's `dependencies` filled in.
pub fn with_initial_dependencies(text: &str) -> String {
    let mut causality: Vec<String> = Vec::new();
    let mut states: HashSet<usize> = HashSet::new();
    // section -> index -> dependencies (None: the attribute is left out)
    let mut structure: HashMap<String, Unknowns> = HashMap::new();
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
    let written = |i: usize| entry("InitialUnknowns", i).flatten();
    let start_of =
        |i: usize| -> BTreeSet<usize> { written(i).map_or_else(|| parameters.clone(), |d| d.into_iter().collect()) };
    // The file says its outputs read the parameters only through its states (the plant).
    let composed = text.contains(THROUGH_STATES);
    let rule = |i: usize| -> Option<BTreeSet<usize>> {
        if states.contains(&i) || of(i) == "calculatedParameter" {
            return Some(start_of(i));
        }
        let listed = if let Some(deps) = entry("Outputs", i) {
            deps?
        } else if let Some(deps) = entry("Derivatives", i) {
            deps.unwrap_or_else(|| inputs.iter().chain(&states).copied().collect())
        } else {
            panic!("InitialUnknown {i} is neither a state, a calculated parameter, an output nor a derivative")
        };
        let mut deps: BTreeSet<usize> = listed.iter().copied().filter(|k| inputs.contains(k)).collect();
        for s in listed.iter().filter(|k| states.contains(k)) {
            // What the listed states start from: all of it, or (not composed) its inputs.
            deps.extend(start_of(*s).into_iter().filter(|k| composed || inputs.contains(k)));
        }
        if !composed {
            deps.extend(parameters.iter().copied());
        }
        Some(deps)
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
