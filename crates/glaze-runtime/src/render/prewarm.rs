//! Loading an offline build's variants into the cache.

use std::time::Instant;

use glaze_compile::LightLayout;

use super::{GpuVariant, Renderer};
use crate::RuntimeError;

impl Renderer<'_> {
    /// Loads every variant of an offline build (`manifest.json` and its
    /// WGSL files) into the cache, so that a run compiles nothing.
    pub fn prewarm(&mut self, dir: &std::path::Path) -> Result<usize, RuntimeError> {
        let bad = |e: String| {
            RuntimeError::Scene(format!("cannot prewarm from `{}`: {e}", dir.display()))
        };
        let text =
            std::fs::read_to_string(dir.join("manifest.json")).map_err(|e| bad(e.to_string()))?;
        let manifest: serde_json::Value =
            serde_json::from_str(&text).map_err(|e| bad(e.to_string()))?;
        let layouts: Vec<LightLayout> = manifest["light_layouts"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|l| {
                Some(LightLayout {
                    kind: l["kind"].as_str()?.into(),
                    struct_name: l["struct"].as_str()?.into(),
                    stride: l["stride"].as_u64()? as u32,
                    fields: l["fields"]
                        .as_array()?
                        .iter()
                        .filter_map(|f| {
                            Some((
                                f[0].as_str()?.to_string(),
                                f[1].as_u64()? as u32,
                                f[2].as_u64()? as u32,
                            ))
                        })
                        .collect(),
                })
            })
            .collect();
        let mut loaded = 0;
        for v in manifest["variants"].as_array().into_iter().flatten() {
            let material = v["material"]
                .as_str()
                .ok_or_else(|| bad("variant without material".into()))?
                .to_string();
            let Some(m) = self.project.materials.get(&material) else {
                continue;
            };
            let features: Vec<usize> = m
                .features
                .iter()
                .map(|f| match &v["features"][&f.name] {
                    serde_json::Value::Bool(b) => *b as usize,
                    serde_json::Value::String(s) => {
                        f.values.iter().position(|x| x == s).unwrap_or(f.default)
                    }
                    _ => f.default,
                })
                .collect();
            // Counts per configuration, from the manifest's labels.
            let lights: Vec<u32> = self
                .project
                .library
                .configs
                .iter()
                .map(|c| v["light_configs"][&c.label].as_u64().unwrap_or(0) as u32)
                .collect();
            let key = match self.key(&material, &features, &lights) {
                Ok(k) => k,
                Err(_) => continue,
            };
            if self.cache.peek(&key).is_some() {
                continue;
            }
            let wgsl = std::fs::read_to_string(dir.join(v["wgsl"].as_str().unwrap_or_default()))
                .map_err(|e| bad(e.to_string()))?;
            let mrec = manifest["materials"]
                .as_array()
                .into_iter()
                .flatten()
                .find(|x| x["name"] == material.as_str());
            let params: Vec<(String, u32, u32)> = mrec
                .and_then(|x| x["params"].as_array())
                .into_iter()
                .flatten()
                .filter_map(|p| {
                    Some((
                        p["name"].as_str()?.to_string(),
                        p["offset"].as_u64()? as u32,
                        p["size"].as_u64()? as u32,
                    ))
                })
                .collect();
            let params_size = mrec.and_then(|x| x["params_size"].as_u64()).unwrap_or(0) as u32;
            let describe = self.describe(&material, &features, &lights);
            let start = Instant::now();
            let pipeline = self.create_pipeline(&material, &wgsl, &describe)?;
            let hoist = match v["hoist"].as_object() {
                None => None,
                Some(h) => {
                    let path = dir.join(h["wgsl"].as_str().unwrap_or_default());
                    let hw = std::fs::read_to_string(&path).map_err(|e| bad(e.to_string()))?;
                    let size = h["size"].as_u64().unwrap_or(0) as u32;
                    Some((self.create_hoist_pipeline(&material, &hw, &describe)?, size))
                }
            };
            let lib = &self.project.library;
            let used: Vec<LightLayout> = layouts
                .iter()
                .filter(|l| {
                    lib.configs
                        .iter()
                        .zip(&lights)
                        .any(|(c, n)| *n > 0 && lib.lights[c.kind].name == l.kind)
                })
                .cloned()
                .collect();
            self.cache.insert(
                key,
                GpuVariant {
                    material,
                    description: describe,
                    pipeline,
                    params,
                    params_size,
                    light_layouts: used,
                    compile_time: start.elapsed(),
                    hoist,
                },
            );
            self.cache.stats_mut().prewarmed += 1;
            loaded += 1;
        }
        Ok(loaded)
    }
}
