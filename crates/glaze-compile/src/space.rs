//! The variant space: light-count ranges, variant keys and the
//! enumeration of a material's variants.

use std::fmt;

use glaze_diag::suggestion;
use glaze_graph::MaterialGraph;
use glaze_material::Material;
use glaze_template::Library;

/// Light configurations (kind × falloff × options) a key has room for.
pub const MAX_LIGHT_SLOTS: usize = 32;

/// Identifies a variant: a small `Copy` value that hashes in a few
/// instructions, for run-time lookups.
///
/// - `material`: index of the material among the project's concrete
///   materials, sorted by name;
/// - `features`: the feature values as one mixed-radix number, the first
///   feature (by name) the most significant digit;
/// - `lights`: the light count per light configuration slot
///   (`Library::configs`: kinds in `library.toml` order, then falloffs,
///   then option values).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct VariantKey {
    pub material: u16,
    pub features: u32,
    pub lights: [u8; MAX_LIGHT_SLOTS],
}

/// Packs feature value indices into the mixed-radix number of a key.
pub fn pack_features(material: &Material, values: &[usize]) -> u32 {
    material
        .features
        .iter()
        .zip(values)
        .fold(0u32, |acc, (f, v)| acc * f.values.len() as u32 + *v as u32)
}

/// The inverse of [`pack_features`].
pub fn unpack_features(material: &Material, mut packed: u32) -> Vec<usize> {
    let mut out = vec![0; material.features.len()];
    for (i, f) in material.features.iter().enumerate().rev() {
        let radix = f.values.len() as u32;
        out[i] = (packed % radix) as usize;
        packed /= radix;
    }
    out
}

/// Which light counts to build, per light configuration: `CONFIG=N` or
/// `CONFIG=A..B` (inclusive), comma-separated, where CONFIG is a kind name
/// (its default falloff and options) or a configuration id such as
/// `point:windowed`; unlisted configurations get no lights.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LightSpec {
    /// Inclusive range per light configuration slot.
    pub ranges: Vec<(u8, u8)>,
}

/// The default `--lights`: up to two directional and four point lights.
pub const DEFAULT_LIGHTS: &str = "directional=0..2,point=0..4";

#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum LightSpecError {
    #[error("`{item}`: expected `KIND=N` or `KIND=A..B`")]
    Syntax { item: String },
    #[error("unknown light kind or configuration `{kind}`; {help}")]
    UnknownKind { kind: String, help: String },
    #[error("`{item}`: {message}")]
    Range { item: String, message: String },
}

impl LightSpec {
    pub fn parse(spec: &str, library: &Library) -> Result<Self, LightSpecError> {
        let mut ranges = vec![(0u8, 0u8); library.configs.len()];
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (kind, range) = item
                .split_once('=')
                .ok_or_else(|| LightSpecError::Syntax { item: item.into() })?;
            let kind = kind.trim();
            let Some((index, _)) = library.config(kind) else {
                return Err(LightSpecError::UnknownKind {
                    kind: kind.into(),
                    help: suggestion(kind, library.configs.iter().map(|c| c.label.as_str())),
                });
            };
            let num = |s: &str| -> Result<u8, LightSpecError> {
                s.trim().parse::<u8>().map_err(|_| LightSpecError::Range {
                    item: item.into(),
                    message: format!("`{}` is not a count from 0 to 255", s.trim()),
                })
            };
            let (lo, hi) = match range.split_once("..") {
                Some((a, b)) => (num(a)?, num(b.trim_start_matches('='))?),
                None => {
                    let n = num(range)?;
                    (n, n)
                }
            };
            if lo > hi {
                return Err(LightSpecError::Range {
                    item: item.into(),
                    message: format!("the range is empty ({lo} > {hi})"),
                });
            }
            ranges[index] = (lo, hi);
        }
        Ok(Self { ranges })
    }

    /// Exactly these counts (as a scene asks for).
    pub fn exact(counts: &[u8]) -> Self {
        Self {
            ranges: counts.iter().map(|&c| (c, c)).collect(),
        }
    }
}

/// One variant to build.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VariantSpec {
    pub key: VariantKey,
    /// Value index per material feature.
    pub features: Vec<usize>,
    /// Count per light configuration slot.
    pub lights: Vec<u32>,
}

/// Every variant of a material within `spec`, in key order.
pub fn enumerate(
    material_index: u16,
    material: &Material,
    graph: &MaterialGraph<'_>,
    library: &Library,
    spec: &LightSpec,
) -> Vec<VariantSpec> {
    // Feature combinations, last axis fastest: packed keys ascend.
    let axes: Vec<Vec<usize>> = (0..material.features.len())
        .map(|a| material.axis_values(a))
        .collect();
    let feature_sets = product(&axes);

    // Light counts: only kinds the material accepts, and none at all when
    // no light sum survives in its graph.
    let slots = library.configs.len();
    let per_kind: Vec<Vec<usize>> = (0..slots)
        .map(|k| {
            if graph.uses_lights() && graph.light_kinds.contains(&library.configs[k].kind) {
                let (lo, hi) = spec.ranges.get(k).copied().unwrap_or((0, 0));
                (lo as usize..=hi as usize).collect()
            } else {
                vec![0]
            }
        })
        .collect();
    let lights = &material.lights;
    let light_sets: Vec<Vec<usize>> = product(&per_kind)
        .into_iter()
        .filter(|c| {
            let total: usize = c.iter().sum();
            total >= lights.min as usize && lights.max.is_none_or(|m| total <= m as usize)
        })
        .collect();

    let mut out = Vec::with_capacity(feature_sets.len() * light_sets.len());
    for f in &feature_sets {
        for l in &light_sets {
            let mut packed = [0u8; MAX_LIGHT_SLOTS];
            for (i, c) in l.iter().enumerate() {
                packed[i] = *c as u8;
            }
            out.push(VariantSpec {
                key: VariantKey {
                    material: material_index,
                    features: pack_features(material, f),
                    lights: packed,
                },
                features: f.clone(),
                lights: l.iter().map(|&c| c as u32).collect(),
            });
        }
    }
    out
}

fn product(axes: &[Vec<usize>]) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new()];
    for axis in axes {
        out = out
            .into_iter()
            .flat_map(|prefix| {
                axis.iter().map(move |v| {
                    let mut p = prefix.clone();
                    p.push(*v);
                    p
                })
            })
            .collect();
    }
    out
}

/// `gooch-rim {rim=true} [directional=1 point=2]`, for messages.
pub struct Describe<'a> {
    pub material: &'a Material,
    pub library: &'a Library,
    pub spec: &'a VariantSpec,
}

impl fmt::Display for Describe<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.material.name)?;
        let feats: Vec<String> = self
            .material
            .features
            .iter()
            .zip(&self.spec.features)
            .map(|(a, v)| format!("{}={}", a.name, a.values[*v]))
            .collect();
        if !feats.is_empty() {
            write!(f, " {{{}}}", feats.join(" "))?;
        }
        let lights: Vec<String> = self
            .library
            .configs
            .iter()
            .zip(&self.spec.lights)
            .filter(|(_, c)| **c > 0)
            .map(|(k, c)| format!("{}={c}", k.label))
            .collect();
        write!(
            f,
            " [{}]",
            if lights.is_empty() {
                "no lights".into()
            } else {
                lights.join(" ")
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glaze_template::LibraryBuilder;

    fn library() -> Library {
        let mut b = LibraryBuilder::default();
        b.add_wgsl(
            0,
            "struct D { direction: vec3<f32>, color: vec3<f32> }\n\
             fn d_l(light: D, p: vec3<f32>) -> vec3<f32> { return -light.direction; }\n",
        );
        b.set_manifest(1, "[[light]]\nname = \"directional\"\nstruct = \"D\"\ndirection = \"d_l\"\n[[light]]\nname = \"point\"\nstruct = \"D\"\ndirection = \"d_l\"\n");
        b.finish().unwrap()
    }

    #[test]
    fn light_spec_parses_counts_and_inclusive_ranges() {
        let lib = library();
        let s = LightSpec::parse("directional=2, point=0..3", &lib).unwrap();
        assert_eq!(s.ranges, [(2, 2), (0, 3)]);
        assert_eq!(LightSpec::parse("", &lib).unwrap().ranges, [(0, 0), (0, 0)]);
        assert_eq!(
            LightSpec::parse("point=1..=2", &lib).unwrap().ranges,
            [(0, 0), (1, 2)]
        );
    }

    #[test]
    fn light_spec_rejects_typos_empty_ranges_and_overflow() {
        let lib = library();
        assert!(matches!(
            LightSpec::parse("piont=1", &lib),
            Err(LightSpecError::UnknownKind { help, .. }) if help.contains("`point`")
        ));
        assert!(matches!(
            LightSpec::parse("point=3..1", &lib),
            Err(LightSpecError::Range { .. })
        ));
        assert!(matches!(
            LightSpec::parse("point=256", &lib),
            Err(LightSpecError::Range { .. })
        ));
        assert!(matches!(
            LightSpec::parse("point", &lib),
            Err(LightSpecError::Syntax { .. })
        ));
    }
}
