//! Merging the task results into `sweep.csv` and `sweep.npy`, in task order. Values are
//! copied from the result files as written (shortest round-trip text), so the collected
//! files depend only on the tasks' results, never on the order or number of workers.
//!
//! The NPY file is a 2-D float64 array, one row per task and one column per CSV column; a
//! string axis (e.g. `integrator.method`) is stored as the index of its value in the axis.

use super::dir;
use super::plan::Manifest;
use super::SweepError;
use std::path::{Path, PathBuf};

/// The collected table.
pub struct Collected {
    /// Column names: `task`, the axis keys, `ok`, then the observables.
    pub columns: Vec<String>,
    /// CSV cells as text, one row per task.
    pub text: Vec<Vec<String>>,
    /// The same as numbers.
    pub numbers: Vec<Vec<f64>>,
}

/// Tasks of the manifest that have no valid result in `dir`.
pub fn missing(dir: &Path, m: &Manifest) -> Vec<usize> {
    let obs = observable_columns(m);
    m.tasks
        .iter()
        .filter(|t| dir::read_result(dir, t.task, &t.hash, &obs).is_none())
        .map(|t| t.task)
        .collect()
}

fn observable_columns(m: &Manifest) -> Vec<String> {
    m.columns[2 + m.axes.len()..].to_vec()
}

/// Read every result of the sweep in `dir`.
pub fn gather(dir: &Path) -> Result<Collected, SweepError> {
    let m = dir::read_manifest(dir)?;
    let obs = observable_columns(&m);
    let mut text = Vec::new();
    let mut numbers = Vec::new();
    let mut absent = Vec::new();
    // Distinct values of each axis, in order of first appearance (index of a string value).
    let mut levels: Vec<Vec<String>> = vec![Vec::new(); m.axes.len()];
    for t in &m.tasks {
        for (k, v) in t.values.iter().enumerate() {
            if !levels[k].contains(v) {
                levels[k].push(v.clone());
            }
        }
    }
    for t in &m.tasks {
        let Some(r) = dir::read_result(dir, t.task, &t.hash, &obs) else {
            absent.push(t.task);
            continue;
        };
        let mut row_t = vec![t.task.to_string()];
        let mut row_n = vec![t.task as f64];
        for (k, v) in t.values.iter().enumerate() {
            row_t.push(v.clone());
            row_n.push(match v.parse::<f64>() {
                Ok(x) => x,
                Err(_) => match v.as_str() {
                    "true" => 1.0,
                    "false" => 0.0,
                    _ => levels[k].iter().position(|l| l == v).unwrap() as f64,
                },
            });
        }
        row_t.push(if r.ok { "1" } else { "0" }.into());
        row_n.push(if r.ok { 1.0 } else { 0.0 });
        for v in &r.values {
            let x: f64 = v.parse().map_err(|_| SweepError::NotANumber {
                path: dir::task_path(dir, t.task),
                value: v.clone(),
            })?;
            row_t.push(v.clone());
            row_n.push(x);
        }
        text.push(row_t);
        numbers.push(row_n);
    }
    if !absent.is_empty() {
        return Err(SweepError::Incomplete {
            dir: dir.to_path_buf(),
            missing: absent,
            total: m.tasks.len(),
        });
    }
    Ok(Collected {
        columns: m.columns,
        text,
        numbers,
    })
}

/// `0-3, 7, 9-12`.
pub fn list(v: &[usize]) -> String {
    let mut parts = Vec::new();
    let mut i = 0;
    while i < v.len() {
        let mut j = i;
        while j + 1 < v.len() && v[j + 1] == v[j] + 1 {
            j += 1;
        }
        parts.push(if j > i {
            format!("{}-{}", v[i], v[j])
        } else {
            v[i].to_string()
        });
        i = j + 1;
    }
    parts.join(",")
}

/// Write `sweep.csv` and `sweep.npy` into `dir`; returns their paths.
pub fn collect(dir: &Path) -> Result<(Collected, Vec<PathBuf>), SweepError> {
    let c = gather(dir)?;
    let table = |e: &dyn std::fmt::Display| SweepError::Table(e.to_string());
    let written = |p: &Path, e: std::io::Error| SweepError::Write {
        path: p.to_path_buf(),
        message: e.to_string(),
    };
    let mut w = csv::WriterBuilder::new().from_writer(Vec::new());
    w.write_record(&c.columns).map_err(|e| table(&e))?;
    for r in &c.text {
        w.write_record(r).map_err(|e| table(&e))?;
    }
    let csv = w.into_inner().map_err(|e| table(&e))?;
    let csv_path = dir.join("sweep.csv");
    crate::output::write_atomic(&csv_path, &csv).map_err(|e| written(&csv_path, e))?;
    let npy = npy_bytes(&c.numbers, c.columns.len()).map_err(|e| table(&e))?;
    let npy_path = dir.join("sweep.npy");
    crate::output::write_atomic(&npy_path, &npy).map_err(|e| written(&npy_path, e))?;
    Ok((c, vec![csv_path, npy_path]))
}

fn npy_bytes(rows: &[Vec<f64>], cols: usize) -> std::io::Result<Vec<u8>> {
    use npyz::WriterBuilder;
    let mut buf = Vec::new();
    {
        let mut w = npyz::WriteOptions::<f64>::new()
            .default_dtype()
            .shape(&[rows.len() as u64, cols as u64])
            .writer(&mut buf)
            .begin_nd()?;
        for r in rows {
            w.extend(r.iter().copied())?;
        }
        w.finish()?;
    }
    Ok(buf)
}
