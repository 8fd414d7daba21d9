//! Fuzz fmi2DeSerializeFMUstate's parser: any bytes, for each FMU kind and interface, must give
//! Ok or a clean fmi2Error, never a panic. The first byte picks the kind (bits 0-5, modulo 5), the
//! instance's interface (bit 6: Model Exchange) and whether the frame's length and CRC-32 are
//! repaired first (bit 7), so that the fuzzer also reaches the payload parsing and validation
//! behind the checksum.
#![no_main]
use libfuzzer_sys::fuzz_target;
use waverider::fmi::fmu_state::check_serialized_state;
use waverider::fmi::slave::Kind;

fuzz_target!(|data: &[u8]| {
    let Some((&head, rest)) = data.split_first() else { return };
    let kind = match (head & 0x3f) % 5 {
        0 => Kind::Plant,
        1 => Kind::LqrRigid,
        2 => Kind::LqrFlexible,
        3 => Kind::LqiScheduled,
        _ => Kind::Command,
    };
    let mut bytes = rest.to_vec();
    if head & 0x80 != 0 && bytes.len() >= 16 {
        let len = bytes.len() - 16;
        bytes[8..12].copy_from_slice(&(len as u32).to_le_bytes());
        let crc = crc32fast::hash(&bytes[..12 + len]);
        bytes[12 + len..].copy_from_slice(&crc.to_le_bytes());
    }
    let _ = check_serialized_state(kind, head & 0x40 != 0, &bytes);
});
