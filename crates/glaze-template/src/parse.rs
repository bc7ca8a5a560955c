//! One template file: naga's parse of it, and the declarations it offers.

use std::collections::BTreeSet;

use glaze_diag::{FileId, Loc};

use crate::{TemplateError, TypeRef};

/// What a top-level declaration is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ItemKind {
    Function,
    Struct,
    Const,
}

/// A port of a template function: one argument, as naga parsed it.
#[derive(Clone, Debug)]
pub struct Port {
    pub name: String,
    pub ty: TypeRef,
    /// Whether the function's body reads it: an unread port does not
    /// make the node vary at its source's rate (e.g. `gooch_unlit` takes
    /// n and v for the interface but reads only `cool`).
    pub used: bool,
    /// Where the argument's name stands in the template.
    pub loc: Loc,
}

/// A function's signature, straight from naga's IR.
#[derive(Clone, Debug)]
pub struct Signature {
    pub params: Vec<Port>,
    pub result: Option<TypeRef>,
}

impl Signature {
    /// `fn(a: T, b: U) -> R` for messages.
    pub fn describe(&self, name: &str) -> String {
        let params: Vec<String> = self
            .params
            .iter()
            .map(|p| format!("{}: {}", p.name, p.ty))
            .collect();
        match &self.result {
            Some(r) => format!("fn {name}({}) -> {r}", params.join(", ")),
            None => format!("fn {name}({})", params.join(", ")),
        }
    }
}

/// A top-level declaration of a template, with its source text so that a
/// variant can include exactly the declarations it uses.
#[derive(Clone, Debug)]
pub struct Item {
    pub name: String,
    pub kind: ItemKind,
    /// The whole declaration.
    pub loc: Loc,
    /// The declaration's WGSL, verbatim.
    pub text: String,
    /// Names of other declarations it refers to (sorted, so output order
    /// never depends on hashing).
    pub deps: BTreeSet<String>,
    /// For functions: the ports and result.
    pub signature: Option<Signature>,
    /// For structs: the members, in order.
    pub fields: Vec<(String, TypeRef)>,
    /// For functions: naga's module of the file and the function in it,
    /// for evaluating constant nodes on the CPU (`eval`).
    pub ir: Option<(std::sync::Arc<naga::Module>, naga::Handle<naga::Function>)>,
    /// For functions: what it (or a function it calls) uses that exists
    /// only in the fragment stage, if anything — derivatives, `discard`.
    pub fragment_only: Option<&'static str>,
}

/// Parses one template file. Any WGSL error is reported at the template's
/// own file, line and column.
pub fn parse_template(file: FileId, text: &str) -> Result<Vec<Item>, TemplateError> {
    let module = parse(file, text)?;
    forbid(file, text, &module)?;
    validate(file, &module)?;
    let mut items = declarations(file, text, &module);
    items.extend(functions(file, text, &module)?);
    // Names glaze generates, and WGSL built-ins that generated code calls.
    for item in &items {
        if let Some(why) = crate::names::template_name_problem(&item.name) {
            return Err(TemplateError::Reserved {
                name: item.name.clone(),
                loc: name_loc(file, text, &item.loc, &item.name),
                why,
            });
        }
    }
    // Types and constants are referred to by name; scan identifiers for them.
    let type_and_const: BTreeSet<String> = items
        .iter()
        .filter(|i| i.kind != ItemKind::Function)
        .map(|i| i.name.clone())
        .collect();
    for item in &mut items {
        for ident in identifiers(&item.text) {
            if ident != item.name && type_and_const.contains(ident) {
                item.deps.insert(ident.to_string());
            }
        }
    }
    Ok(items)
}

/// naga's parse of the file, its nesting bounded first (naga lowers
/// expressions recursively).
fn parse(file: FileId, text: &str) -> Result<naga::Module, TemplateError> {
    if let Err(e) = crate::depth::check_depth(text, crate::depth::MAX_EXPRESSION_DEPTH) {
        return Err(TemplateError::TooDeep {
            loc: Loc::new(file, e.at),
            what: e.what,
            depth: e.depth,
            limit: e.limit,
        });
    }
    naga::front::wgsl::parse_str(text).map_err(|e| {
        let labels: Vec<(Loc, String)> = e
            .labels()
            .filter_map(|(span, msg)| {
                span.to_range()
                    .map(|r| (Loc::new(file, r), msg.to_string()))
            })
            .collect();
        TemplateError::Parse {
            loc: labels
                .first()
                .map(|(l, _)| l.clone())
                .unwrap_or(Loc::new(file, 0..0)),
            message: e.message().to_string(),
            labels,
            notes: e.notes().map(str::to_string).collect(),
        }
    })
}

/// What glaze generates itself and a template may not declare: bindings
/// and global variables, entry points, pipeline overrides, type aliases.
fn forbid(file: FileId, text: &str, module: &naga::Module) -> Result<(), TemplateError> {
    if let Some((h, _)) = module.global_variables.iter().next() {
        return Err(TemplateError::Forbidden {
            what: "global variables or bindings",
            loc: span_loc(file, module.global_variables.get_span(h), text),
            help: "glaze generates every binding itself; take the value as a function argument and wire it in the material",
        });
    }
    if !module.entry_points.is_empty() {
        let at = text
            .find("@vertex")
            .or_else(|| text.find("@fragment"))
            .or_else(|| text.find("@compute"))
            .unwrap_or(0);
        return Err(TemplateError::Forbidden {
            what: "entry points",
            loc: Loc::new(file, at..at + 1),
            help: "glaze generates vs_main and fs_main; templates hold plain functions",
        });
    }
    if let Some(at) = find_keyword(text, "override") {
        return Err(TemplateError::Forbidden {
            what: "pipeline overrides",
            loc: Loc::new(file, at..at + "override".len()),
            help: "use a material parameter or a feature instead",
        });
    }
    if let Some(at) = find_keyword(text, "alias") {
        return Err(TemplateError::Forbidden {
            what: "type aliases",
            loc: Loc::new(file, at..at + "alias".len()),
            help: "spell the type out; aliases are not carried into variants",
        });
    }
    Ok(())
}

/// Parsing alone does not type-check bodies; validate the file on its
/// own so that a template's mistake is reported at the template.
fn validate(file: FileId, module: &naga::Module) -> Result<(), TemplateError> {
    if let Err(e) = naga::valid::Validator::new(
        naga::valid::ValidationFlags::all(),
        naga::valid::Capabilities::default(),
    )
    .validate(module)
    {
        let labels: Vec<(Loc, String)> = e
            .spans()
            .filter_map(|(span, msg)| {
                // naga names IR handles ("naga::ir::Expression [2]"); say "here".
                let msg = if msg.starts_with("naga::") {
                    "here".to_string()
                } else {
                    msg.clone()
                };
                span.to_range().map(|r| (Loc::new(file, r), msg))
            })
            .collect();
        let mut message = e.as_inner().to_string();
        let mut source = std::error::Error::source(e.as_inner());
        while let Some(inner) = source {
            message.push_str(": ");
            message.push_str(&inner.to_string());
            source = inner.source();
        }
        return Err(TemplateError::Parse {
            loc: labels
                .first()
                .map(|(l, _)| l.clone())
                .unwrap_or(Loc::new(file, 0..0)),
            message,
            labels,
            notes: Vec::new(),
        });
    }
    Ok(())
}

/// The file's structs (with their fields) and constants.
fn declarations(file: FileId, text: &str, module: &naga::Module) -> Vec<Item> {
    let mut items = Vec::new();
    for (h, t) in module.types.iter() {
        if let (Some(name), naga::TypeInner::Struct { members, .. }) = (&t.name, &t.inner) {
            let loc = span_loc(file, module.types.get_span(h), text);
            items.push(Item {
                name: name.clone(),
                kind: ItemKind::Struct,
                text: text[loc.range.clone()].to_string(),
                loc,
                deps: BTreeSet::new(),
                signature: None,
                fields: members
                    .iter()
                    .map(|m| {
                        (
                            m.name.clone().unwrap_or_default(),
                            TypeRef::from_naga(module, m.ty),
                        )
                    })
                    .collect(),
                ir: None,
                fragment_only: None,
            });
        }
    }
    for (h, c) in module.constants.iter() {
        if let Some(name) = &c.name {
            let loc = span_loc(file, module.constants.get_span(h), text);
            items.push(Item {
                name: name.clone(),
                kind: ItemKind::Const,
                text: text[loc.range.clone()].to_string(),
                loc,
                deps: BTreeSet::new(),
                signature: None,
                fields: Vec::new(),
                ir: None,
                fragment_only: None,
            });
        }
    }
    items
}

/// The file's functions: each one's text, its ports as naga parsed them
/// (and whether its body reads each), what it calls, and what it needs
/// of its stage (compute-only built-ins are refused).
fn functions(file: FileId, text: &str, module: &naga::Module) -> Result<Vec<Item>, TemplateError> {
    let shared = std::sync::Arc::new(module.clone());
    let mut items = Vec::new();
    let fn_names: Vec<_> = module
        .functions
        .iter()
        .map(|(h, f)| (h, f.name.clone().unwrap_or_default()))
        .collect();
    let needs = crate::stages::stage_needs(module);
    for (h, f) in module.functions.iter() {
        let loc = span_loc(file, module.functions.get_span(h), text);
        let need = needs
            .iter()
            .find(|(x, _)| *x == h)
            .map(|(_, n)| *n)
            .unwrap_or_default();
        if let Some(what) = need.compute_only {
            return Err(TemplateError::StageBuiltin {
                what,
                name: f.name.clone().unwrap_or_default(),
                loc: name_loc(file, text, &loc, f.name.as_deref().unwrap_or("")),
            });
        }
        let fn_text = &text[loc.range.clone()];
        // The body: everything after the first `{` (comments skipped by
        // `identifiers`).
        let body = fn_text.find('{').map_or("", |b| &fn_text[b..]);
        let params = f
            .arguments
            .iter()
            .map(|a| {
                let name = a.name.clone().unwrap_or_default();
                let at =
                    find_param(fn_text, &name).map_or(loc.range.start, |o| loc.range.start + o);
                Port {
                    ty: TypeRef::from_naga(module, a.ty),
                    loc: Loc::new(file, at..at + name.len()),
                    used: identifiers(body).any(|i| i == name),
                    name,
                }
            })
            .collect();
        let result = f.result.as_ref().map(|r| TypeRef::from_naga(module, r.ty));
        let mut deps = BTreeSet::new();
        collect_calls(&f.body, &mut |callee| {
            if let Some((_, n)) = fn_names.iter().find(|(fh, _)| *fh == callee) {
                deps.insert(n.clone());
            }
        });
        items.push(Item {
            name: f.name.clone().unwrap_or_default(),
            kind: ItemKind::Function,
            text: fn_text.to_string(),
            loc,
            deps,
            signature: Some(Signature { params, result }),
            fields: Vec::new(),
            ir: Some((shared.clone(), h)),
            fragment_only: need.fragment_only,
        });
    }
    Ok(items)
}

/// Where a declaration's name stands inside it (the whole declaration if
/// it cannot be found).
fn name_loc(file: FileId, text: &str, decl: &Loc, name: &str) -> Loc {
    let body = &text[decl.range.clone()];
    let base = body.as_ptr() as usize;
    identifiers(body)
        .find(|i| *i == name)
        .map(|i| {
            let at = decl.range.start + (i.as_ptr() as usize - base);
            Loc::new(file, at..at + name.len())
        })
        .unwrap_or_else(|| decl.clone())
}

fn span_loc(file: FileId, span: naga::Span, text: &str) -> Loc {
    Loc::new(file, span.to_range().unwrap_or(0..text.len().min(1)))
}

fn collect_calls(block: &naga::Block, f: &mut impl FnMut(naga::Handle<naga::Function>)) {
    use naga::Statement as S;
    for stmt in block.iter() {
        match stmt {
            S::Call { function, .. } => f(*function),
            S::Block(b) => collect_calls(b, f),
            S::If { accept, reject, .. } => {
                collect_calls(accept, f);
                collect_calls(reject, f);
            }
            S::Switch { cases, .. } => {
                for c in cases {
                    collect_calls(&c.body, f);
                }
            }
            S::Loop {
                body, continuing, ..
            } => {
                collect_calls(body, f);
                collect_calls(continuing, f);
            }
            _ => {}
        }
    }
}

/// Identifiers of WGSL text, comments skipped.
pub fn identifiers(text: &str) -> impl Iterator<Item = &str> {
    let bytes = text.as_bytes();
    let mut i = 0;
    std::iter::from_fn(move || {
        while i < bytes.len() {
            let c = bytes[i];
            if c == b'/' && bytes.get(i + 1) == Some(&b'/') {
                while i < bytes.len() && bytes[i] != b'\n' {
                    i += 1;
                }
            } else if c == b'/' && bytes.get(i + 1) == Some(&b'*') {
                i += 2;
                while i + 1 < bytes.len() && !(bytes[i] == b'*' && bytes[i + 1] == b'/') {
                    i += 1;
                }
                i += 2;
            } else if c.is_ascii_alphabetic() || c == b'_' {
                let start = i;
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                    i += 1;
                }
                return Some(&text[start..i]);
            } else if c.is_ascii_digit() {
                // Skip numeric literals whole, suffixes included (`1u`, `2e3f`).
                while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'.') {
                    i += 1;
                }
            } else {
                i += 1;
            }
        }
        None
    })
}

fn find_keyword(text: &str, kw: &str) -> Option<usize> {
    let base = text.as_ptr() as usize;
    identifiers(text)
        .find(|i| *i == kw)
        .map(|i| i.as_ptr() as usize - base)
}

/// Offset of parameter `name` inside a function's text.
fn find_param(fn_text: &str, name: &str) -> Option<usize> {
    let open = fn_text.find('(')?;
    let base = fn_text.as_ptr() as usize;
    identifiers(&fn_text[open..])
        .find(|i| *i == name)
        .map(|i| i.as_ptr() as usize - base)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn items_carry_text_signature_and_deps() {
        let src = "struct L { p: vec3<f32>, k: f32 }\nconst K: f32 = 2.0;\n\
                   fn h(x: f32) -> f32 { return x * K; }\n\
                   fn g(light: L, q: vec3<f32>) -> f32 { return h(light.k) + q.x; }\n";
        let items = parse_template(0, src).unwrap();
        let g = items.iter().find(|i| i.name == "g").unwrap();
        assert!(g.text.starts_with("fn g("));
        assert_eq!(
            g.deps.iter().map(String::as_str).collect::<Vec<_>>(),
            vec!["L", "h"]
        );
        let sig = g.signature.as_ref().unwrap();
        assert_eq!(sig.params[1].ty, TypeRef::VecF(3));
        assert_eq!(&src[sig.params[1].loc.range.clone()], "q");
        let h = items.iter().find(|i| i.name == "h").unwrap();
        assert!(h.deps.contains("K"));
    }

    #[test]
    fn comments_do_not_create_dependencies() {
        let src = "fn a() -> f32 { return 1.0; }\nfn b() -> f32 { /* a() */ // a\n return 2.0; }\n";
        let items = parse_template(0, src).unwrap();
        let b = items.iter().find(|i| i.name == "b").unwrap();
        assert!(b.deps.is_empty());
    }

    #[test]
    fn bindings_are_rejected() {
        let src = "@group(0) @binding(0) var<uniform> u: vec4<f32>;\n";
        assert!(matches!(
            parse_template(0, src),
            Err(TemplateError::Forbidden { .. })
        ));
    }
}
