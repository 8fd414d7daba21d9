//! dist/ssp/closed-loop-lqr-flexible-actuated.ssp and dist/osp/closed-loop-lqr-flexible-actuated/
//! (issue 26): the closed loop of `write_ssp` with the `Actuators` FMU between LqrFlexible and
//! HypersonicVehicle (controller phi, delta_e -> actuators phi_cmd, delta_e_cmd; actuators phi,
//! delta_e -> plant), the actuators at their defaults (docs/actuators.md).

use crate::parts::{Entries, connectors, controller_params, plant_params, ssd_head, ssd_tail, write_ssp_archive};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use waverider::model::actuators::{ACTUATOR_NAMES, Actuators};
use waverider::model::{INPUT_NAMES, STATE_NAMES};

pub const NAME: &str = "closed-loop-lqr-flexible-actuated";
const DESCRIPTION: &str = "HypersonicVehicle (flexible, Ma 8 / 26 km, dv0 = +10 m/s, dalpha0 = +0.01 rad) in closed loop with LqrFlexible through the Actuators (servo, fuel valve, input delay; defaults)";

type Binding = (&'static str, &'static str, String);
/// (instance, FMU, outputs, inputs, bindings).
type Component = (&'static str, &'static str, Vec<&'static str>, Vec<&'static str>, Vec<Binding>);
type R<T> = Result<T, Box<dyn std::error::Error>>;

/// The three components (see [`Component`]).
fn components() -> Vec<Component> {
    let act: Vec<Binding> =
        ACTUATOR_NAMES.iter().zip(Actuators::default().values()).map(|(n, v)| (*n, "Real", format!("{v:?}"))).collect();
    vec![
        ("controller", "LqrFlexible", INPUT_NAMES.to_vec(), STATE_NAMES.to_vec(), controller_params()),
        ("actuators", "Actuators", INPUT_NAMES.to_vec(), vec!["phi_cmd", "delta_e_cmd"], act),
        ("plant", "HypersonicVehicle", STATE_NAMES.to_vec(), INPUT_NAMES.to_vec(), plant_params()),
    ]
}

/// (from instance, its variable, to instance, its variable).
fn connections() -> Vec<(&'static str, &'static str, &'static str, &'static str)> {
    let mut c: Vec<_> = STATE_NAMES.iter().map(|&n| ("plant", n, "controller", n)).collect();
    c.push(("controller", "phi", "actuators", "phi_cmd"));
    c.push(("controller", "delta_e", "actuators", "delta_e_cmd"));
    c.extend(INPUT_NAMES.iter().map(|&n| ("actuators", n, "plant", n)));
    c
}

/// The SSP 1.0 archive (as `write_ssp`).
pub fn write_ssp(out: &Path) -> R<PathBuf> {
    let comps = components();
    let id = crate::ssd::ident(NAME)?;
    let mut ssd =
        format!("{}<ssd:System name=\"{id}\" description=\"{DESCRIPTION}\">\n    <ssd:Elements>\n", ssd_head(&id));
    for (inst, fmu, outs, ins, _) in &comps {
        let _ = write!(
            ssd,
            "      <ssd:Component name=\"{inst}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{fmu}.fmu\">\n{}        \
             <ssd:ParameterBindings>\n          <ssd:ParameterBinding source=\"resources/{inst}.ssv\"/>\n        </ssd:ParameterBindings>\n      </ssd:Component>\n",
            connectors(outs, ins)
        );
    }
    ssd.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for (from, fv, to, tv) in connections() {
        let _ = writeln!(
            ssd,
            "      <ssd:Connection startElement=\"{from}\" startConnector=\"{fv}\" endElement=\"{to}\" endConnector=\"{tv}\"/>"
        );
    }
    ssd_tail(&mut ssd, &id, waverider::sim::SimConfig::default().duration);
    let parts: Vec<_> = comps.iter().map(|(inst, fmu, _, _, params)| (*inst, *fmu, params.as_slice())).collect();
    write_ssp_archive(out, NAME, &ssd, &parts, Entries::PerComponent)
}

/// libcosim's OspSystemStructure.xml with the FMUs beside it (as `write_osp`).
pub fn write_osp(out: &Path) -> R<PathBuf> {
    let dir = out.join("osp").join(NAME);
    std::fs::create_dir_all(&dir)?;
    let mut x = String::from(
        "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<OspSystemStructure xmlns=\"http://opensimulationplatform.com/MSMI/OSPSystemStructure\" version=\"0.1\">\n    \
         <StartTime>0.0</StartTime>\n    <BaseStepSize>0.005</BaseStepSize>\n    <Algorithm>fixedStep</Algorithm>\n    <Simulators>\n",
    );
    for (inst, fmu, _, _, params) in components() {
        let _ = writeln!(x, "        <Simulator name=\"{inst}\" source=\"{fmu}.fmu\">\n            <InitialValues>");
        for (n, ty, v) in &params {
            let _ = writeln!(x, "                <InitialValue variable=\"{n}\"><{ty} value=\"{v}\"/></InitialValue>");
        }
        x.push_str("            </InitialValues>\n        </Simulator>\n");
        std::fs::copy(out.join(format!("{fmu}.fmu")), dir.join(format!("{fmu}.fmu")))?;
    }
    x.push_str("    </Simulators>\n    <Connections>\n");
    for (from, fv, to, tv) in connections() {
        let _ = writeln!(
            x,
            "        <VariableConnection>\n            <Variable simulator=\"{from}\" name=\"{fv}\"/>\n            <Variable simulator=\"{to}\" name=\"{tv}\"/>\n        </VariableConnection>"
        );
    }
    x.push_str("    </Connections>\n</OspSystemStructure>\n");
    std::fs::write(dir.join("OspSystemStructure.xml"), x)?;
    Ok(dir.join("OspSystemStructure.xml"))
}
