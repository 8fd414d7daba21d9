//! build.rs's checks of the interface contract (build_check.rs, build_fmi3.rs, compiled here as
//! they are in build.rs) fed broken descriptions: each must fail with a message naming the fault.
//! The real descriptions pass (or the build would have failed).

#[allow(dead_code)]
#[path = "../build_check.rs"]
mod check;
#[path = "../build_deps.rs"]
mod deps;
#[allow(dead_code)]
#[path = "../build_fmi3.rs"]
mod fmi3;

use std::path::Path;

const PLANT: &str = "modelDescription/HypersonicVehicle.xml";

/// The panic message of `f`, which must panic.
fn panic_message(f: impl FnOnce() + std::panic::UnwindSafe) -> String {
    let e = std::panic::catch_unwind(f).expect_err("the check accepted a broken description");
    e.downcast_ref::<String>().cloned().or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string())).unwrap()
}

fn plant_text() -> String {
    std::fs::read_to_string(PLANT).unwrap()
}

/// `text` with `from` replaced once (it must occur).
fn mutate(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from} not in the description");
    text.replacen(from, to, 1)
}

#[test]
fn the_real_descriptions_pass() {
    for id in ["HypersonicVehicle", "LqrRigid", "LqrFlexible"] {
        let path = Path::new("modelDescription").join(format!("{id}.xml"));
        let md = check::parse(&path);
        assert!(md.vars.len() > 10, "{id}: {} variables", md.vars.len());
        check::check_table(&path, &md);
        let (xml3, vars3) = fmi3::render(&path);
        check::check_fmi3_agrees(&path, &md, &xml3, &vars3);
    }
}

#[test]
fn a_repeated_value_reference_fails() {
    let text = mutate(&plant_text(), r#"name="alpha" valueReference="1""#, r#"name="alpha" valueReference="0""#);
    let md = check::parse_str(Path::new(PLANT), &text);
    let m = panic_message(|| check::check_table(Path::new(PLANT), &md));
    assert!(m.contains("valueReference 0 used twice (variable alpha)"), "{m}");
}

#[test]
fn a_real_in_the_integer_range_fails() {
    let text = mutate(&plant_text(), r#"name="alpha" valueReference="1""#, r#"name="alpha" valueReference="1000""#);
    let md = check::parse_str(Path::new(PLANT), &text);
    let m = panic_message(|| check::check_table(Path::new(PLANT), &md));
    assert!(m.contains("Real variable alpha has valueReference 1000; Real value references are 0..=998"), "{m}");
}

#[test]
fn a_repeated_name_fails() {
    let text = mutate(&plant_text(), r#"name="alpha" valueReference="1""#, r#"name="v" valueReference="1""#);
    let md = check::parse_str(Path::new(PLANT), &text);
    let m = panic_message(|| check::check_table(Path::new(PLANT), &md));
    assert!(m.contains("duplicate variable name v"), "{m}");
}

/// The FMI 3.0 description read back must agree with the FMI 2.0 one: a changed unit, value
/// reference, causality or description in the rendered text fails.
#[test]
fn an_fmi3_description_that_disagrees_fails() {
    let path = Path::new(PLANT);
    let md = check::parse(path);
    let (xml3, vars3) = fmi3::render(path);
    let cases = [
        (r#"unit="m/s""#, r#"unit="km/h""#, "unit of v"),
        (
            r#"name="alpha" valueReference="1""#,
            r#"name="alpha" valueReference="997""#,
            "alpha is not in the Rust table",
        ),
        (
            r#"name="v" valueReference="0" causality="output""#,
            r#"name="v" valueReference="0" causality="local""#,
            "causality of v",
        ),
        (r#"description="flight speed (state)""#, r#"description="speed""#, "description of v"),
    ];
    for (from, to, want) in cases {
        let broken = mutate(&xml3, from, to);
        let (md, vars3) = (&md, &vars3);
        let m = panic_message(std::panic::AssertUnwindSafe(|| check::check_fmi3_agrees(path, md, &broken, vars3)));
        assert!(m.contains("FMI 2.0 and FMI 3.0 disagree") && m.contains(want), "{from} -> {to}: {m}");
    }
}

/// build_deps.rs on the plant's file (issue 24): the states' and calculated parameters' lists are
/// kept as written (v on mach0, h0, dv0); an output or a derivative gets the inputs it lists and
/// its states' parameters (`mach`: v, h; `thrust`: phi and the parameters of v, alpha, h, eta;
/// `der(theta)`: q's dq0 only); without the comment that allows it, every parameter again; an
/// InitialUnknown of no known kind fails.
#[test]
fn initial_dependencies_follow_the_rule() {
    let deps_of = |xml: &str, index: usize| -> Option<String> {
        let section = &xml[xml.find("<InitialUnknowns>").unwrap()..];
        let tag = format!("<Unknown index=\"{index}\"");
        let at = section.find(&tag)?;
        let element = &section[at..at + section[at..].find("/>").unwrap()];
        element.split("dependencies=\"").nth(1).map(|d| d.split('"').next().unwrap().to_string())
    };
    let xml = deps::with_initial_dependencies(&plant_text());
    let md = check::parse_str(Path::new(PLANT), &xml);
    let index = |name: &str| md.vars.iter().position(|v| v.name == name).unwrap() + 1;
    let list = |names: &[&str]| -> String {
        let mut v: Vec<usize> = names.iter().map(|n| index(n)).collect();
        v.sort();
        v.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ")
    };
    let union = |extra: &[&str], of: &[&str]| -> String {
        let mut set: std::collections::BTreeSet<usize> = extra.iter().map(|n| index(n)).collect();
        for s in of {
            set.extend(deps_of(&xml, index(s)).unwrap().split_whitespace().map(|d| d.parse::<usize>().unwrap()));
        }
        set.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ")
    };
    assert_eq!(deps_of(&xml, index("v")).unwrap(), list(&["mach0", "h0", "dv0"]));
    assert_eq!(deps_of(&xml, index("v_trim")).unwrap(), list(&["mach0", "h0"]));
    assert_eq!(deps_of(&xml, index("eta1_dot")).unwrap(), "");
    assert_eq!(deps_of(&xml, index("mach")).unwrap(), list(&["mach0", "h0", "dv0", "dh0"]));
    assert_eq!(deps_of(&xml, index("der(theta)")).unwrap(), list(&["dq0"]));
    assert_eq!(deps_of(&xml, index("der(eta1)")).unwrap(), "");
    assert_eq!(deps_of(&xml, index("thrust")).unwrap(), union(&["phi"], &["v", "alpha", "h", "eta1", "eta2", "eta3"]));
    let thrust = deps_of(&xml, index("thrust")).unwrap();
    assert!(
        !thrust.split(' ').any(|d| d == index("delta_e").to_string() || d == index("zeta").to_string()),
        "{thrust}"
    );
    // Without the comment deps::THROUGH_STATES: the outputs read every parameter.
    let params: Vec<String> = md
        .vars
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == "parameter")
        .map(|(i, _)| (i + 1).to_string())
        .collect();
    assert_eq!(params.len(), 40);
    let open = deps::with_initial_dependencies(&mutate(&plant_text(), deps::THROUGH_STATES, "(none)"));
    assert_eq!(deps_of(&open, 1).unwrap(), list(&["mach0", "h0", "dv0"]));
    assert_eq!(deps_of(&open, index("mach")).unwrap(), params.join(" "));
    assert_eq!(deps_of(&open, index("thrust")).unwrap(), format!("{} {}", index("phi"), params.join(" ")));
    // An output's hand-written list is kept as written.
    let mach = format!("<Unknown index=\"{}\"/>", index("mach"));
    let hand = mutate(
        &plant_text(),
        &format!("    {mach}\n    <Unknown index=\"13\"/>"),
        &format!("    <Unknown index=\"{}\" dependencies=\"32\"/>\n    <Unknown index=\"13\"/>", index("mach")),
    );
    assert_eq!(deps_of(&deps::with_initial_dependencies(&hand), index("mach")).unwrap(), "32");
    // An input is no InitialUnknown.
    let bad = mutate(
        &plant_text(),
        &format!("    {mach}\n"),
        &format!("    {mach}\n    <Unknown index=\"{}\"/>\n", index("phi")),
    );
    let msg = panic_message(move || {
        deps::with_initial_dependencies(&bad);
    });
    assert!(msg.contains("is neither a state, a calculated parameter, an output nor a derivative"), "{msg}");
}
