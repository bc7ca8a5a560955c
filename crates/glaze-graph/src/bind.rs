//! Binding ports to sources: explicit `in` wiring first, then by name;
//! every binding type-checked against the template function's parameters.
//! Also the check that a slot's implementation fits its interface.

use std::collections::BTreeMap;

use glaze_diag::{Loc, suggestion};
use glaze_material::{Input, Material, Source};
use glaze_template::{Library, TypeRef};

use crate::GraphError;
use crate::model::{Arg, Builtin, literal_wgsl};

pub(crate) struct Resolver<'m> {
    pub material: &'m Material,
    pub types: &'m BTreeMap<String, TypeRef>,
}

impl Resolver<'_> {
    fn type_of(&self, name: &str) -> Option<(Arg, TypeRef, String)> {
        if let Some(b) = Builtin::parse(name) {
            return Some((Arg::Builtin(b), b.ty(), format!("builtin `{name}`")));
        }
        if self.material.textures.contains_key(name) {
            return Some((
                Arg::Texture(name.into()),
                TypeRef::Texture2d,
                format!("texture `{name}`"),
            ));
        }
        if let Some(p) = self.material.params.get(name) {
            let ty = match p.ty.components() {
                1 => TypeRef::F32,
                n => TypeRef::VecF(n as u8),
            };
            return Some((Arg::Param(name.into()), ty, format!("parameter `{name}`")));
        }
        let ty = self.types.get(name)?;
        Some((Arg::Node(name.into()), ty.clone(), format!("node `{name}`")))
    }

    /// The sampler of texture `name`, or of the texture `name` is
    /// `<texture>_sampler` of (the name a sampler port binds by).
    fn sampler_of(&self, name: &str) -> Option<Arg> {
        let t =
            self.material.textures.keys().find(|t| {
                t.as_str() == name || name.strip_suffix("_sampler") == Some(t.as_str())
            })?;
        Some(Arg::Sampler(t.clone()))
    }

    fn candidates(&self) -> Vec<&str> {
        let mut c: Vec<&str> = Builtin::ALL.iter().map(|b| b.name()).collect();
        c.extend(self.material.params.keys().map(String::as_str));
        c.extend(self.material.textures.keys().map(String::as_str));
        c.extend(self.material.nodes.keys().map(String::as_str));
        c
    }

    /// The argument for a port from an explicit source.
    pub fn source(
        &self,
        input: &Input,
        ty: &TypeRef,
        port: &str,
        func: &str,
        port_loc: Option<&Loc>,
        errors: &mut Vec<GraphError>,
    ) -> Option<Arg> {
        match &input.source {
            Source::Literal(values) => match literal_wgsl(values, ty) {
                Some(text) => Some(Arg::Literal(text)),
                None => {
                    errors.push(GraphError::Type {
                        port: port.into(),
                        func: func.into(),
                        expected: ty.to_string(),
                        found: if values.len() == 1 {
                            "a number".into()
                        } else {
                            format!("an array of {} numbers", values.len())
                        },
                        source_desc: "the literal".into(),
                        loc: input.loc.clone(),
                        port_loc: port_loc.cloned(),
                    });
                    None
                }
            },
            Source::Name(name) if *ty == TypeRef::Sampler => match self.sampler_of(name) {
                Some(arg) => Some(arg),
                None => {
                    errors.push(GraphError::Type {
                        port: port.into(),
                        func: func.into(),
                        expected: "sampler (a texture parameter's name)".into(),
                        found: self
                            .type_of(name)
                            .map(|(_, t, d)| format!("{t} ({d})"))
                            .unwrap_or_else(|| "no texture".into()),
                        source_desc: format!("`{name}`"),
                        loc: input.loc.clone(),
                        port_loc: port_loc.cloned(),
                    });
                    None
                }
            },
            Source::Name(name) => {
                let Some((arg, found, desc)) = self.type_of(name) else {
                    if self.material.nodes.contains_key(name) {
                        return None; // already reported at that node
                    }
                    errors.push(GraphError::Common(glaze_diag::Mistake::Unknown {
                        what: "source",
                        name: name.clone(),
                        loc: input.loc.clone(),
                        help: suggestion(name, self.candidates()),
                    }));
                    return None;
                };
                if &found != ty {
                    errors.push(GraphError::Type {
                        port: port.into(),
                        func: func.into(),
                        expected: ty.to_string(),
                        found: found.to_string(),
                        source_desc: desc,
                        loc: input.loc.clone(),
                        port_loc: port_loc.cloned(),
                    });
                    return None;
                }
                Some(arg)
            }
        }
    }

    /// Binds every parameter of `func` for `node`: explicitly from `in`,
    /// else by name.
    pub fn bind(
        &self,
        node: &glaze_material::Node,
        func: &str,
        library: &Library,
        errors: &mut Vec<GraphError>,
    ) -> Vec<(String, Arg)> {
        let Some((_, sig)) = library.function(func) else {
            return Vec::new();
        };
        for (k, input) in &node.inputs {
            if !sig.params.iter().any(|p| &p.name == k) {
                errors.push(GraphError::Common(glaze_diag::Mistake::Unknown {
                    what: "port",
                    name: k.clone(),
                    loc: input.loc.clone(),
                    help: format!(
                        "{} ({})",
                        suggestion(k, sig.params.iter().map(|p| p.name.as_str())),
                        sig.describe(func)
                    ),
                }));
            }
        }
        let mut args = Vec::new();
        for p in &sig.params {
            if !p.ty.is_value() && !p.ty.is_resource() {
                errors.push(GraphError::Invalid {
                    message: format!(
                        "port `{}` of `{func}` has type {}, which no node carries",
                        p.name, p.ty
                    ),
                    loc: node.loc.clone(),
                    label: "in this node".into(),
                    help: None,
                    related: Some((p.loc.clone(), "declared here".into())),
                });
                continue;
            }
            let arg = match node.inputs.get(&p.name) {
                Some(input) => self.source(input, &p.ty, &p.name, func, Some(&p.loc), errors),
                None if p.ty == TypeRef::Sampler => {
                    let arg = self.sampler_of(&p.name);
                    if arg.is_none() {
                        let textures: Vec<&str> =
                            self.material.textures.keys().map(String::as_str).collect();
                        errors.push(unwired(node, func, p, format!(
                            "name it `<texture>_sampler`, or wire it with `in = {{ {} = \"<texture>\" }}`; textures: {}",
                            p.name,
                            list_or_none(&textures)
                        )));
                    }
                    arg
                }
                None => match self.type_of(&p.name) {
                    Some((arg, found, _)) if found == p.ty => Some(arg),
                    Some((_, found, desc_)) => {
                        errors.push(GraphError::Type {
                            port: p.name.clone(),
                            func: func.into(),
                            expected: p.ty.to_string(),
                            found: found.to_string(),
                            source_desc: format!("{desc_}, bound by name,"),
                            loc: node.loc.clone(),
                            port_loc: Some(p.loc.clone()),
                        });
                        None
                    }
                    None if self.material.nodes.contains_key(&p.name) => None,
                    None => {
                        let fitting: Vec<&str> = self
                            .candidates()
                            .into_iter()
                            .filter(|c| *c != node.name)
                            .filter(|c| self.type_of(c).is_some_and(|(_, t, _)| t == p.ty))
                            .collect();
                        errors.push(unwired(node, func, p, format!(
                            "wire it with `in = {{ {} = \"...\" }}`, or declare a parameter or node named `{}`; sources of type {}: {}",
                            p.name,
                            p.name,
                            p.ty,
                            list_or_none(&fitting)
                        )));
                        None
                    }
                },
            };
            if let Some(a) = arg {
                args.push((p.name.clone(), a));
            }
        }
        args
    }
}

/// Port `p` of `func` in `node` bound to nothing, with `help`.
fn unwired(
    node: &glaze_material::Node,
    func: &str,
    p: &glaze_template::Port,
    help: String,
) -> GraphError {
    GraphError::Unwired {
        port: p.name.clone(),
        func: func.into(),
        ty: p.ty.to_string(),
        loc: node.loc.clone(),
        port_loc: p.loc.clone(),
        help,
    }
}

fn list_or_none(names: &[&str]) -> String {
    if names.is_empty() {
        "none".to_string()
    } else {
        names.join(", ")
    }
}

/// The implementation of an interface slot: checked against the prototype.
pub(crate) fn check_interface(
    library: &Library,
    interface: &glaze_material::Named,
    implementation: Option<&glaze_material::Named>,
    errors: &mut Vec<GraphError>,
) -> Option<String> {
    if !library.interfaces.contains_key(&interface.name) {
        errors.push(GraphError::Common(glaze_diag::Mistake::Unknown {
            what: "interface",
            name: interface.name.clone(),
            loc: interface.loc.clone(),
            help: suggestion(
                &interface.name,
                library.interfaces.keys().map(String::as_str),
            ),
        }));
        return None;
    }
    let (_, proto) = library.function(&interface.name)?;
    let Some(imp) = implementation else {
        return Some(interface.name.clone());
    };
    let Some((item, sig)) = library.function(&imp.name) else {
        errors.push(GraphError::Common(glaze_diag::Mistake::Unknown {
            what: "template function",
            name: imp.name.clone(),
            loc: imp.loc.clone(),
            help: suggestion(&imp.name, library.function_names()),
        }));
        return None;
    };
    let fits = sig.params.len() >= proto.params.len()
        && proto
            .params
            .iter()
            .zip(&sig.params)
            .all(|(a, b)| a.name == b.name && a.ty == b.ty)
        && sig.result == proto.result;
    if !fits {
        errors.push(GraphError::Signature {
            implementation: imp.name.clone(),
            interface: interface.name.clone(),
            expected: {
                let ps: Vec<String> = proto
                    .params
                    .iter()
                    .map(|p| format!("{}: {}", p.name, p.ty))
                    .collect();
                let r = proto
                    .result
                    .as_ref()
                    .map(|r| format!(" -> {r}"))
                    .unwrap_or_default();
                format!("fn {}({}, ...){r}", imp.name, ps.join(", "))
            },
            found: sig.describe(&imp.name),
            loc: imp.loc.clone(),
            defined: item.loc.clone(),
        });
        return None;
    }
    Some(imp.name.clone())
}
