//! How the commands talk: text or one JSON document on stdout, errors on stderr, progress bars
//! on stderr only when they help (not with `--quiet` or `--json`, not when stderr is no terminal).

use std::process::ExitCode;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde_json::Value;

/// The output mode of one run.
pub struct Output {
    quiet: bool,
    json: bool,
}

/// Exit code 1: an input failed.
pub const FAILED: u8 = 1;

impl Output {
    pub fn new(quiet: bool, json: bool) -> Output {
        Output { quiet, json }
    }

    /// A line of text for people (not with `--quiet` or `--json`).
    pub fn say(&self, text: impl AsRef<str>) {
        if !self.quiet && !self.json {
            println!("{}", text.as_ref());
        }
    }

    /// An error, always on stderr (also with `--json`, where the document carries it too).
    pub fn error(&self, text: impl AsRef<str>) {
        eprintln!("error: {}", text.as_ref());
    }

    /// A warning on stderr (not with `--quiet`).
    pub fn warn(&self, text: impl AsRef<str>) {
        if !self.quiet {
            eprintln!("warning: {}", text.as_ref());
        }
    }

    /// The JSON document (only with `--json`).
    pub fn document(&self, value: &Value) {
        if self.json {
            println!("{}", serde_json::to_string_pretty(value).unwrap_or_else(|_| "{}".into()));
        }
    }

    /// A progress bar of `len` steps, drawn only where it helps (see the module doc).
    pub fn progress(&self, len: u64, what: &str) -> ProgressBar {
        let target = if self.quiet || self.json { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() };
        let bar = ProgressBar::with_draw_target(Some(len), target);
        let template = format!("{{elapsed_precise}} {{bar:36}} {{pos}}/{{len}} {what} {{msg}} (ETA {{eta}})");
        if let Ok(style) = ProgressStyle::with_template(&template) {
            bar.set_style(style);
        }
        bar.enable_steady_tick(Duration::from_millis(250));
        bar
    }

    /// A spinner for one long step, drawn as [`Output::progress`] is.
    pub fn spinner(&self, what: &str) -> ProgressBar {
        let target = if self.quiet || self.json { ProgressDrawTarget::hidden() } else { ProgressDrawTarget::stderr() };
        let bar = ProgressBar::with_draw_target(None, target);
        if let Ok(style) = ProgressStyle::with_template("{elapsed_precise} {spinner} {msg}") {
            bar.set_style(style);
        }
        bar.set_message(what.to_string());
        bar.enable_steady_tick(Duration::from_millis(250));
        bar
    }
}

/// The exit code: 0 when `ok`, 1 otherwise.
pub fn exit(ok: bool) -> ExitCode {
    if ok { ExitCode::SUCCESS } else { ExitCode::from(FAILED) }
}
