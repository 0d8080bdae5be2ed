//! Traces as CSV (every number written so that it reads back to the same f64) and the
//! comparison of two runs of the same loop on different platforms.

/// CSV text of `header` and `rows`.
pub fn to_csv(header: &[String], rows: &[Vec<f64>]) -> String {
    let mut out = header.join(",");
    out.push('\n');
    for r in rows {
        let cells: Vec<String> = r.iter().map(|x| format!("{x:?}")).collect();
        out.push_str(&cells.join(","));
        out.push('\n');
    }
    out
}

/// (header, rows) of a CSV file written by [`to_csv`].
pub fn from_csv(text: &str) -> Result<(Vec<String>, Vec<Vec<f64>>), String> {
    let mut lines = text.lines();
    let header: Vec<String> = lines
        .next()
        .ok_or("empty trace")?
        .split(',')
        .map(str::to_owned)
        .collect();
    let rows = lines
        .enumerate()
        .map(|(i, l)| {
            let row = l
                .split(',')
                .map(|c| {
                    c.parse::<f64>()
                        .map_err(|e| format!("row {}: {c}: {e}", i + 1))
                })
                .collect::<Result<Vec<f64>, String>>()?;
            if row.len() == header.len() {
                Ok(row)
            } else {
                Err(format!(
                    "row {} has {} cells, not {}",
                    i + 1,
                    row.len(),
                    header.len()
                ))
            }
        })
        .collect::<Result<_, _>>()?;
    Ok((header, rows))
}

/// How far one column of a run is from the same column of the reference run.
#[derive(Clone, Debug, PartialEq)]
pub struct ColumnDifference {
    pub name: String,
    /// Points whose values differ in any bit.
    pub differing: usize,
    /// max |a - b| over the points.
    pub max_abs: f64,
    /// max |a - b| / max |reference| (0 if both are all zero).
    pub relative: f64,
}

/// Compares `run` with `reference` column by column over the rows of `reference` whose t
/// appears in `run` (a resumed run starts later): both must have the same columns and the
/// same points.
pub fn compare(
    reference: &(Vec<String>, Vec<Vec<f64>>),
    run: &(Vec<String>, Vec<Vec<f64>>),
) -> Result<Vec<ColumnDifference>, String> {
    if reference.0 != run.0 {
        return Err(format!("columns differ: {:?} vs {:?}", reference.0, run.0));
    }
    let first = run.1.first().ok_or("the run has no rows")?[0];
    let start = reference
        .1
        .iter()
        .position(|r| r[0] == first)
        .ok_or_else(|| format!("the reference has no point t = {first}"))?;
    let reference_rows = &reference.1[start..];
    if reference_rows.len() != run.1.len() {
        return Err(format!(
            "{} points from t = {first} against the reference's {}",
            run.1.len(),
            reference_rows.len()
        ));
    }
    let mut out = Vec::new();
    for (j, name) in reference.0.iter().enumerate() {
        let (mut differing, mut max_abs, mut scale) = (0, 0.0f64, 0.0f64);
        for (r, s) in reference_rows.iter().zip(&run.1) {
            if r[j].to_bits() != s[j].to_bits() {
                differing += 1;
            }
            max_abs = max_abs.max((r[j] - s[j]).abs());
            scale = scale.max(r[j].abs());
        }
        if j == 0 && differing > 0 {
            return Err("the points t differ".into());
        }
        let relative = if scale > 0.0 {
            max_abs / scale
        } else {
            max_abs
        };
        out.push(ColumnDifference {
            name: name.clone(),
            differing,
            max_abs,
            relative,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(rows: Vec<Vec<f64>>) -> (Vec<String>, Vec<Vec<f64>>) {
        (vec!["t".into(), "x".into()], rows)
    }

    #[test]
    fn csv_reads_back_every_bit() {
        let rows = vec![
            vec![0.0, 0.1 + 0.2],
            vec![1e-3, -1.234_567_890_123_456_7e-300],
        ];
        let text = to_csv(&["t".into(), "x".into()], &rows);
        assert_eq!(from_csv(&text).unwrap(), trace(rows));
    }

    #[test]
    fn compare_counts_differing_points_and_scales_by_the_reference() {
        let reference = trace(vec![vec![0.0, 2.0], vec![1.0, -4.0], vec![2.0, 1.0]]);
        let run = trace(vec![vec![1.0, -4.0 + 8e-12], vec![2.0, 1.0]]);
        let d = compare(&reference, &run).unwrap();
        assert_eq!(d[0].differing, 0);
        assert_eq!(d[1].differing, 1);
        assert!((d[1].max_abs - 8e-12).abs() < 1e-15);
        assert!((d[1].relative - 2e-12).abs() < 1e-15, "{}", d[1].relative);
        let late = trace(vec![vec![3.0, 0.0]]);
        assert!(compare(&reference, &late).is_err());
    }
}
