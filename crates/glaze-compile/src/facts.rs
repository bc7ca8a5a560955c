//! What naga's IR says of a validated shader that the manifest and a
//! runtime need (`Facts`): the parameter and light layouts. Kept in the
//! build cache by the shader's content, interned per build.

use serde::{Deserialize, Serialize};

use glaze_template::Library;
use glaze_template::names::{HOISTED_STRUCT, PARAMS_STRUCT};

use crate::manifest::LightLayout;

/// `(name, offset, size)` per member of `MaterialParams`, and its size.
pub(crate) type ParamLayout = (Vec<(String, u32, u32)>, u32);

/// What validation established about a variant shader.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq, Hash)]
pub struct Facts {
    /// `MaterialParams`' members and size.
    pub params: Option<ParamLayout>,
    pub light_layouts: Vec<LightLayout>,
    /// Per light kind with a dynamic binding, where its lights start in
    /// the storage struct.
    pub storage_offsets: Vec<(String, u32)>,
}

/// What validation established about a hoist shader: its `Hoisted` size.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct HoistFacts {
    pub size: u32,
}

/// What naga's IR says of a variant shader that the manifest needs.
pub(crate) fn facts_of(library: &Library, module: &naga::Module) -> Facts {
    let params = module.types.iter().find_map(|(_, t)| match &t.inner {
        naga::TypeInner::Struct { members, span } if t.name.as_deref() == Some(PARAMS_STRUCT) => {
            let layout = members
                .iter()
                .map(|mem| {
                    let size = module.types[mem.ty].inner.size(module.to_ctx());
                    (mem.name.clone().unwrap_or_default(), mem.offset, size)
                })
                .collect();
            Some((layout, *span))
        }
        _ => None,
    });
    Facts {
        params,
        light_layouts: light_layouts(library, module),
        storage_offsets: library
            .lights
            .iter()
            .map(|k| (k.name.clone(), storage_lights_offset(module, &k.name)))
            .filter(|(_, o)| *o > 0)
            .collect(),
    }
}

/// The size of a hoist shader's `Hoisted` struct (0 if it has none).
pub(crate) fn hoisted_size(module: &naga::Module) -> u32 {
    module
        .types
        .iter()
        .find_map(|(_, t)| match &t.inner {
            naga::TypeInner::Struct { span, .. } if t.name.as_deref() == Some(HOISTED_STRUCT) => {
                Some(*span)
            }
            _ => None,
        })
        .unwrap_or(0)
}

/// Reads each light array's element layout off naga's IR.
fn light_layouts(library: &Library, module: &naga::Module) -> Vec<LightLayout> {
    let mut out = Vec::new();
    for kind in &library.lights {
        for (_, t) in module.types.iter() {
            let naga::TypeInner::Array { base, stride, .. } = t.inner else {
                continue;
            };
            let b = &module.types[base];
            if b.name.as_deref() != Some(kind.struct_name.as_str()) {
                continue;
            }
            let naga::TypeInner::Struct { members, .. } = &b.inner else {
                continue;
            };
            let fields = members
                .iter()
                .map(|m| {
                    let comps = module.types[m.ty].inner.size(module.to_ctx()) / 4;
                    (m.name.clone().unwrap_or_default(), m.offset, comps)
                })
                .collect();
            out.push(LightLayout {
                kind: kind.name.clone(),
                struct_name: kind.struct_name.clone(),
                stride,
                fields,
            });
            break;
        }
    }
    out
}

/// Where the lights start in a dynamic binding's storage struct.
fn storage_lights_offset(module: &naga::Module, kind: &str) -> u32 {
    let name = glaze_graph::LightBinding::storage_struct(kind);
    module
        .types
        .iter()
        .find_map(|(_, t)| match &t.inner {
            naga::TypeInner::Struct { members, .. } if t.name.as_deref() == Some(&name) => {
                members.get(1).map(|m| m.offset)
            }
            _ => None,
        })
        .unwrap_or(0)
}
