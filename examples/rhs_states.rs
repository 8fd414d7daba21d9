//! Single-thread cost of one right-hand side over random states like those of
//! `examples/bench_python.py`'s `rhs_batch` (the flexible trim at Ma 8 / 26 km plus normal
//! perturbations of the same scales; a xorshift generator here, numpy's there), which take the
//! model's branches as a batch does, unlike a benchmark that repeats one state.
//!
//! `cargo run --release --example rhs_states [N] [ROUNDS]` prints the median and the best of
//! ROUNDS (default 10) rounds over N states (default 100 000), in µs a state. The instruction
//! count per rhs is machine-independent: with N = 5000,
//! `valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/rhs_states 5000 R`
//! for R = 1 and R = 3, (Ir(3) − Ir(1)) / 10 000.
use std::hint::black_box;
use std::time::Instant;
use waverider::analysis::trim;
use waverider::model::{Input, Params, State, Vehicle};

/// Standard normal numbers: xorshift64 and Box-Muller (deterministic, no dependency).
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        ((self.0 >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn next(&mut self) -> f64 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f64::consts::TAU * b).cos()
    }
}

const USAGE: &str = "usage: rhs_states [N] [ROUNDS] (positive integers; default 100000 10)";

/// The positional arguments N and ROUNDS, or the reason they are refused.
fn arguments() -> Result<(usize, usize), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() > 2 {
        return Err(format!("expected at most 2 arguments, got {}", args.len()));
    }
    let get = |i: usize, name: &str, default: usize| match args.get(i) {
        None => Ok(default),
        Some(s) => match s.parse::<usize>() {
            Ok(v) if v > 0 => Ok(v),
            _ => Err(format!("{name}: expected a positive integer, got {s:?}")),
        },
    };
    Ok((get(0, "N", 100_000)?, get(1, "ROUNDS", 10)?))
}

fn main() {
    let (n, rounds) = arguments().unwrap_or_else(|e| {
        eprintln!("rhs_states: {e}\n{USAGE}");
        std::process::exit(2)
    });
    let veh = Vehicle::new(Params::default()).expect("nominal parameters");
    let t = trim(&veh, 8.0, 26000.0).expect("the nominal trim");
    let scale = [10.0, 1e-3, 1e-3, 10.0, 1e-3, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2, 1e-2];
    let mut g = Normal(12345);
    let states: Vec<(State, Input)> = (0..n)
        .map(|_| {
            let x = State::from_fn(|j, _| t.x[j] + g.next() * scale[j]);
            (x, Input::new(t.u[0] + 1e-3 * g.next(), t.u[1] + 1e-3 * g.next()))
        })
        .collect();
    let mut times = Vec::with_capacity(rounds);
    let mut sum = 0.0;
    for _ in 0..rounds {
        let t0 = Instant::now();
        for (x, u) in &states {
            sum += veh.rhs(black_box(x), black_box(u)).expect("a state near the trim")[0];
        }
        times.push(t0.elapsed().as_secs_f64() * 1e6 / n as f64);
    }
    times.sort_by(f64::total_cmp);
    let median = if rounds % 2 == 1 { times[rounds / 2] } else { 0.5 * (times[rounds / 2 - 1] + times[rounds / 2]) };
    println!(
        "rhs over {n} random states near the trim, one thread: median {:.3} µs, best {:.3} µs a state \
         ({rounds} rounds; checksum {sum:.6e})",
        median, times[0]
    );
}
