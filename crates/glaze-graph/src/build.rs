//! Building a material's node graph: every port bound to a source, every
//! type checked against naga's parse of the templates, cycles rejected.
//! This is independent of feature values, so a mistake behind a feature
//! that is off is still reported.

use std::collections::BTreeMap;

use glaze_diag::{Loc, suggestion};
use glaze_material::{Material, NodeOp};
use glaze_template::{Library, TypeRef};
use petgraph::graph::{DiGraph, NodeIndex};

use crate::GraphError;
use crate::bind::{Resolver, check_interface};
use crate::model::{Arg, Builtin, GraphNode, MaterialGraph, Op, Vertex};

/// The material's `alpha`: an f32 node that is not per-light, or an f32
/// parameter.
fn alpha_source(
    material: &Material,
    nodes: &BTreeMap<String, GraphNode>,
    a: &glaze_material::Named,
    errors: &mut Vec<GraphError>,
) -> Option<Arg> {
    let wrong = |found: String, errors: &mut Vec<GraphError>, related| {
        errors.push(GraphError::Invalid {
            message: format!("the alpha `{}` is {found}, not f32", a.name),
            loc: a.loc.clone(),
            label: "alpha chosen here".into(),
            help: Some("alpha is one f32 in [0, 1]: a parameter or a node of type f32".into()),
            related,
        });
        None
    };
    if let Some(n) = nodes.get(&a.name) {
        if n.ty != TypeRef::F32 {
            return wrong(
                n.ty.to_string(),
                errors,
                Some((n.loc.clone(), "node declared here".into())),
            );
        }
        if n.per_light {
            errors.push(GraphError::Invalid {
                message: format!("the alpha `{}` is per-light", a.name),
                loc: a.loc.clone(),
                label: "alpha chosen here".into(),
                help: Some(
                    "alpha is one value per shaded point, read outside any light sum".into(),
                ),
                related: Some((n.loc.clone(), "this node reads a per-light value".into())),
            });
            return None;
        }
        return Some(Arg::Node(a.name.clone()));
    }
    if let Some(p) = material.params.get(&a.name) {
        if p.ty != glaze_material::ParamType::F32 {
            return wrong(
                p.ty.wgsl().to_string(),
                errors,
                Some((p.loc.clone(), "parameter declared here".into())),
            );
        }
        return Some(Arg::Param(a.name.clone()));
    }
    errors.push(GraphError::Common(glaze_diag::Mistake::Unknown {
        what: "alpha (node or parameter)",
        name: a.name.clone(),
        loc: a.loc.clone(),
        help: suggestion(
            &a.name,
            nodes
                .keys()
                .chain(material.params.keys())
                .map(String::as_str),
        ),
    }));
    None
}

impl<'a> MaterialGraph<'a> {
    /// The material's checked graph: features the generator reads, light
    /// kinds, each node's function and type, every port bound, cycles
    /// rejected, per-light nodes inferred, output and alpha checked.
    pub fn build(library: &'a Library, material: &'a Material) -> Result<Self, Vec<GraphError>> {
        let mut errors = Vec::new();
        check_names(material, &mut errors);
        check_texture_features(material, &mut errors);
        check_stage_features(material, &mut errors);
        let light_kinds = light_kinds(material, library, &mut errors);
        check_vertex_stage(material, library, &mut errors);
        let funcs = node_functions(material, library, &mut errors);
        let types = node_types(material, library, &funcs, &mut errors);
        let mut graph = DiGraph::new();
        let mut index: BTreeMap<String, NodeIndex> = BTreeMap::new();
        for b in Builtin::ALL {
            index.insert(b.name().into(), graph.add_node(Vertex::Builtin(b)));
        }
        for p in material.params.keys().chain(material.textures.keys()) {
            index.insert(p.clone(), graph.add_node(Vertex::Param(p.clone())));
        }
        for n in material.nodes.keys() {
            index.insert(n.clone(), graph.add_node(Vertex::Node(n.clone())));
        }
        let mut nodes = bind_nodes(material, library, &funcs, &types, &index, &mut errors);
        if !errors.is_empty() {
            return Err(errors);
        }
        link(material, &mut graph, &index, &mut nodes)?;
        check_per_light(material, &nodes, &mut errors);
        check_sums(material, &nodes, &mut errors);
        let output = material.output.name.clone();
        if let Some(o) = nodes.get(&output)
            && !matches!(o.ty, TypeRef::VecF(3) | TypeRef::VecF(4))
        {
            errors.push(GraphError::Invalid {
                message: format!("the output `{output}` is {}, not a colour", o.ty),
                loc: material.output.loc.clone(),
                label: "output chosen here".into(),
                help: Some(
                    "the output is vec3<f32> (linear RGB) or vec4<f32> (RGB and alpha)".into(),
                ),
                related: Some((o.loc.clone(), "node declared here".into())),
            });
        }
        let alpha = material
            .alpha
            .as_ref()
            .and_then(|a| alpha_source(material, &nodes, a, &mut errors));
        if !errors.is_empty() {
            return Err(errors);
        }
        let rates = crate::rate::infer(&nodes, library);
        Ok(Self {
            material,
            library,
            graph,
            nodes,
            output,
            alpha,
            light_kinds,
            rates,
        })
    }
}

/// Stage features are read by the generator: their values must be ones
/// it knows.
fn check_stage_features(material: &Material, errors: &mut Vec<GraphError>) {
    if let Some((_, f)) = material.feature("stage") {
        for v in &f.values {
            if crate::Stage::parse(v).is_none() {
                errors.push(GraphError::Invalid {
                    message: format!(
                        "feature `stage` has value `{v}`, which is not a shading stage"
                    ),
                    loc: f.loc.clone(),
                    label: "declared here".into(),
                    help: Some(format!("`stage` takes {}", crate::Stage::NAMES.join(", "))),
                    related: None,
                });
            }
        }
    }
    if let Some((_, f)) = material.feature("renormalize")
        && !f.is_bool
    {
        errors.push(GraphError::Invalid {
            message: "feature `renormalize` must be a boolean".into(),
            loc: f.loc.clone(),
            label: "declared here".into(),
            help: None,
            related: None,
        });
    }
}

/// Each node's function: its template function, or for an interface slot
/// the chosen implementation or the default (`None` for sums, and where
/// the function is unknown — reported).
fn node_functions(
    material: &Material,
    library: &Library,
    errors: &mut Vec<GraphError>,
) -> BTreeMap<String, Option<String>> {
    let mut funcs = BTreeMap::new();
    for node in material.nodes.values() {
        let f = match &node.op {
            NodeOp::Call { func } => match library.function(&func.name) {
                Some(_) => Some(func.name.clone()),
                None => {
                    errors.push(GraphError::Common(glaze_diag::Mistake::Unknown {
                        what: "template function",
                        name: func.name.clone(),
                        loc: func.loc.clone(),
                        help: suggestion(&func.name, library.function_names()),
                    }));
                    None
                }
            },
            NodeOp::Interface {
                interface,
                implementation,
            } => check_interface(library, interface, implementation.as_ref(), errors),
            NodeOp::SumLights { .. } => None,
        };
        funcs.insert(node.name.clone(), f);
    }
    funcs
}

/// Each node's type: its function's result (a value a node can carry);
/// a sum's is its term's (a sum of a sum is allowed).
fn node_types(
    material: &Material,
    library: &Library,
    funcs: &BTreeMap<String, Option<String>>,
    errors: &mut Vec<GraphError>,
) -> BTreeMap<String, TypeRef> {
    let mut types: BTreeMap<String, TypeRef> = BTreeMap::new();
    for (name, f) in funcs {
        if let Some(f) = f
            && let Some((_, sig)) = library.function(f)
        {
            match &sig.result {
                Some(r) if r.is_value() => {
                    types.insert(name.clone(), r.clone());
                }
                _ => errors.push(GraphError::Invalid {
                    message: format!("`{f}` does not return a value a node can carry"),
                    loc: material.nodes[name].loc.clone(),
                    label: "this node".into(),
                    help: Some("node functions return f32 or vecN<f32> (or i32, u32, bool)".into()),
                    related: None,
                }),
            }
        }
    }
    for node in material.nodes.values() {
        if let NodeOp::SumLights { term } = &node.op {
            match types.get(&term.name) {
                Some(t) if t.float_components().is_some() => {
                    types.insert(node.name.clone(), t.clone());
                }
                Some(t) => errors.push(GraphError::Invalid {
                    message: format!("`sum_lights` cannot add values of type {t}"),
                    loc: term.loc.clone(),
                    label: "summed here".into(),
                    help: Some("sum a node of type f32 or vecN<f32>".into()),
                    related: None,
                }),
                None if material.nodes.contains_key(&term.name) => {}
                None => errors.push(GraphError::Common(glaze_diag::Mistake::Unknown {
                    what: "node",
                    name: term.name.clone(),
                    loc: term.loc.clone(),
                    help: suggestion(&term.name, material.nodes.keys().map(String::as_str)),
                })),
            }
        }
    }
    types
}

/// Every typed node with its ports bound (explicit `in` first, else by
/// name) and its `else` resolved.
fn bind_nodes(
    material: &Material,
    library: &Library,
    funcs: &BTreeMap<String, Option<String>>,
    types: &BTreeMap<String, TypeRef>,
    index: &BTreeMap<String, NodeIndex>,
    errors: &mut Vec<GraphError>,
) -> BTreeMap<String, GraphNode> {
    let resolver = Resolver { material, types };
    let mut nodes = BTreeMap::new();
    for node in material.nodes.values() {
        let Some(ty) = types.get(&node.name).cloned() else {
            continue;
        };
        let (op, args) = match (&node.op, funcs.get(&node.name).cloned().flatten()) {
            (NodeOp::SumLights { term }, _) => (
                Op::SumLights {
                    term: term.name.clone(),
                },
                Vec::new(),
            ),
            (_, Some(func)) => {
                let args = resolver.bind(node, &func, library, errors);
                (Op::Call { func }, args)
            }
            _ => continue,
        };
        let otherwise = node.otherwise.as_ref().and_then(|o| {
            let desc = format!("the `else` of `{}`", node.name);
            resolver.source(o, &ty, "else", &desc, None, errors)
        });
        nodes.insert(
            node.name.clone(),
            GraphNode {
                name: node.name.clone(),
                loc: node.loc.clone(),
                op,
                args,
                ty,
                per_light: false,
                when: node.when.clone(),
                otherwise,
                index: index[&node.name],
            },
        );
    }
    nodes
}

/// The graph's edges (source to consumer), a cycle rejected, and each
/// node's per-light flag inferred in topological order: a node is
/// per-light if any port — or its `else`, which its readers read when it
/// is off — reads `l`, `c_light` or a per-light node. A sum is not.
fn link(
    material: &Material,
    graph: &mut DiGraph<Vertex, ()>,
    index: &BTreeMap<String, NodeIndex>,
    nodes: &mut BTreeMap<String, GraphNode>,
) -> Result<(), Vec<GraphError>> {
    for n in nodes.values() {
        let mut deps: Vec<&str> = n
            .args
            .iter()
            .filter_map(|(_, a)| match a {
                Arg::Builtin(b) => Some(b.name()),
                Arg::Param(p) | Arg::Node(p) | Arg::Texture(p) | Arg::Sampler(p) => {
                    Some(p.as_str())
                }
                Arg::Literal(_) => None,
            })
            .collect();
        if let Op::SumLights { term } = &n.op {
            deps.push(term);
        }
        if let Some(Arg::Node(o) | Arg::Param(o)) = &n.otherwise {
            deps.push(o);
        }
        for d in deps {
            graph.add_edge(index[d], n.index, ());
        }
    }
    let order = petgraph::algo::toposort(&*graph, None).map_err(|cycle| {
        let name = match &graph[cycle.node_id()] {
            Vertex::Node(n) => n.clone(),
            _ => String::new(),
        };
        let loc = material.nodes.get(&name).map(|n| n.loc.clone());
        vec![GraphError::Cycle {
            node: name,
            loc: loc.unwrap_or(Loc::new(material.file, 0..0)),
        }]
    })?;
    for ix in order {
        let Vertex::Node(name) = &graph[ix] else {
            continue;
        };
        let per = {
            let n = &nodes[name];
            let reads = |a: &Arg| match a {
                Arg::Builtin(b) => b.per_light(),
                Arg::Node(m) => nodes[m].per_light,
                _ => false,
            };
            matches!(n.op, Op::Call { .. })
                && (n.args.iter().any(|(_, a)| reads(a)) || n.otherwise.as_ref().is_some_and(reads))
        };
        nodes.get_mut(name).expect("node exists").per_light = per;
    }
    Ok(())
}

/// A texture's `feature` is a boolean axis of the material.
fn check_texture_features(material: &Material, errors: &mut Vec<GraphError>) {
    for t in material.textures.values() {
        let Some(f) = &t.feature else { continue };
        match material.feature(&f.name) {
            Some((_, axis)) if axis.is_bool => {}
            Some((_, axis)) => errors.push(GraphError::Invalid {
                message: format!(
                    "texture `{}` turns on feature `{}`, which is not a boolean",
                    t.name, f.name
                ),
                loc: f.loc.clone(),
                label: "named here".into(),
                help: Some("a texture's presence is on or off: name a boolean feature".into()),
                related: Some((axis.loc.clone(), "declared here".into())),
            }),
            None => errors.push(GraphError::Common(glaze_diag::Mistake::Unknown {
                what: "feature",
                name: f.name.clone(),
                loc: f.loc.clone(),
                help: suggestion(&f.name, material.features.iter().map(|x| x.name.as_str())),
            })),
        }
    }
}

fn check_names(material: &Material, errors: &mut Vec<GraphError>) {
    if let Some(t) = material.textures.values().nth(crate::MAX_TEXTURES) {
        errors.push(GraphError::Invalid {
            message: format!(
                "texture `{}` is the material's {}th; a material binds at most {}",
                t.name,
                crate::MAX_TEXTURES + 1,
                crate::MAX_TEXTURES
            ),
            loc: t.loc.clone(),
            label: "declared here".into(),
            help: Some(
                "WebGPU guarantees 16 sampled textures and 16 samplers per shader stage; pack data textures' channels together (glTF packs metallic and roughness in one)".into(),
            ),
            related: None,
        });
    }
    for (what, name, loc) in material
        .params
        .values()
        .map(|p| ("parameter", &p.name, &p.loc))
        .chain(
            material
                .textures
                .values()
                .map(|t| ("texture", &t.name, &t.loc)),
        )
        .chain(material.nodes.values().map(|n| ("node", &n.name, &n.loc)))
    {
        if Builtin::parse(name).is_some() {
            errors.push(GraphError::Invalid {
                message: format!("{what} `{name}` has the name of a builtin"),
                loc: loc.clone(),
                label: "declared here".into(),
                help: Some(
                    "`n`, `v`, `p`, `l`, `c_light`, `uv`, `tangent` and `bitangent` are builtins; choose another name".into(),
                ),
                related: None,
            });
        } else if let Some(why) = glaze_template::names::member_name_problem(name) {
            // Parameters are members of `MaterialParams`, nodes of
            // `Hoisted` and locals `node_<name>`: they are WGSL names.
            errors.push(GraphError::Invalid {
                message: format!("{what} name `{name}` cannot be used"),
                loc: loc.clone(),
                label: "declared here".into(),
                help: Some(format!("{why}; the name appears in the generated WGSL")),
                related: None,
            });
        }
    }
    let declared = material
        .params
        .values()
        .map(|p| (&p.name, &p.loc))
        .chain(material.textures.values().map(|t| (&t.name, &t.loc)));
    for (name, at) in declared {
        if let Some(n) = material.nodes.get(name) {
            errors.push(GraphError::Invalid {
                message: format!("`{name}` is both a parameter and a node"),
                loc: n.loc.clone(),
                label: "node declared here".into(),
                help: Some("parameters and nodes share one namespace; rename one".into()),
                related: Some((at.clone(), "parameter declared here".into())),
            });
        }
    }
}

fn light_kinds(material: &Material, library: &Library, errors: &mut Vec<GraphError>) -> Vec<usize> {
    match &material.lights.kinds {
        None => (0..library.lights.len()).collect(),
        Some(kinds) => {
            let mut out = Vec::new();
            for k in kinds {
                match library.light(&k.name) {
                    Some((i, _)) => out.push(i),
                    None => errors.push(GraphError::Common(glaze_diag::Mistake::Unknown {
                        what: "light kind",
                        name: k.name.clone(),
                        loc: k.loc.clone(),
                        help: suggestion(&k.name, library.lights.iter().map(|l| l.name.as_str())),
                    })),
                }
            }
            out.sort_unstable();
            out.dedup();
            out
        }
    }
}

/// With `stage = vertex` the whole shade runs in the vertex stage, which
/// has no derivatives or `discard`: a node needing them must be switched
/// off there.
fn check_vertex_stage(material: &Material, library: &Library, errors: &mut Vec<GraphError>) {
    let Some((_, stage)) = material.feature("stage") else {
        return;
    };
    let Some(vertex) = stage.values.iter().position(|v| v == "vertex") else {
        return;
    };
    for node in material.nodes.values() {
        let func = match &node.op {
            NodeOp::Call { func } => Some(func.name.as_str()),
            NodeOp::Interface {
                implementation: Some(i),
                ..
            } => Some(i.name.as_str()),
            NodeOp::Interface { interface, .. } => Some(interface.name.as_str()),
            NodeOp::SumLights { .. } => None,
        };
        let Some(what) = func
            .and_then(|f| library.item(f))
            .and_then(|i| i.fragment_only)
        else {
            continue;
        };
        if node
            .when
            .as_ref()
            .is_some_and(|c| c.axis == "stage" && !c.holds(vertex))
        {
            continue;
        }
        errors.push(GraphError::Invalid {
            message: format!(
                "node `{}` uses {what}, which the vertex stage (`stage = vertex`) does not have",
                node.name
            ),
            loc: node.loc.clone(),
            label: "this node".into(),
            help: Some("switch it off for vertex lighting: `when = \"stage != vertex\"`".into()),
            related: None,
        });
    }
}

/// A light sum adds its term once per light: a term that does not depend
/// on the light would just be multiplied by the light count.
fn check_sums(
    material: &Material,
    nodes: &BTreeMap<String, GraphNode>,
    errors: &mut Vec<GraphError>,
) {
    for n in nodes.values() {
        let Op::SumLights { term } = &n.op else {
            continue;
        };
        if let Some(t) = nodes.get(term)
            && !t.per_light
        {
            let loc = match &material.nodes[&n.name].op {
                glaze_material::NodeOp::SumLights { term } => term.loc.clone(),
                _ => n.loc.clone(),
            };
            errors.push(GraphError::Invalid {
                message: format!(
                    "`{}` sums `{term}`, which does not depend on the light",
                    n.name
                ),
                loc,
                label: "summed here".into(),
                help: Some(format!(
                    "a light sum adds its term once per light; a term that reads neither `l` nor `c_light` (directly or through another node) would be the light count times `{term}`"
                )),
                related: Some((t.loc.clone(), "declared here".into())),
            });
        }
    }
}

/// Per-light values exist only inside a light sum.
fn check_per_light(
    material: &Material,
    nodes: &BTreeMap<String, GraphNode>,
    errors: &mut Vec<GraphError>,
) {
    for n in nodes.values() {
        if n.per_light {
            continue;
        }
        for (port, a) in &n.args {
            let offending = match a {
                Arg::Builtin(b) if b.per_light() => Some(b.name().to_string()),
                Arg::Node(m) if nodes[m].per_light => Some(m.clone()),
                _ => None,
            };
            if let Some(o) = offending {
                errors.push(GraphError::Invalid {
                    message: format!(
                        "`{o}` is per-light, but `{}` reads it outside a light sum",
                        n.name
                    ),
                    loc: n.loc.clone(),
                    label: format!("port `{port}` reads `{o}`"),
                    help: Some(
                        "sum per-light values with a `sum_lights` node and read the sum".into(),
                    ),
                    related: None,
                });
            }
        }
        // A sum switched off is replaced by its `else`, outside any sum.
        let else_per_light = match &n.otherwise {
            Some(Arg::Builtin(b)) if b.per_light() => Some(b.name().to_string()),
            Some(Arg::Node(m)) if nodes[m].per_light => Some(m.clone()),
            _ => None,
        };
        if let Some(o) = else_per_light {
            errors.push(GraphError::Invalid {
                message: format!(
                    "`{o}` is per-light, but it is the `else` of `{}`, which is read outside a light sum",
                    n.name
                ),
                loc: n.loc.clone(),
                label: format!("`else` reads `{o}`"),
                help: Some(
                    "switched off, a node is replaced by its `else`: give it a value that is not per-light".into(),
                ),
                related: None,
            });
        }
    }
    if let Some(o) = nodes.get(&material.output.name)
        && o.per_light
    {
        errors.push(GraphError::Invalid {
            message: format!("the output `{}` is per-light", o.name),
            loc: material.output.loc.clone(),
            label: "output chosen here".into(),
            help: Some(
                "sum it over lights with a `sum_lights` node and make the sum the output".into(),
            ),
            related: Some((o.loc.clone(), "this node reads a per-light value".into())),
        });
    }
}
