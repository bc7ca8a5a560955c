//! naga validation of generated variants. A variant that fails is a bug
//! in glaze (templates are checked on their own, graphs are type-checked),
//! so the error says which material, variant and node made the code.

use glaze_diag::{Diagnostic, ToDiagnostic};
use glaze_graph::{Origin, VariantCode};
use naga::valid::{Capabilities, ModuleInfo, ValidationFlags, Validator};

use glaze_diag::Loc;

/// The generated WGSL of a variant does not parse or validate.
#[derive(Debug, thiserror::Error)]
#[error(
    "generated WGSL of variant `{variant}` fails naga validation (a bug in glaze, please report it)"
)]
pub struct ValidationError {
    pub variant: String,
    /// The material node or template declaration whose code failed.
    pub origin: Origin,
    /// Where that node or declaration was written.
    pub origin_loc: Option<Loc>,
    /// naga's own report, quoting the generated WGSL.
    pub report: String,
}

impl ToDiagnostic for ValidationError {
    fn to_diagnostic(&self) -> Diagnostic {
        let what = match &self.origin {
            Origin::Node(n) => format!("generated from node `{n}`"),
            Origin::Template(t) => format!("template declaration `{t}`"),
            Origin::Skeleton => "glaze's own bindings or entry points".into(),
        };
        let mut d = Diagnostic::error()
            .with_message(self.to_string())
            .with_notes(vec![
                format!("the failing code is {what}"),
                self.report.clone(),
            ]);
        if let Some(loc) = &self.origin_loc {
            d = d.with_labels(vec![loc.primary(what)]);
        }
        d
    }
}

/// Parses and validates generated WGSL with every validation flag.
pub fn validate(
    code: &VariantCode,
    variant: &str,
    locate: impl Fn(&Origin) -> Option<Loc>,
) -> Result<(naga::Module, ModuleInfo), ValidationError> {
    validate_source(&code.wgsl, |o| code.origin_at(o).clone(), variant, locate)
}

/// As `validate`, making the module from the variant's shape where
/// `shapes` can (`crate::shape`): parsed once for every light count,
/// validated whole. A shape that cannot be used, or a module that fails,
/// goes through the variant's own text, which locates the error.
pub fn validate_shaped(
    shapes: &crate::Shapes,
    code: &VariantCode,
    variant: &str,
    locate: impl Fn(&Origin) -> Option<Loc>,
) -> Result<(naga::Module, ModuleInfo), ValidationError> {
    if let Some(module) = shapes.module(code)
        && let Ok(info) = validator().validate(&module)
    {
        return Ok((module, info));
    }
    shapes.note_parsed();
    validate(code, variant, locate)
}

/// naga's validator with every flag and WebGPU's capabilities only: a
/// variant is standard WGSL, which browsers' WebGPU compiles too (naga's
/// `@early_depth_test` was once used by the list form, and Tint refused
/// it; the gallery's WebGPU check would say so again).
fn validator() -> Validator {
    Validator::new(ValidationFlags::all(), Capabilities::default())
}

/// As `validate`, for any generated source (the hoist compute shader).
pub fn validate_source(
    wgsl: &str,
    origin_at: impl Fn(usize) -> Origin,
    variant: &str,
    locate: impl Fn(&Origin) -> Option<Loc>,
) -> Result<(naga::Module, ModuleInfo), ValidationError> {
    let fail = |offset: Option<usize>, report: String| {
        let origin = offset.map(&origin_at).unwrap_or(Origin::Skeleton);
        ValidationError {
            variant: variant.to_string(),
            origin_loc: locate(&origin),
            origin,
            report,
        }
    };
    let path = format!("<{variant}>.wgsl");
    let module = naga::front::wgsl::parse_str(wgsl).map_err(|e| {
        let offset = e
            .labels()
            .next()
            .and_then(|(s, _)| s.to_range())
            .map(|r| r.start);
        fail(offset, e.emit_to_string_with_path(wgsl, &path))
    })?;
    let info = validator().validate(&module).map_err(|e| {
        let offset = e
            .spans()
            .next()
            .and_then(|(s, _)| s.to_range())
            .map(|r| r.start);
        fail(offset, e.emit_to_string_with_path(wgsl, &path))
    })?;
    Ok((module, info))
}
