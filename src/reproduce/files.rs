//! The files of a reproduction, written into one directory (each atomically) and listed in
//! the order they were written.

use super::ReproduceError;
use crate::output::{csv_text, write_atomic};
use crate::report::Figure;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// The output directory and the names written so far.
#[derive(Debug)]
pub struct Files {
    dir: PathBuf,
    names: Vec<String>,
}

impl Files {
    /// Files in `dir` (created with the first file if need be).
    pub fn new(dir: &Path) -> Self {
        Files {
            dir: dir.to_path_buf(),
            names: Vec::new(),
        }
    }

    /// The output directory.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Write `text` as `name`.
    pub fn text(&mut self, name: &str, text: &str) -> Result<(), ReproduceError> {
        let path = self.dir.join(name);
        write_atomic(&path, text.as_bytes()).map_err(|e| ReproduceError::Write {
            path,
            message: e.to_string(),
        })?;
        self.names.push(name.to_string());
        Ok(())
    }

    /// Write `rows` under `header` as the CSV file `name`.
    pub fn csv<R: Serialize>(
        &mut self,
        name: &str,
        header: &[&str],
        rows: impl IntoIterator<Item = R>,
    ) -> Result<(), ReproduceError> {
        self.text(name, &csv_text(header, rows))
    }

    /// Draw `figure` as `<stem>.svg` and `<stem>.png`.
    pub fn figure(&mut self, figure: &Figure) -> Result<(), ReproduceError> {
        let names = figure.write(&self.dir).map_err(ReproduceError::Figure)?;
        self.names.extend(names);
        Ok(())
    }

    /// The names written, in order.
    pub fn into_names(self) -> Vec<String> {
        self.names
    }
}
