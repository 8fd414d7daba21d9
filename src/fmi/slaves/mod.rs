//! The slaves: what each FMU computes, over the FMI 2.0 value references of its model
//! description, knowing neither standard (the core in `crate::fmi::core` drives them through the
//! `Slave` trait).

pub mod actuators;
pub mod command;
pub mod controller;
/// The design model the controllers' parameters describe (rigid or flexible).
pub mod design_model;
pub mod lqi;
pub mod plant;

use super::description::Var3;
use super::generated;
use super::slave::{Kind, Slave};

/// One FMU this library serves: what the core needs to instantiate it and to look up its FMI 3.0
/// variables, so that the core names no slave.
pub struct Entry {
    /// Which FMU.
    pub kind: Kind,
    /// Its modelIdentifier.
    pub model_identifier: &'static str,
    /// The FMI 2.0 GUID, also the FMI 3.0 instantiation token.
    pub guid: &'static str,
    /// A slave at its start values.
    pub new: fn() -> Box<dyn Slave>,
    /// Its FMI 3.0 variables.
    pub fmi3_variables: &'static [Var3],
}

/// Every FMU of the library, in the order the refusal of an unknown GUID lists them.
pub static REGISTRY: [Entry; 6] = [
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
    Entry {
        kind: Kind::Actuators,
        model_identifier: generated::actuators::MODEL_IDENTIFIER,
        guid: generated::actuators::GUID,
        new: || Box::new(actuators::ActuatorsSlave::default()),
        fmi3_variables: generated::actuators::FMI3_VARIABLES,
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
        let kinds =
            [Kind::Plant, Kind::LqrRigid, Kind::LqrFlexible, Kind::LqiScheduled, Kind::Command, Kind::Actuators];
        assert_eq!(REGISTRY.len(), kinds.len());
        for k in kinds {
            assert_eq!(REGISTRY.iter().filter(|e| e.kind == k).count(), 1, "{k:?}");
            assert_eq!((by_kind(k).new)().kind(), k);
            assert_eq!(by_token(by_kind(k).guid).map(|e| e.kind), Some(k));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{command, controller, lqi, plant};
    use crate::fmi::description::{Start, VarType};
    use crate::fmi::generated;
    use crate::fmi::slave::Slave;

    /// Every start value of the three model descriptions equals the Rust default it stands for
    /// (`Params::default()`, the controller defaults), so XML and code cannot drift.
    fn check<H>(info: &crate::fmi::description::ModelInfo<H>, mut slave: impl Slave) {
        let mut checked = 0;
        for v in info.variables {
            let Some(start) = v.start else { continue };
            let ok = match (start, v.ty) {
                (Start::Real(s), VarType::Real) => slave.get_real(v.vr).unwrap().to_bits() == s.to_bits(),
                (Start::Integer(s), VarType::Integer) => slave.get_integer(v.vr).unwrap() == s,
                (Start::Boolean(s), VarType::Boolean) => slave.get_boolean(v.vr).unwrap() == s,
                _ => false,
            };
            assert!(ok, "{}: start of {} differs from the Rust default", info.model_identifier, v.name);
            checked += 1;
        }
        // A floor against a description whose start values are not read at all: the Command,
        // the smallest, declares 29 (v0, h0, rate_v, rate_h, segments, 8 x (time, v, h)), under
        // the former floor of 30 that fitted the plant and the regulators.
        assert!(checked > 20, "{}: {checked}", info.model_identifier);
    }

    #[test]
    fn xml_starts_equal_rust_defaults() {
        check(&plant::INFO, plant::PlantSlave::default());
        check(&controller::INFO_RIGID, controller::ControllerSlave::new(false));
        check(&controller::INFO_FLEXIBLE, controller::ControllerSlave::new(true));
        check(&lqi::INFO, lqi::LqiSlave::default());
        check(&command::INFO, command::CommandSlave::default());
    }

    /// The LqiScheduled inputs and the Command's start values are the flexible design trim at
    /// Ma 8 / 26 km, to the last bit (so left unconnected, each holds that trim).
    #[test]
    fn lqi_and_command_starts_are_the_design_trim() {
        let v = crate::model::Vehicle::new(crate::model::Params::default()).unwrap();
        let t = crate::analysis::trim(&v, 8.0, 26000.0).unwrap();
        for i in 0..11 {
            assert_eq!(t.x[i].to_bits(), lqi::INPUT_START[i].to_bits(), "{}", crate::model::STATE_NAMES[i]);
        }
        assert_eq!((lqi::INPUT_START[11], lqi::INPUT_START[12]), (t.x[0], t.x[3]));
        assert_eq!((command::V0_START, command::H0_START), (t.x[0], t.x[3]));
    }

    /// The plant's input start values are the nominal flexible trim (so it starts in equilibrium).
    #[test]
    fn plant_input_start_is_the_nominal_trim() {
        let v = crate::model::Vehicle::new(crate::model::Params::default()).unwrap();
        let t = crate::analysis::trim(&v, 8.0, 26000.0).unwrap();
        assert!((t.u[0] - plant::INPUT_START[0]).abs() < 1e-12 && (t.u[1] - plant::INPUT_START[1]).abs() < 1e-12);
    }

    /// Every variable of each description resolves (also enforced at compile time), each base
    /// type's index is sorted (the lookup is a binary search), and the value references are
    /// unique over all four base types together (also enforced by build.rs), each in its type's
    /// range (Real 0..=998, Integer 1000..=1999, Boolean 2000..=2999).
    #[test]
    fn value_references_are_unique() {
        for (id, index) in [
            ("HypersonicVehicle", plant::INFO.index),
            ("LqrRigid", controller::INFO_RIGID.index),
            ("LqrFlexible", controller::INFO_FLEXIBLE.index),
            ("LqiScheduled", lqi::INFO.index),
            ("Command", command::INFO.index),
        ] {
            check_unique(id, index);
        }
        fn check_unique(id: &str, ids: [&[(u32, usize)]; 4]) {
            let ranges = [0..=998, 1000..=1999, 2000..=2999, 3000..=3999];
            let mut all = Vec::new();
            for (t, idx) in ids.iter().enumerate() {
                assert!(idx.windows(2).all(|w| w[0].0 < w[1].0), "{id}: index {t} not sorted");
                for e in idx.iter() {
                    assert!(ranges[t].contains(&e.0), "{id}: value reference {} of type {t} out of its range", e.0);
                    all.push(e.0);
                }
            }
            let n = all.len();
            all.sort();
            all.dedup();
            assert_eq!(all.len(), n, "{id}: a value reference is used by two base types");
            assert!(n > 0, "{id}: no variables");
        }
    }

    /// FNV-1a (64 bit) of the variable table: name, value reference, type, causality,
    /// variability and initial of every variable, in order. Stable (not std's DefaultHasher).
    fn table_hash<H>(info: &crate::fmi::description::ModelInfo<H>) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        for v in info.variables {
            let line =
                format!("{}|{}|{:?}|{:?}|{:?}|{:?}\n", v.name, v.vr, v.ty, v.causality, v.variability, v.initial);
            for b in line.bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0100_0000_01b3);
            }
        }
        h
    }

    /// The FMI 2.0 GUID identifies the interface contract: an importer that cached one FMU's
    /// value references must not accept a changed table under the same GUID. Each GUID is
    /// pinned here to the hash of its variable table; a change of the table fails this test
    /// until the GUID in modelDescription/<id>.xml is renewed and the pair below updated.
    #[test]
    fn guid_is_pinned_to_the_variable_table() {
        let pinned = [
            (plant::INFO.guid, table_hash(&plant::INFO), "HypersonicVehicle"),
            (controller::INFO_RIGID.guid, table_hash(&controller::INFO_RIGID), "LqrRigid"),
            (controller::INFO_FLEXIBLE.guid, table_hash(&controller::INFO_FLEXIBLE), "LqrFlexible"),
            (lqi::INFO.guid, table_hash(&lqi::INFO), "LqiScheduled"),
            (command::INFO.guid, table_hash(&command::INFO), "Command"),
        ];
        let want: [(&str, u64); 5] = [
            ("{09a886ee-520f-4a44-b3e6-cd98af2bd7cf}", 0x07c7_e756_8e43_b577),
            ("{53d12356-680c-4337-911e-868b2ba6069b}", 0x0137_1bc1_f9d5_1a4c),
            ("{4f65a0f3-1080-4022-a003-7263b0196201}", 0x29ee_2598_30a6_e5a0),
            ("{3e8b1c47-9a2d-4f6e-b5c3-7d1a0e9f2b64}", 0x4b26_3ed7_5acd_2c64),
            ("{7d3f5a91-2c4e-4b8a-9e61-0f5c2a8d4b31}", 0xddc8_1769_420d_2fa4),
        ];
        for ((guid, hash, id), (g, h)) in pinned.iter().zip(want) {
            assert_eq!(
                (*guid, *hash),
                (g, h),
                "{id}: the variable table (hash {hash:#018x}) or GUID {guid} changed: renew the GUID in modelDescription/{id}.xml and pin the new pair here"
            );
        }
        let mut guids: Vec<&str> = pinned.iter().map(|p| p.0).collect();
        guids.sort();
        guids.dedup();
        assert_eq!(guids.len(), 5, "the five FMUs have distinct GUIDs");
    }

    /// The FMI 3.0 variables stand for every FMI 2.0 scalar exactly once (arrays for `K[i,j]`,
    /// `x_trim[i]`, `u_trim[i]`), plus `time`; their value references are unique and sorted (the
    /// core's lookup is a binary search).
    #[test]
    fn fmi3_variables_cover_every_fmi2_scalar_once() {
        use crate::fmi::description::Var3;
        type Index = [&'static [(u32, usize)]; 4];
        let fmus: [(&[Var3], Index); 5] = [
            (generated::hypersonic_vehicle::FMI3_VARIABLES, plant::INFO.index),
            (generated::lqr_rigid::FMI3_VARIABLES, controller::INFO_RIGID.index),
            (generated::lqr_flexible::FMI3_VARIABLES, controller::INFO_FLEXIBLE.index),
            (generated::lqi_scheduled::FMI3_VARIABLES, lqi::INFO.index),
            (generated::command::FMI3_VARIABLES, command::INFO.index),
        ];
        for (vars, index) in fmus {
            let mut covered: Vec<(usize, u32)> =
                vars.iter().flat_map(|v| v.elements.iter().map(move |&e| (v.ty as usize, e))).collect();
            covered.sort();
            let mut all: Vec<(usize, u32)> = (0..4).flat_map(|t| index[t].iter().map(move |e| (t, e.0))).collect();
            all.sort();
            assert_eq!(covered, all);
            assert!(vars.windows(2).all(|w| w[0].vr < w[1].vr));
            assert_eq!(vars.iter().filter(|v| v.independent).count(), 1);
        }
        let k = generated::lqr_flexible::FMI3_VARIABLES.iter().find(|v| v.name == "K").unwrap();
        assert_eq!((k.ty3, k.elements.len()), ("Float64", 22));
    }
}
