//! Loading an offline build's variants into the cache.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glaze_compile::{Count, Manifest, VariantRecord};

use glaze_graph::FragmentOutput;

use super::{Materials, VariantSource};
use crate::RuntimeError;

/// A file a manifest names, inside the build directory (the check
/// `glaze merge` makes of a part's files too).
fn inside(dir: &Path, relative: &str) -> Result<PathBuf, String> {
    glaze_compile::paths::inside(dir, relative).map_err(|e| format!("the manifest names {e}"))
}

/// Feature value indices and `(slot, count)` lights.
type Resolved = (Vec<usize>, Vec<(usize, Count)>);

impl Materials {
    /// Loads every variant of an offline build (`manifest.json` and its
    /// WGSL files) into the cache, so that a run compiles nothing.
    /// Variants of materials this project does not have, or whose
    /// feature values or light configurations it does not know, are left
    /// out; a manifest that is not glaze's is an error.
    pub fn prewarm(&mut self, dir: &Path) -> Result<usize, RuntimeError> {
        let bad = |message: String| RuntimeError::Prewarm {
            dir: dir.to_path_buf(),
            message,
        };
        let text = glaze_compile::read_source(&dir.join("manifest.json"))
            .map_err(|e| bad(format!("manifest.json: {e}")))?;
        let manifest: Manifest = serde_json::from_str(&text)
            .map_err(|e| bad(format!("manifest.json is not a glaze manifest: {e}")))?;
        let mut loaded = 0;
        for v in &manifest.variants {
            // Every record is checked, also those this run skips: a
            // manifest that names a file outside its build is refused whole.
            glaze_compile::paths::check_variant_record(v)
                .map_err(|e| bad(format!("manifest.json: variant of `{}`: {e}", v.material)))?;
            let Some((features, lights)) = self.resolve(v) else {
                continue;
            };
            let Some(index) = self.keys.index(&v.material) else {
                continue;
            };
            let Ok(light_key) = glaze_compile::LightKey::new(lights.iter().copied()) else {
                continue;
            };
            let Some(output) = FragmentOutput::parse(&v.output) else {
                continue;
            };
            let key = self
                .keys
                .key(index, &features, light_key)
                .with_workflow(glaze_compile::Workflow::from_index(v.key.workflow))
                .with_output(v.key.output & !glaze_compile::VariantKey::ANY_FEATURES);
            if self.cache.peek(&key).is_some() {
                continue;
            }
            let wgsl = glaze_compile::read_source(&inside(dir, &v.wgsl).map_err(bad)?)
                .map_err(|e| bad(format!("`{}`: {e}", v.wgsl)))?;
            let hoist_wgsl = match &v.hoist {
                Some(h) => Some((
                    glaze_compile::read_source(&inside(dir, &h.wgsl).map_err(bad)?)
                        .map_err(|e| bad(format!("`{}`: {e}", h.wgsl)))?,
                    h.size,
                )),
                None => None,
            };
            let m = manifest.materials.iter().find(|x| x.name == v.material);
            let mut params: Vec<(String, u32, u32)> = m
                .map(|m| {
                    m.params
                        .iter()
                        .map(|p| (p.name.clone(), p.offset, p.size))
                        .collect()
                })
                .unwrap_or_default();
            let mut params_size = m.map_or(0, |m| m.params_size);
            // An ubershader's parameters end in its feature values.
            if key.any_features() {
                let (Some(size), Some(offset)) = (v.params_size, v.features_offset) else {
                    return Err(bad(format!(
                        "manifest.json: the ubershader of `{}` does not say where its feature values are",
                        v.material
                    )));
                };
                params.push((
                    glaze_graph::FEATURES_MEMBER.to_string(),
                    offset,
                    size.saturating_sub(offset),
                ));
                params_size = size;
            }
            let used: Vec<_> = manifest
                .light_layouts
                .iter()
                .filter(|l| v.light_bindings.iter().any(|b| b.kind == l.kind))
                .cloned()
                .collect();
            let start = Instant::now();
            let source = VariantSource {
                material: &v.material,
                describe: self.describe(&v.material, &features, &lights, output),
                wgsl: &wgsl,
                // A build keeps text only: naga parses it (once, on GL).
                ir: None,
                hoist: hoist_wgsl.as_ref().map(|(w, s)| (w.as_str(), *s)),
                params,
                params_size,
                light_layouts: used,
                bindings: &v.light_bindings,
                light_sums: v.light_sums,
                output,
                shadows: v.shadows,
                textures: &v.textures,
                attributes: &v.attributes,
            };
            let variant = self.make_variant(source, start)?;
            self.cache_insert(key, variant);
            self.cache.stats_mut().prewarmed += 1;
            loaded += 1;
        }
        Ok(loaded)
    }

    /// A manifest variant's feature value indices and `(slot, count)`
    /// lights in this project, if it knows them all.
    fn resolve(&self, v: &VariantRecord) -> Option<Resolved> {
        let m = self.project.materials.get(&v.material)?;
        let features: Option<Vec<usize>> = m
            .features
            .iter()
            .map(|f| match v.features.get(&f.name)? {
                serde_json::Value::Bool(b) if f.is_bool => Some(*b as usize),
                serde_json::Value::String(s) if s == glaze_compile::ANY => {
                    Some(glaze_compile::ANY_VALUE)
                }
                serde_json::Value::String(s) => f.values.iter().position(|x| x == s),
                _ => None,
            })
            .collect();
        let lib = &self.project.library;
        let lights: Option<Vec<(usize, Count)>> = v
            .light_configs
            .iter()
            .map(|(label, c)| lib.config(label).map(|(slot, _)| (slot, *c)))
            .collect();
        Some((features?, lights?))
    }
}
