//! Progress bars on stderr.

use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};

use super::Progress;

/// A progress bar per pass on stderr (indicatif hides them when stderr is not a terminal).
#[derive(Default)]
pub struct ProgressBars {
    bar: Mutex<Option<ProgressBar>>,
}

impl Progress for ProgressBars {
    fn begin(&self, pass: &str, total: u64) {
        let style = ProgressStyle::with_template(
            "{prefix:>10} {wide_bar} {pos}/{len} px [{elapsed_precise}, eta {eta}]",
        )
        .expect("valid template");
        let bar = ProgressBar::new(total).with_style(style);
        bar.set_prefix(pass.to_owned());
        *self.bar.lock().expect("progress lock") = Some(bar);
    }

    fn advance(&self, n: u64) {
        if let Some(bar) = self.bar.lock().expect("progress lock").as_ref() {
            bar.inc(n);
        }
    }

    fn end(&self) {
        if let Some(bar) = self.bar.lock().expect("progress lock").take() {
            bar.finish_and_clear();
        }
    }
}
