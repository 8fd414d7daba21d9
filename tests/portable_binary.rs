//! The packaged binary is portable (issue 4): built with cargo-zigbuild against glibc 2.17, it
//! needs no newer GLIBC symbol version, links only the C runtime, and exports the 44 fmi2
//! functions and the 75 fmi3 functions (issue 13) and nothing else. Uses binutils (objdump,
//! readelf) on the .so in each FMU, FMI 2.0 (`dist/`, `binaries/linux64`) and FMI 3.0
//! (`dist/fmi3/`, `binaries/x86_64-linux`).

use std::process::Command;

fn extracted(id: &str, fmi3: bool) -> std::path::PathBuf {
    let dist = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("dist");
    let (fmu, platform) = if fmi3 {
        (dist.join("fmi3").join(format!("{id}.fmu")), "x86_64-linux")
    } else {
        (dist.join(format!("{id}.fmu")), "linux64")
    };
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&fmu).expect("dist/*.fmu: run `make fmus`")).unwrap();
    let mut so = zip.by_name(&format!("binaries/{platform}/{id}.so")).unwrap();
    let dir =
        std::env::temp_dir().join(format!("waverider-portable-{}-{}", std::process::id(), if fmi3 { 3 } else { 2 }));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{id}.so"));
    std::io::copy(&mut so, &mut std::fs::File::create(&path).unwrap()).unwrap();
    path
}

fn tool(cmd: &str, args: &[&str], path: &std::path::Path) -> String {
    let out = Command::new(cmd).args(args).arg(path).output().unwrap_or_else(|e| panic!("{cmd}: {e} (binutils)"));
    assert!(out.status.success(), "{cmd} failed");
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn version(v: &str) -> Vec<u32> {
    v.split('.').map(|p| p.parse().unwrap()).collect()
}

#[test]
fn glibc_floor_needed_and_exports() {
    for (id, fmi3) in ["HypersonicVehicle", "LqrRigid", "LqrFlexible", "LqiScheduled", "Command", "Actuators"]
        .into_iter()
        .flat_map(|id| [(id, false), (id, true)])
    {
        let so = extracted(id, fmi3);
        let dyn_syms = tool("objdump", &["-T"], &so);
        let max = dyn_syms
            .split_whitespace()
            .filter_map(|w| {
                w.strip_prefix("GLIBC_").or_else(|| w.strip_prefix("(GLIBC_")).map(|v| v.trim_end_matches(')'))
            })
            .filter(|v| v.chars().all(|c| c.is_ascii_digit() || c == '.'))
            .map(version)
            .max()
            .expect("GLIBC versions");
        assert!(
            max <= version("2.17"),
            "{id}: needs GLIBC_{max:?} > 2.17 (build with cargo zigbuild --target x86_64-unknown-linux-gnu.2.17)"
        );

        let dynamic = tool("readelf", &["-d"], &so);
        let allowed = ["libc.so", "libm.so", "libpthread.so", "libdl.so", "ld-linux", "libgcc_s.so"];
        for line in dynamic.lines().filter(|l| l.contains("(NEEDED)")) {
            let lib = line.split('[').nth(1).and_then(|s| s.split(']').next()).unwrap();
            assert!(allowed.iter().any(|a| lib.starts_with(a)), "{id}: NEEDED {lib} is not in {allowed:?}");
        }

        let exports: Vec<String> = dyn_syms
            .lines()
            .filter(|l| l.contains(" DF ") && l.contains(".text"))
            .filter_map(|l| l.split_whitespace().last().map(str::to_string))
            .collect();
        let fmi2 = exports.iter().filter(|e| e.starts_with("fmi2")).count();
        let fmi3_count = exports.iter().filter(|e| e.starts_with("fmi3")).count();
        assert_eq!((fmi2, fmi3_count, exports.len()), (44, 75, 119), "{id}: {exports:?}");
    }
}
