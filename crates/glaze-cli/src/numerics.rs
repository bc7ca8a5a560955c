//! `glaze check --numerics MATERIAL`: the material's hard cases in f32
//! and f64 (glaze-reference's `numerics`), each finding rendered at the
//! file, line and column of the expression or node that produced it.

use std::process::ExitCode;

use glaze_compile::Project;
use glaze_diag::{Diagnostic, Label};
use glaze_graph::Origin;
use glaze_reference::numerics::{self, Finding, Problem};

fn diagnostic(f: &Finding) -> Diagnostic {
    let (d, what) = match &f.problem {
        Problem::NonFinite { value } => (
            Diagnostic::error(),
            format!("the f32 result is not finite: {value}"),
        ),
        Problem::ReferenceNonFinite { value } => (
            Diagnostic::error(),
            format!("the formula is undefined here: the f64 result is {value}"),
        ),
        Problem::Far { f32, f64 } => (
            Diagnostic::warning(),
            format!(
                "the f32 result {f32:?} is far from the f64 result {f64:?} (beyond {} of its largest channel)",
                numerics::FAR
            ),
        ),
    };
    let mut d = d.with_message(what);
    let mut notes = vec![format!("case: {}", f.case)];
    if !f.features.is_empty() {
        notes.push(format!("features: {}", f.features));
    }
    if let Some(site) = &f.site {
        let label = match &f.problem {
            Problem::Far { .. } => format!(
                "the first value f32 computes more than {} (relative) from f64",
                numerics::FAR
            ),
            _ => format!(
                "the first NaN or infinity that reached the result (in `{}`)",
                site.function
            ),
        };
        match &site.loc {
            Some(loc) => {
                d = d.with_labels(vec![
                    Label::primary(loc.file, loc.range.clone()).with_message(label),
                ])
            }
            None => notes.push(match &site.origin {
                Origin::Skeleton => {
                    format!("{label}: in glaze's generated entry point, `{}`", site.text)
                }
                Origin::Template(t) => format!("{label}: in template `{t}`, `{}`", site.text),
                Origin::Node(n) => format!("{label}: in node `{n}`, `{}`", site.text),
            }),
        }
    }
    if f.count > 1 {
        notes.push(format!("{} cases showed it", f.count));
    }
    d.with_notes(notes)
}

pub fn run(project: &Project, material: &str, hold: &[(String, String)]) -> Result<(), ExitCode> {
    let report = numerics::check(project, material, hold).map_err(|e| {
        eprintln!("error: {e}");
        ExitCode::FAILURE
    })?;
    let diagnostics: Vec<Diagnostic> = report.findings.iter().map(diagnostic).collect();
    if !diagnostics.is_empty() {
        eprint!("{}", project.sources.render(&diagnostics));
    }
    for (why, n) in &report.not_evaluated {
        eprintln!("note: {n} variant(s) not evaluated: {why}");
    }
    let errors = report
        .findings
        .iter()
        .filter(|f| !matches!(f.problem, Problem::Far { .. }))
        .count();
    out!(
        "numerics of `{material}`: {} feature combination(s) × {} light configuration(s), {} case(s) in f32 and f64 ({} unreachable by a scene): {} error(s), {} warning(s); worst f32 difference elsewhere {:.1e} of the result",
        report.combinations,
        report.configurations.len(),
        report.cases,
        report.unreachable,
        errors,
        report.findings.len() - errors,
        report.worst
    );
    if errors > 0 || report.cases == 0 {
        return Err(ExitCode::FAILURE);
    }
    Ok(())
}
