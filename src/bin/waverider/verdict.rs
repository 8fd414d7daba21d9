//! `waverider verdict`: the verdict of a trajectory flown elsewhere, by the rule the native
//! loop uses (MODEL.md S-10.5).

use crate::common::{CliResult, Common, parse_list, refuse_run_flags};
use crate::tables::read_table_text;
use clap::{Args, ValueEnum};
use waverider::model::STATE_NAMES;
use waverider::settings::ScenarioError;
use waverider::sim::scenario::Trajectory;
use waverider::sim::{Reference, SimConfig};

#[derive(Args, Clone)]
pub(crate) struct VerdictArgs {
    /// Trajectory CSV with a header: `time` and the state columns by name (simulate's CSV;
    /// other columns are ignored); `-` reads stdin.
    #[arg(long)]
    pub(crate) csv: std::path::PathBuf,
    /// `csv`, or `f64`: rows of time and the n states (n = the length of --x-trim) as
    /// little-endian f64, no header (what a program hands over fastest).
    #[arg(long, value_enum, default_value_t = TableFormat::Csv)]
    pub(crate) format: TableFormat,
    /// The plant's trim x*, 5 (rigid) or 11 values: the divergence threshold's α* and, with
    /// --reference trim, the reference of e(t).
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) x_trim: String,
    /// Horizon T [s]: a trajectory that ends before T without diverging is "bounded".
    #[arg(long, default_value_t = SimConfig::default().duration, allow_hyphen_values = true)]
    pub(crate) duration: f64,
    /// What e(t) is measured from: the plant's trim (MODEL.md) or the run's own end state
    /// (settled at some equilibrium; a drift at a constant rate is not).
    #[arg(long, value_enum, default_value_t = ReferenceArg::Trim)]
    pub(crate) reference: ReferenceArg,
    /// The run stopped at a model-domain error in the hold interval from this time (the plant
    /// FMU's fmi2Discard): diverged there unless a threshold was crossed before.
    #[arg(long, allow_hyphen_values = true)]
    pub(crate) discard_at: Option<f64>,
    /// The plant's message for --discard-at.
    #[arg(long, requires = "discard_at")]
    pub(crate) discard_reason: Option<String>,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum TableFormat {
    Csv,
    F64,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum ReferenceArg {
    Trim,
    Settle,
}

pub(crate) fn cmd_verdict(c: &Common, a: &VerdictArgs) -> CliResult {
    let xt = parse_list("x-trim", &a.x_trim)?;
    Trajectory::check_x_trim(&xt)?; // before reading: its length is the table's width
    let n = xt.len();
    let (source, bytes) = if a.csv.as_os_str() == "-" {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut std::io::stdin(), &mut bytes).map_err(|e| format!("--csv -: {e}"))?;
        ("stdin".to_string(), bytes)
    } else {
        let bytes = std::fs::read(&a.csv).map_err(|e| format!("--csv {}: {e}", a.csv.display()))?;
        (a.csv.display().to_string(), bytes)
    };
    // Each row: the time, then the n states in STATE_NAMES order.
    let rows: Vec<Vec<f64>> = match a.format {
        TableFormat::F64 => {
            let width = 8 * (n + 1);
            if bytes.is_empty() || bytes.len() % width != 0 {
                return Err(format!(
                    "--csv {source}: {} bytes is not a whole number of rows of {} f64 (time and {n} states)",
                    bytes.len(),
                    n + 1
                ));
            }
            let values: Vec<f64> =
                bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes"))).collect();
            values.chunks_exact(n + 1).map(<[f64]>::to_vec).collect()
        }
        TableFormat::Csv => {
            let text = String::from_utf8(bytes).map_err(|_| format!("--csv {source}: not UTF-8 text"))?;
            let header: Vec<&str> = text.lines().next().unwrap_or("").split(',').map(str::trim).collect();
            if header.first() != Some(&"time") {
                return Err(format!("--csv {source}: the first line must be a header starting with 'time'"));
            }
            let cols: Vec<usize> = STATE_NAMES[..n]
                .iter()
                .map(|name| {
                    header
                        .iter()
                        .position(|h| h == name)
                        .ok_or_else(|| format!("--csv {source}: no column '{name}' in the header"))
                })
                .collect::<Result<_, _>>()?;
            // Only the time and the state columns are read; a non-finite state is a divergence there.
            let used: Vec<usize> = std::iter::once(0).chain(cols.iter().copied()).collect();
            let table = read_table_text("--csv", &source, &text, "time", &header, Some(&used), |j, v| {
                (j == 0 && !v.is_finite()).then_some("expected a finite time in s")
            })?;
            table.iter().map(|r| used.iter().map(|&c| r[c]).collect()).collect()
        }
    };
    let reference = match a.reference {
        ReferenceArg::Trim => Reference::Trim,
        ReferenceArg::Settle => Reference::Settle,
    };
    let refs: Vec<&[f64]> = rows.iter().map(Vec::as_slice).collect();
    let located = |e: ScenarioError| match e {
        ScenarioError::TrajectoryTime { row, value } => {
            format!("--csv {source} row {}: time = {value} is not allowed: expected a finite time in s", row + 1)
        }
        ScenarioError::EmptyTrajectory => format!("--csv {source}: no rows"),
        e => e.to_string(),
    };
    let traj = Trajectory::new(&refs, &xt).map_err(located)?;
    let (rule, j) = traj.judge(a.duration, reference, a.discard_at.map(|t| (t, a.discard_reason.clone())))?;
    if c.json {
        println!("{}", waverider::sim::scenario::judgement_description(&traj, &rule, &j));
    } else {
        println!("verdict: {}", j.verdict.as_str());
        if let (Some(t), Some(why)) = (j.diverged_at, &j.reason) {
            println!("diverged at t = {t:.3} s: {why}");
        }
        println!("e(t_end) from the trim = {:.5}, peak |alpha - alpha*| = {:.5} rad", j.e_final, j.peak_alpha_error);
    }
    Ok(())
}

pub(crate) fn run(c: &Common, a: &VerdictArgs) -> CliResult {
    refuse_run_flags(c, "verdict")?;
    cmd_verdict(c, a)
}
