//! What an SSD needs beyond the SSP 1.0 standard for OpenModelica's OMSimulator (issue 24) to load
//! it as shipped: identifier names, and OMSimulator's vendor annotations (`org.openmodelica`).
//! Other hosts (fmpy's SSP runner, libcosim) skip a vendor annotation they do not know (the SSP 1.0
//! schema's `ssc:Annotation` holds any content, named by its `type`), so they read the same system.
//!
//! OMSimulator 2.1.3 (src/OMSimulatorLib/Model.cpp, System.cpp, SystemWC.cpp):
//! - the SSD's and the systems' names become its component references and must match
//!   `^[a-zA-Z][a-zA-Z0-9_]*$` (ComRef::isValidIdent); else "not a valid ident" and an abort;
//! - the system's type comes only from `oms:SimulationInformation` in the system's annotation:
//!   `oms:FixedStepMaster` (description "oms-ma") makes a weakly coupled (Co-Simulation) system
//!   stepping at `stepSize`; without it "[NewSystem] internal error";
//! - a DefaultExperiment without its `oms:SimulationInformation` annotation loads with the warning
//!   "Wrong/deprecated content detected"; that annotation names the result file, its logging
//!   interval and buffer size and the signal filter (".*": every signal, OMSimulator's default).

/// The namespace OMSimulator writes for its annotations (Snapshot.cpp).
pub const OMS_NAMESPACE: &str = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// OMSimulator's default tolerances (Flags.cpp), written where its own export writes them. Our
/// Co-Simulation FMUs do not use a host's tolerance (the plant integrates to its `tolerance`
/// parameter, relative to the state nominals), so the value changes nothing.
const OMS_DEFAULT_TOLERANCE: &str = "0.0001";

/// `name` as an SSD/system name every host accepts: `-` becomes `_`; anything else outside
/// `^[a-zA-Z][a-zA-Z0-9_]*$` is an error (the file names keep their dashes).
pub fn ident(name: &str) -> Result<String, String> {
    let id = name.replace('-', "_");
    let mut chars = id.chars();
    let valid =
        chars.next().is_some_and(|c| c.is_ascii_alphabetic()) && chars.all(|c| c.is_ascii_alphanumeric() || c == '_');
    if valid { Ok(id) } else { Err(format!("SSD name '{name}' does not become an identifier ^[a-zA-Z][a-zA-Z0-9_]*$")) }
}

/// The system's `ssd:Annotations` (indented for a system directly under the SSD's root):
/// OMSimulator's fixed-step master at the loop's communication step `step` [s].
pub fn system_annotations(step: f64) -> String {
    format!(
        "    <ssd:Annotations>\n      <ssc:Annotation type=\"org.openmodelica\">\n        <oms:Annotations>\n          \
         <oms:SimulationInformation>\n            <oms:FixedStepMaster description=\"oms-ma\" stepSize=\"{step:?}\" \
         absoluteTolerance=\"{OMS_DEFAULT_TOLERANCE}\" relativeTolerance=\"{OMS_DEFAULT_TOLERANCE}\"/>\n          \
         </oms:SimulationInformation>\n        </oms:Annotations>\n      </ssc:Annotation>\n    </ssd:Annotations>\n"
    )
}

/// `ssd:DefaultExperiment` from `start` to `stop` [s], with OMSimulator's annotation (its defaults:
/// the result file `<name>_res.mat`, every step logged, every signal).
pub fn default_experiment(name: &str, start: f64, stop: f64) -> String {
    format!(
        "  <ssd:DefaultExperiment startTime=\"{start:?}\" stopTime=\"{stop:?}\">\n    <ssd:Annotations>\n      \
         <ssc:Annotation type=\"org.openmodelica\">\n        <oms:Annotations>\n          <oms:SimulationInformation \
         resultFile=\"{name}_res.mat\" loggingInterval=\"0.0\" bufferSize=\"1\" signalFilter=\".*\"/>\n        \
         </oms:Annotations>\n      </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>\n"
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_become_identifiers() {
        assert_eq!(ident("closed-loop-lqr-flexible").unwrap(), "closed_loop_lqr_flexible");
        assert_eq!(ident("climb-lqi-scheduled").unwrap(), "climb_lqi_scheduled");
        for bad in ["", "1loop", "-loop", "loop.x", "loop x"] {
            assert!(ident(bad).is_err(), "{bad}");
        }
    }
}
