//! Fuzz fmi2DeSerializeFMUstate's parser: any bytes, for each FMU kind, must give Ok or a clean
//! fmi2Error, never a panic. The first byte picks the kind; the rest are the serialized bytes.
#![no_main]
use libfuzzer_sys::fuzz_target;
use waverider::fmi2::{check_serialized_state, slave::Kind};

fuzz_target!(|data: &[u8]| {
    if data.is_empty() {
        return;
    }
    let kind = match data[0] % 3 {
        0 => Kind::Plant,
        1 => Kind::LqrRigid,
        _ => Kind::LqrFlexible,
    };
    let _ = check_serialized_state(kind, &data[1..]);
});
