//! The slaves: what each FMU computes, over the FMI 2.0 value references of its model
//! description, knowing neither standard (the core in `crate::fmi::core` drives them through the
//! `Slave` trait).

pub mod command;
pub mod controller;
pub mod design_model;
pub mod lqi;
pub mod plant;

use super::description::Var3;
use super::generated;
use super::slave::{Kind, Slave};

/// One FMU this library serves: what the core needs to instantiate it and to look up its FMI 3.0
/// variables, so that the core names no slave.
pub struct Entry {
    pub kind: Kind,
    pub model_identifier: &'static str,
    /// The FMI 2.0 GUID, also the FMI 3.0 instantiation token.
    pub guid: &'static str,
    /// A slave at its start values.
    pub new: fn() -> Box<dyn Slave>,
    pub fmi3_variables: &'static [Var3],
}

/// Every FMU of the library, in the order the refusal of an unknown GUID lists them.
pub static REGISTRY: [Entry; 5] = [
    Entry {
        kind: Kind::Plant,
        model_identifier: generated::hypersonic_vehicle::MODEL_IDENTIFIER,
        guid: generated::hypersonic_vehicle::GUID,
        new: || Box::new(plant::PlantSlave::default()),
        fmi3_variables: generated::hypersonic_vehicle::FMI3_VARIABLES,
    },
    Entry {
        kind: Kind::LqrRigid,
        model_identifier: generated::lqr_rigid::MODEL_IDENTIFIER,
        guid: generated::lqr_rigid::GUID,
        new: || Box::new(controller::ControllerSlave::new(false)),
        fmi3_variables: generated::lqr_rigid::FMI3_VARIABLES,
    },
    Entry {
        kind: Kind::LqrFlexible,
        model_identifier: generated::lqr_flexible::MODEL_IDENTIFIER,
        guid: generated::lqr_flexible::GUID,
        new: || Box::new(controller::ControllerSlave::new(true)),
        fmi3_variables: generated::lqr_flexible::FMI3_VARIABLES,
    },
    Entry {
        kind: Kind::LqiScheduled,
        model_identifier: generated::lqi_scheduled::MODEL_IDENTIFIER,
        guid: generated::lqi_scheduled::GUID,
        new: || Box::new(lqi::LqiSlave::default()),
        fmi3_variables: generated::lqi_scheduled::FMI3_VARIABLES,
    },
    Entry {
        kind: Kind::Command,
        model_identifier: generated::command::MODEL_IDENTIFIER,
        guid: generated::command::GUID,
        new: || Box::new(command::CommandSlave::default()),
        fmi3_variables: generated::command::FMI3_VARIABLES,
    },
];

/// The FMU of a GUID (FMI 2.0) or instantiation token (FMI 3.0, the same string).
pub fn by_token(token: &str) -> Option<&'static Entry> {
    REGISTRY.iter().find(|e| e.guid == token)
}

/// The FMU of a kind (every kind is registered: see the test below).
pub fn by_kind(kind: Kind) -> &'static Entry {
    REGISTRY.iter().find(|e| e.kind == kind).expect("every Kind is in REGISTRY")
}

#[cfg(test)]
mod registry_tests {
    use super::*;

    #[test]
    fn every_kind_once_and_its_slave_is_of_that_kind() {
        let kinds = [Kind::Plant, Kind::LqrRigid, Kind::LqrFlexible, Kind::LqiScheduled, Kind::Command];
        assert_eq!(REGISTRY.len(), kinds.len());
        for k in kinds {
            assert_eq!(REGISTRY.iter().filter(|e| e.kind == k).count(), 1, "{k:?}");
            assert_eq!((by_kind(k).new)().kind(), k);
            assert_eq!(by_token(by_kind(k).guid).map(|e| e.kind), Some(k));
        }
    }
}
