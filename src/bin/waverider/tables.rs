//! `waverider/tables.rs`: the CSV tables the commands read (`simulate --inputs`,
//! `--command-file`, `verdict --csv`): rows of numbers under a header, each bad value an error
//! naming file, line, column and value.

/// Read a CSV of rows of `ncols` numbers under a header line starting with `header` (the first
/// column time, non-decreasing). Each bad value is an error naming file, line, column and value;
/// `check` gives what is allowed for a value it refuses (a noun phrase: "a finite number").
pub(crate) fn read_table(
    flag: &str,
    path: &std::path::Path,
    header: &str,
    names: &[&str],
    check: impl Fn(usize, f64) -> Option<&'static str>,
) -> Result<Vec<Vec<f64>>, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{flag} {}: {e}", path.display()))?;
    let finite = |j: usize, v: f64| if v.is_finite() { check(j, v) } else { Some("a finite number") };
    read_table_text(flag, &path.display().to_string(), &text, header, names, None, finite)
}

/// The rows of a CSV text: every column of `names`, or only those in `used` (the others are
/// NaN and not parsed), each value passed through `check` (None: allowed).
pub(crate) fn read_table_text(
    flag: &str,
    source: &str,
    text: &str,
    header: &str,
    names: &[&str],
    used: Option<&[usize]>,
    check: impl Fn(usize, f64) -> Option<&'static str>,
) -> Result<Vec<Vec<f64>>, String> {
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || (i == 0 && line.starts_with(header)) {
            continue;
        }
        let at = || format!("{flag} {source} line {}", i + 1);
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        if cells.len() != names.len() {
            return Err(format!(
                "{}: expected {} values ({}), got {}",
                at(),
                names.len(),
                names.join(","),
                cells.len()
            ));
        }
        let mut row = Vec::with_capacity(cells.len());
        for (j, cell) in cells.iter().enumerate() {
            if used.is_some_and(|u| !u.contains(&j)) {
                row.push(f64::NAN);
                continue;
            }
            let v: f64 = cell.parse().map_err(|_| format!("{}: {} = '{cell}' is not a number", at(), names[j]))?;
            if let Some(allowed) = check(j, v) {
                return Err(format!("{}: {} = {cell} is not allowed: expected {allowed}", at(), names[j]));
            }
            row.push(v);
        }
        if let Some(prev) = rows.last() {
            if row[0] < prev[0] {
                return Err(format!(
                    "{}: time {} is before the previous row's {}; times must not decrease",
                    at(),
                    row[0],
                    prev[0]
                ));
            }
        }
        rows.push(row);
    }
    if rows.is_empty() {
        return Err(format!("{flag} {source}: no rows"));
    }
    Ok(rows)
}
