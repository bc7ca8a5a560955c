//! Joining the parts of a sharded build (`glaze build --shard K/N` on N
//! machines, then `glaze merge`) into the output one build would write,
//! byte for byte.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use crate::build::{BuildOutput, BuildStats};
use crate::manifest::Manifest;

/// Why parts do not merge.
#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    #[error("cannot read `{path}`: {message}")]
    Read { path: PathBuf, message: String },
    #[error("`{0}` is not the output of a sharded build (its manifest names no shard)")]
    NotAShard(PathBuf),
    #[error("the parts are not of one build: {0}")]
    Mismatch(String),
    #[error("part {missing} of {count} is missing")]
    Missing { missing: u32, count: u32 },
}

fn read(path: &Path) -> Result<Vec<u8>, MergeError> {
    std::fs::read(path).map_err(|e| MergeError::Read {
        path: path.to_path_buf(),
        message: e.to_string(),
    })
}

/// The output of the whole build from the outputs of all its parts, in
/// any order.
pub fn merge(parts: &[PathBuf]) -> Result<BuildOutput, MergeError> {
    let mut read_parts = Vec::new();
    for dir in parts {
        let path = dir.join("manifest.json");
        let m: Manifest = serde_json::from_slice(&read(&path)?).map_err(|e| MergeError::Read {
            path: path.clone(),
            message: e.to_string(),
        })?;
        let shard = m.shard.ok_or_else(|| MergeError::NotAShard(dir.clone()))?;
        read_parts.push((shard, dir, m));
    }
    read_parts.sort_by_key(|(s, _, _)| s.index);
    let count = read_parts.first().map_or(0, |(s, _, _)| s.count);
    for (i, (s, _, _)) in read_parts.iter().enumerate() {
        if s.count != count {
            return Err(MergeError::Mismatch(format!(
                "parts of {} and of {} builds",
                count, s.count
            )));
        }
        if s.index != i as u32 {
            return Err(MergeError::Missing {
                missing: i as u32 + 1,
                count,
            });
        }
    }
    if read_parts.len() as u32 != count {
        return Err(MergeError::Missing {
            missing: read_parts.len() as u32 + 1,
            count,
        });
    }
    let (_, _, first) = &read_parts[0];
    let mut merged = Manifest {
        generator: first.generator.clone(),
        light_kinds: first.light_kinds.clone(),
        light_configs: first.light_configs.clone(),
        light_layouts: Vec::new(),
        materials: first.materials.clone(),
        variants: Vec::new(),
        shard: None,
    };
    for m in &mut merged.materials {
        m.variant_count = 0;
    }
    let mut shaders = BTreeMap::new();
    let mut files = BTreeMap::new();
    for (_, dir, m) in &read_parts {
        let same = m.generator == merged.generator
            && m.light_kinds == merged.light_kinds
            && m.light_configs == merged.light_configs
            && m.materials.len() == merged.materials.len()
            && m.materials
                .iter()
                .zip(&merged.materials)
                .all(|(a, b)| a.name == b.name);
        if !same {
            return Err(MergeError::Mismatch(format!(
                "`{}` was built by another glaze, library or material set",
                dir.display()
            )));
        }
        // A material's parameter layout is the same in each of its
        // variants: take it from a part that built one.
        for (into, from) in merged.materials.iter_mut().zip(&m.materials) {
            if from.variant_count > 0 && into.variant_count == 0 {
                into.params = from.params.clone();
                into.params_size = from.params_size;
            }
            into.variant_count += from.variant_count;
        }
        for l in &m.light_layouts {
            if !merged.light_layouts.iter().any(|x| x.kind == l.kind) {
                merged.light_layouts.push(l.clone());
            }
        }
        for v in &m.variants {
            for (hash, rel) in std::iter::once((&v.hash, &v.wgsl))
                .chain(v.hoist.as_ref().map(|h| (&h.hash, &h.wgsl)))
            {
                if !shaders.contains_key(hash) {
                    let text =
                        String::from_utf8(read(&dir.join(rel))?).map_err(|e| MergeError::Read {
                            path: dir.join(rel),
                            message: e.to_string(),
                        })?;
                    shaders.insert(hash.clone(), text);
                }
            }
            let targets = v
                .targets
                .values()
                .chain(v.hoist.iter().flat_map(|h| h.targets.values()));
            for rel in targets.flatten() {
                if !files.contains_key(rel) {
                    files.insert(rel.clone(), read(&dir.join(rel))?);
                }
            }
        }
        merged.variants.extend(m.variants.iter().cloned());
    }
    let kinds = merged.light_kinds.clone();
    merged
        .light_layouts
        .sort_by_key(|l| kinds.iter().position(|k| *k == l.kind));
    Ok(BuildOutput {
        manifest: merged,
        shaders,
        files,
        stats: BuildStats::default(),
    })
}
