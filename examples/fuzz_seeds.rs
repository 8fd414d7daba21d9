//! Writes the seed corpora of the fuzz targets (fuzz/corpus/*): serialized FMU states of each
//! kind, and call sequences that initialize, step, save and restore.
//! `cargo run --release --example fuzz_seeds`
use waverider::fmi::fmu_state::example_serialized_state;
use waverider::fmi::slave::Kind;

fn main() -> std::io::Result<()> {
    let dir = std::path::Path::new("fuzz/corpus/deserialize_state");
    std::fs::create_dir_all(dir)?;
    for (k, kind, name) in [
        (0u8, Kind::Plant, "plant"),
        (1, Kind::LqrRigid, "lqr_rigid"),
        (2, Kind::LqrFlexible, "lqr_flexible"),
        (3, Kind::LqiScheduled, "lqi_scheduled"),
        (4, Kind::Command, "command"),
    ] {
        for steps in [0, 3] {
            // 0x80: the target repairs length and CRC, so mutations reach the payload.
            let mut bytes = vec![k | 0x80];
            bytes.extend(example_serialized_state(kind, steps));
            std::fs::write(dir.join(format!("seed-{name}-{steps}")), bytes)?;
        }
    }
    let dir = std::path::Path::new("fuzz/corpus/call_sequence");
    std::fs::create_dir_all(dir)?;
    // First byte: kind = b % 5 (plant, LqrRigid, LqrFlexible, LqiScheduled, Command), Model
    // Exchange if (b / 5) % 2, FMI 3.0 if (b / 10) % 2. Then pairs (op, variable index) and arguments.
    // op codes: 0 setup, 1 enter init, 2 exit init, 3 DoStep (arg: h selector), 4 SetReal(vr, value),
    // 12 GetFMUstate, 13 SetFMUstate, 14 serialize round trip, 17 EnterContinuousTimeMode, 20 GetDerivatives
    let seqs: [(&str, Vec<u8>); 7] = [
        ("plant-cs", vec![0, 0, 0, 1, 0, 2, 0, 3, 0, 5, 0, 3, 0, 5, 1, 12, 0, 3, 0, 5, 2, 13, 0, 14, 3, 7]),
        ("lqr-cs", vec![1, 0, 0, 1, 1, 0, 2, 0, 4, 1, 4, 200, 3, 0, 5, 0, 6, 20]),
        ("plant-me", vec![5, 0, 0, 1, 0, 2, 0, 21, 0, 17, 0, 20, 0, 19, 0, 4, 20, 20, 0]),
        ("lqi-cs", vec![3, 0, 0, 1, 0, 2, 0, 3, 0, 5, 0, 12, 0, 3, 0, 5, 1, 13, 0, 14, 3, 7]),
        ("lqi-me", vec![8, 0, 0, 1, 0, 2, 0, 21, 0, 17, 0, 20, 0, 4, 0, 20, 0]),
        ("command-cs", vec![4, 0, 0, 1, 0, 2, 0, 3, 0, 5, 0, 3, 0, 5, 1, 12, 0, 14, 0, 6, 0]),
        ("plant-discard", vec![0, 0, 0, 1, 0, 2, 0, 4, 21, 4, 255, 3, 0, 5, 0, 23, 0]),
    ];
    for (name, s) in seqs {
        std::fs::write(dir.join(format!("seed-{name}")), s)?;
    }
    Ok(())
}
