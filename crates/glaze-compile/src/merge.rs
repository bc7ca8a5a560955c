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
    /// A part's manifest names a shader or a file glaze would not have
    /// written there (a path out of the part, a name that is no hash).
    #[error("`{part}`: its manifest's variant of `{material}`: {message}")]
    Field {
        part: PathBuf,
        material: String,
        message: String,
    },
    /// Two parts of different builds: other sources or options.
    #[error(
        "`{part}` is a part of another build than `{first}`: {field} `{theirs}` there, `{ours}` in the first part"
    )]
    OtherBuild {
        part: PathBuf,
        first: PathBuf,
        field: &'static str,
        ours: String,
        theirs: String,
    },
    #[error("`{0}` records no build (a part written by an older glaze): build it again")]
    NoBuildRecord(PathBuf),
}

/// The largest shader file of a part read: as the build cache's entries.
const MAX_PART_FILE_BYTES: u64 = 64 << 20;

/// The largest part manifest read (12,800 variants are ~36 MB).
const MAX_PART_MANIFEST_BYTES: u64 = 1 << 30;

fn read(path: &Path, max: u64) -> Result<Vec<u8>, MergeError> {
    crate::project::read_bounded(path, max, "a part's files").map_err(|message| MergeError::Read {
        path: path.to_path_buf(),
        message,
    })
}

/// A file `rel` of a part, confined to it.
fn part_file(dir: &Path, material: &str, rel: &str) -> Result<Vec<u8>, MergeError> {
    let path = crate::paths::inside(dir, rel).map_err(|message| MergeError::Field {
        part: dir.to_path_buf(),
        material: material.to_string(),
        message,
    })?;
    read(&path, MAX_PART_FILE_BYTES)
}

/// The output of the whole build from the outputs of all its parts, in
/// any order.
pub fn merge(parts: &[PathBuf]) -> Result<BuildOutput, MergeError> {
    let mut read_parts = Vec::new();
    for dir in parts {
        let path = dir.join("manifest.json");
        let m: Manifest =
            serde_json::from_slice(&read(&path, MAX_PART_MANIFEST_BYTES)?).map_err(|e| {
                MergeError::Read {
                    path: path.clone(),
                    message: e.to_string(),
                }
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
    let (_, first_dir, first) = &read_parts[0];
    let Some(build) = &first.build else {
        return Err(MergeError::NoBuildRecord((*first_dir).clone()));
    };
    for (_, dir, m) in &read_parts {
        let theirs = m
            .build
            .as_ref()
            .ok_or_else(|| MergeError::NoBuildRecord((*dir).clone()))?;
        if let Some((field, ours, theirs)) = build.difference(theirs) {
            return Err(MergeError::OtherBuild {
                part: (*dir).clone(),
                first: (*first_dir).clone(),
                field,
                ours,
                theirs,
            });
        }
    }
    let mut merged = Manifest {
        generator: first.generator.clone(),
        light_kinds: first.light_kinds.clone(),
        light_configs: first.light_configs.clone(),
        light_layouts: Vec::new(),
        materials: first.materials.clone(),
        variants: Vec::new(),
        shard: None,
        build: None,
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
            let field = |message: String| MergeError::Field {
                part: (*dir).clone(),
                material: v.material.clone(),
                message,
            };
            crate::paths::check_variant_record(v).map_err(field)?;
            for (hash, rel) in std::iter::once((&v.hash, &v.wgsl))
                .chain(v.hoist.as_ref().map(|h| (&h.hash, &h.wgsl)))
            {
                if !shaders.contains_key(hash) {
                    let text = String::from_utf8(part_file(dir, &v.material, rel)?)
                        .map_err(|e| field(format!("`{rel}` is not UTF-8 ({e})")))?;
                    // The name is the hash of the text: a part whose file
                    // was changed after its build is not merged.
                    if crate::hash_wgsl(&text) != *hash {
                        return Err(field(format!("`{rel}` does not hash to `{hash}`")));
                    }
                    shaders.insert(hash.clone(), text);
                }
            }
            let targets = v
                .targets
                .values()
                .chain(v.hoist.iter().flat_map(|h| h.targets.values()));
            for rel in targets.flatten() {
                if !files.contains_key(rel) {
                    files.insert(rel.clone(), part_file(dir, &v.material, rel)?);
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
