//! Building the library: template files' declarations collected into one
//! namespace, then library.toml checked against them — interfaces, shadow
//! methods, falloffs, encodings and light kinds (`lights.rs`) — and the
//! light configurations counted before they are made.

use std::collections::{BTreeMap, BTreeSet};

use glaze_diag::{FileId, Loc, suggestion};
use toml::Spanned;

use crate::library::{
    Encoding, Falloff, Interface, Library, MAX_ENCODING_PARAMS, ShadowFilter, ShadowMethod,
    config_count, configs,
};
use crate::raw::{ManifestToml, sloc};
use crate::{Item, TemplateError, TypeRef, parse_template};

/// Collects template files and the manifest, then checks them together.
#[derive(Clone, Default)]
pub struct LibraryBuilder {
    pub(crate) items: BTreeMap<String, Item>,
    pub(crate) errors: Vec<TemplateError>,
    manifest: Option<(FileId, String)>,
}

impl LibraryBuilder {
    /// Adds one WGSL file's declarations. Errors are kept for `finish`.
    pub fn add_wgsl(&mut self, file: FileId, text: &str) {
        match parse_template(file, text) {
            Ok(items) => {
                for item in items {
                    if let Some(prev) = self.items.get(&item.name) {
                        self.errors.push(TemplateError::Duplicate {
                            name: item.name.clone(),
                            loc: item.loc.clone(),
                            previous: prev.loc.clone(),
                        });
                    } else {
                        self.items.insert(item.name.clone(), item);
                    }
                }
            }
            Err(e) => self.errors.push(e),
        }
    }

    /// Sets `library.toml`.
    pub fn set_manifest(&mut self, file: FileId, text: &str) {
        self.manifest = Some((file, text.to_string()));
    }

    pub fn finish(mut self) -> Result<Library, Vec<TemplateError>> {
        let mut lib = Library::default();
        if let Some((file, text)) = self.manifest.take() {
            match toml::from_str::<ManifestToml>(&text) {
                Ok(m) => self.check_manifest(file, m, &mut lib),
                Err(e) => self.errors.push(TemplateError::Manifest {
                    loc: Loc::new(file, e.span().unwrap_or(0..0)),
                    message: format!("invalid library.toml: {}", e.message()),
                }),
            }
        }
        lib.items = std::mem::take(&mut self.items);
        // Count before materialising: options multiply, and a variant key
        // stores a slot in 16 bits.
        let mut total: u64 = 0;
        for kind in &lib.lights {
            total = total.saturating_add(config_count(kind, lib.shadows.len()));
            if total > glaze_key::MAX_SLOTS as u64 {
                self.errors.push(TemplateError::Manifest {
                    loc: kind.loc.clone(),
                    message: format!(
                        "the light kinds up to `{}` make {total} light configurations (kind × falloff × option values × evaluation); a variant key has {} slots",
                        kind.name,
                        glaze_key::MAX_SLOTS
                    ),
                });
                break;
            }
        }
        if self.errors.is_empty() {
            lib.configs = configs(&lib.lights, &lib.shadows);
            // Ids name configurations in scenes, logs and `--lights`.
            let mut ids = BTreeSet::new();
            for c in &lib.configs {
                if !ids.insert(c.id.as_str()) {
                    self.errors.push(TemplateError::Manifest {
                        loc: lib.lights[c.kind].loc.clone(),
                        message: format!(
                            "two light configurations of `{}` would both be called `{}`",
                            lib.lights[c.kind].name, c.id
                        ),
                    });
                    break;
                }
            }
        }
        if self.errors.is_empty() {
            Ok(lib)
        } else {
            Err(self.errors)
        }
    }

    pub(crate) fn unknown(
        &self,
        what: &'static str,
        file: FileId,
        s: &Spanned<String>,
    ) -> TemplateError {
        TemplateError::Unknown {
            what,
            name: s.get_ref().clone(),
            loc: sloc(file, s),
            help: suggestion(s.get_ref(), self.items.keys().map(String::as_str)),
        }
    }

    /// Looks a function up and checks its parameter types and result.
    pub(crate) fn expect_fn(
        &mut self,
        file: FileId,
        name: &Spanned<String>,
        role: &str,
        params: &[TypeRef],
        result: &TypeRef,
    ) -> bool {
        let Some(item) = self.items.get(name.get_ref()) else {
            let e = self.unknown("function", file, name);
            self.errors.push(e);
            return false;
        };
        let Some(sig) = &item.signature else {
            let e = self.unknown("function", file, name);
            self.errors.push(e);
            return false;
        };
        let ok = sig.params.len() >= params.len()
            && sig.params.iter().zip(params).all(|(p, t)| &p.ty == t)
            && sig.result.as_ref() == Some(result);
        if !ok {
            let expected: Vec<String> = params.iter().map(|t| format!("_: {t}")).collect();
            self.errors.push(TemplateError::Signature {
                name: name.get_ref().clone(),
                role: role.to_string(),
                loc: sloc(file, name),
                defined: item.loc.clone(),
                expected: format!("fn {}({}) -> {result}", name.get_ref(), expected.join(", ")),
                found: sig.describe(name.get_ref()),
            });
        }
        ok
    }

    fn check_manifest(&mut self, file: FileId, m: ManifestToml, lib: &mut Library) {
        for i in &m.interfaces {
            if self
                .items
                .get(i.get_ref())
                .and_then(|it| it.signature.as_ref())
                .is_none()
            {
                let e = self.unknown("interface prototype", file, i);
                self.errors.push(e);
                continue;
            }
            lib.interfaces.insert(
                i.get_ref().clone(),
                Interface {
                    name: i.get_ref().clone(),
                    loc: sloc(file, i),
                },
            );
        }
        for (name, filter) in &m.shadows {
            if let Some(why) = crate::names::library_name_problem(name.get_ref()) {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, name),
                    message: format!("shadow method name: {why}"),
                });
                continue;
            }
            let f = match filter.get_ref().as_str() {
                "nearest" => ShadowFilter::Nearest,
                "box" => ShadowFilter::Box,
                "pcss" => ShadowFilter::Pcss,
                other => {
                    self.errors.push(TemplateError::Manifest {
                        loc: sloc(file, filter),
                        message: format!(
                            "no shadow filter `{other}`; the filters are `nearest`, `box` and `pcss`"
                        ),
                    });
                    continue;
                }
            };
            lib.shadows.insert(
                name.get_ref().clone(),
                ShadowMethod {
                    name: name.get_ref().clone(),
                    filter: f,
                    loc: sloc(file, name),
                },
            );
        }
        for (name, function) in &m.falloffs {
            if let Some(why) = crate::names::library_name_problem(name.get_ref()) {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, name),
                    message: format!("falloff name: {why}"),
                });
                continue;
            }
            if self.expect_fn(file, function, "a falloff", &[TypeRef::F32], &TypeRef::F32) {
                lib.falloffs.insert(
                    name.get_ref().clone(),
                    Falloff {
                        name: name.get_ref().clone(),
                        function: function.get_ref().clone(),
                        loc: sloc(file, name),
                    },
                );
            }
        }
        // A variant key names the workflow in 16 bits: linear, and one per
        // encoding.
        if m.encodings.len() >= glaze_key::MAX_WORKFLOWS
            && let Some((name, _)) = m.encodings.iter().nth(glaze_key::MAX_WORKFLOWS - 1)
        {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, name),
                message: format!(
                    "library.toml declares {} encodings; a variant key holds at most {}",
                    m.encodings.len(),
                    glaze_key::MAX_WORKFLOWS - 1
                ),
            });
        }
        for (name, e) in &m.encodings {
            self.check_encoding(file, name, e, lib);
        }
        for l in &m.light {
            self.check_light(file, l, &m.falloffs, lib);
        }
    }

    fn check_encoding(
        &mut self,
        file: FileId,
        name: &Spanned<String>,
        e: &Spanned<toml::Value>,
        lib: &mut Library,
    ) {
        if let Some(why) = crate::names::library_name_problem(name.get_ref()) {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, name),
                message: format!("encoding name: {why}"),
            });
            return;
        }
        let at = Loc::new(file, e.span());
        let bad = |message: String| TemplateError::Manifest {
            loc: at.clone(),
            message,
        };
        let (function, srgb_target) = match e.get_ref() {
            toml::Value::String(f) => (f.clone(), false),
            toml::Value::Table(t) => {
                if let Some(k) = t.keys().find(|k| *k != "function" && *k != "target") {
                    return self.errors.push(bad(format!(
                        "unknown field `{k}` of encoding `{}`; expected `function` or `target`",
                        name.get_ref()
                    )));
                }
                let Some(toml::Value::String(f)) = t.get("function") else {
                    return self.errors.push(bad(format!(
                        "encoding `{}` needs `function = \"...\"`",
                        name.get_ref()
                    )));
                };
                match t.get("target") {
                    None => (f.clone(), false),
                    Some(toml::Value::String(s)) if s == "srgb" => (f.clone(), true),
                    Some(other) => {
                        return self.errors.push(bad(format!(
                            "encoding target {other:?}: the only target an encoding can name is \"srgb\""
                        )));
                    }
                }
            }
            other => {
                return self.errors.push(bad(format!(
                    "encoding `{}` is a function name or a table, not {}",
                    name.get_ref(),
                    other.type_str()
                )));
            }
        };
        let function = Spanned::new(e.span(), function);
        let function = &function;
        let Some(sig) = self
            .items
            .get(function.get_ref())
            .and_then(|i| i.signature.clone())
        else {
            let err = self.unknown("function", file, function);
            self.errors.push(err);
            return;
        };
        let v3 = TypeRef::VecF(3);
        let ok = sig.params.first().is_some_and(|p| p.ty == v3)
            && sig.params.iter().skip(1).all(|p| p.ty == TypeRef::F32)
            && sig.result.as_ref() == Some(&v3);
        if !ok || sig.params.len() > 1 + MAX_ENCODING_PARAMS {
            let item = &self.items[function.get_ref()];
            self.errors.push(TemplateError::Signature {
                name: function.get_ref().clone(),
                role: "an encoding".into(),
                loc: sloc(file, function),
                defined: item.loc.clone(),
                expected: format!(
                    "fn {}(c: vec3<f32>, <up to {MAX_ENCODING_PARAMS} f32 output fields>) -> vec3<f32>",
                    function.get_ref()
                ),
                found: sig.describe(function.get_ref()),
            });
            return;
        }
        lib.encodings.insert(
            name.get_ref().clone(),
            Encoding {
                name: name.get_ref().clone(),
                function: function.get_ref().clone(),
                params: sig.params.iter().skip(1).map(|p| p.name.clone()).collect(),
                srgb_target,
                loc: sloc(file, name),
            },
        );
    }
}
