//! Progress bars on stderr: the command line's implementation of [`crate::progress::Progress`],
//! drawn only when stderr is a terminal.

use crate::progress::Progress;

/// A progress bar on stderr when it is a terminal (hidden otherwise).
pub fn progress_bar(len: u64, what: &str) -> indicatif::ProgressBar {
    let pb = indicatif::ProgressBar::with_draw_target(
        Some(len),
        indicatif::ProgressDrawTarget::stderr(),
    );
    pb.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg} [{elapsed_precise}] {wide_bar} {percent}% (eta {eta})",
        )
        .expect("valid template"),
    );
    pb.set_message(what.to_string());
    pb
}

/// A [`Progress`] drawn as a bar on stderr (nothing when stderr is not a terminal).
pub struct Bar {
    bar: std::sync::OnceLock<indicatif::ProgressBar>,
    label: Option<String>,
}

impl Bar {
    /// A bar labelled by the library call (`start`'s label).
    pub fn new() -> Self {
        Bar {
            bar: std::sync::OnceLock::new(),
            label: None,
        }
    }
    /// A bar with a fixed label, whatever the call says.
    pub fn labelled(label: &str) -> Self {
        Bar {
            bar: std::sync::OnceLock::new(),
            label: Some(label.to_string()),
        }
    }
}

impl Default for Bar {
    fn default() -> Self {
        Bar::new()
    }
}

impl Progress for Bar {
    fn start(&self, total: u64, label: &str) {
        let pb = self
            .bar
            .get_or_init(|| progress_bar(total, self.label.as_deref().unwrap_or(label)));
        pb.set_length(total);
        pb.set_position(0);
    }
    fn advance(&self, units: u64) {
        if let Some(pb) = self.bar.get() {
            pb.inc(units);
        }
    }
    fn finish(&self) {
        if let Some(pb) = self.bar.get() {
            pb.finish_and_clear();
        }
    }
}
