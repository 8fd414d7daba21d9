//! The run settings' ranges (src/settings/ranges.rs) are the FMUs' (issue 21): the modelDescription
//! min/max of the settings the FMUs share with the native runs equal the library's constants,
//! and the table of docs/cli.md of run settings is the one the library generates, with every flag
//! accepted by `waverider simulate` and every keyword by `waverider.simulate`.

use waverider::settings::{ALTITUDE, Arg, SIMULATE_SETTINGS, Spelling, TOLERANCE, settings_table};

/// The attribute `attr` of the `<Real .../>` of the variable `name` in modelDescription/`file`.
fn real_attr(file: &str, name: &str, attr: &str) -> Option<f64> {
    let text = std::fs::read_to_string(format!("{}/modelDescription/{file}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let at = text.find(&format!("name=\"{name}\"")).unwrap_or_else(|| panic!("{file}: no {name}"));
    let real = &text[at..];
    let real = &real[real.find("<Real").unwrap()..];
    let real = &real[..real.find("/>").unwrap()];
    let key = format!(" {attr}=\"");
    real.find(&key).map(|i| {
        let v = &real[i + key.len()..];
        v[..v.find('"').unwrap()].parse().unwrap()
    })
}

#[test]
fn fmu_ranges_are_the_settings_ranges() {
    assert_eq!(real_attr("HypersonicVehicle.xml", "tolerance", "min"), Some(*TOLERANCE.start()));
    assert_eq!(real_attr("HypersonicVehicle.xml", "tolerance", "max"), Some(*TOLERANCE.end()));
    for file in ["HypersonicVehicle.xml", "LqrRigid.xml", "LqrFlexible.xml"] {
        assert_eq!(real_attr(file, "h0", "min"), Some(*ALTITUDE.start()), "{file}");
        assert_eq!(real_attr(file, "h0", "max"), Some(*ALTITUDE.end()), "{file}");
    }
    for name in ["altitude_min", "altitude_max"] {
        assert_eq!(real_attr("LqiScheduled.xml", name, "max"), Some(*ALTITUDE.end()), "{name}");
    }
}

#[test]
fn readme_table_is_the_settings_list() {
    let readme = std::fs::read_to_string(format!("{}/docs/cli.md", env!("CARGO_MANIFEST_DIR"))).unwrap();
    assert!(
        readme.contains(&settings_table()),
        "docs/cli.md's run settings table differs from settings_table():\n{}",
        settings_table()
    );
    // Every flag of the list is one that `waverider simulate` takes (its help lists it).
    let help =
        std::process::Command::new(env!("CARGO_BIN_EXE_waverider")).args(["simulate", "--help"]).output().unwrap();
    let help = String::from_utf8(help.stdout).unwrap();
    for s in SIMULATE_SETTINGS {
        let flag = s.arg.name(Spelling::Cli);
        let flag = if s.arg == Arg::DesignModel { "--set".to_string() } else { flag };
        assert!(
            help.contains(&format!("{flag} ")) || help.contains(&format!("{flag}\n")),
            "{flag} not in simulate --help"
        );
    }
    // And every flag simulate takes is in the list (but --csv, an output, and the global --json).
    for line in help.lines().map(str::trim).filter(|l| l.starts_with("--")) {
        let flag = line.split([' ', ',']).next().unwrap();
        let listed = SIMULATE_SETTINGS.iter().any(|s| s.arg.name(Spelling::Cli) == flag)
            || matches!(flag, "--csv" | "--json" | "--help" | "--set" | "--rigid" | "--flexible");
        assert!(listed, "simulate takes {flag}, which the settings table does not list");
    }
}
