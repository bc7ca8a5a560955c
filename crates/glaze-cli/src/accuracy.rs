//! `glaze accuracy`: the suite of glaze-accuracy, with a progress bar on
//! a terminal, written as JSON, Markdown and plots.

use std::io::IsTerminal;
use std::path::Path;
use std::process::ExitCode;

use glaze_accuracy::{Options, Progress, Quiet};
use glaze_compile::Project;

struct Bar(indicatif::ProgressBar);

impl Progress for Bar {
    fn start(&mut self, family: &str, steps: usize) {
        self.0.set_length(steps as u64);
        self.0.set_position(0);
        self.0.set_prefix(family.to_string());
    }

    fn step(&mut self, what: &str) {
        self.0.set_message(what.to_string());
        self.0.inc(1);
    }
}

/// Today as `YYYY-MM-DD` (UTC), from the system clock.
fn today() -> String {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    // Civil from days (Howard Hinnant's algorithm).
    let z = (secs / 86_400) as i64 + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}")
}

/// A path from directory `from` to `to`, for a link in Markdown.
fn relative(from: &Path, to: &Path) -> String {
    let (Ok(from), Ok(to)) = (from.canonicalize(), to.canonicalize()) else {
        return to.display().to_string();
    };
    let common = from
        .components()
        .zip(to.components())
        .take_while(|(a, b)| a == b)
        .count();
    let ups = from.components().count() - common;
    let mut parts: Vec<String> = vec!["..".to_string(); ups];
    parts.extend(
        to.components()
            .skip(common)
            .map(|c| c.as_os_str().to_string_lossy().into_owned()),
    );
    if parts.is_empty() {
        ".".into()
    } else {
        parts.join("/")
    }
}

pub fn run(
    project: Project,
    out: &Path,
    markdown: Option<&Path>,
    opts: Options<'_>,
    command: &str,
) -> Result<(), ExitCode> {
    let fail = |m: String| {
        eprintln!("error: {m}");
        ExitCode::FAILURE
    };
    let report = if std::io::stderr().is_terminal() {
        let bar = indicatif::ProgressBar::new(0);
        bar.set_style(
            indicatif::ProgressStyle::with_template("{prefix:>12} [{bar:30}] {pos}/{len} {msg}")
                .map_err(|e| fail(e.to_string()))?,
        );
        let mut p = Bar(bar);
        let r = glaze_accuracy::run(project, opts, &today(), &mut p);
        p.0.finish_and_clear();
        r
    } else {
        glaze_accuracy::run(project, opts, &today(), &mut Quiet)
    }
    .map_err(fail)?;
    std::fs::create_dir_all(out)
        .map_err(|e| fail(format!("cannot create `{}`: {e}", out.display())))?;
    let plots = glaze_accuracy::write_plots(&report, out).map_err(fail)?;
    let md_path = markdown.map_or_else(|| out.join("accuracy.md"), Path::to_path_buf);
    let md_dir = md_path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut md = report.to_markdown(command, &relative(md_dir, &out.join("plots")));
    if !glaze_accuracy::plots_have_text() {
        md.push_str("(No system font was found: the plots carry no text.)\n");
    }
    for (path, bytes) in [
        (out.join("accuracy.json"), report.to_json().into_bytes()),
        (md_path, md.into_bytes()),
    ] {
        glaze_compile::write_atomic(&path, &bytes)
            .map_err(|e| fail(format!("cannot write `{}`: {e}", path.display())))?;
    }
    println!(
        "{} choices in {} families on {} ({}); {} plots; {}",
        report.entries.len(),
        report.families().len(),
        report.adapter,
        report.backend,
        plots.len(),
        out.display()
    );
    Ok(())
}
