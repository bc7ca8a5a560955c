//! The variant space: light-count ranges, the specialisation policy and
//! the enumeration of a material's variants.

use std::fmt;

use glaze_diag::suggestion;
use glaze_key::{Count, KeyError, LightKey, VariantKey};
use glaze_material::Material;
use glaze_template::Library;

/// Which light counts to build, per light configuration: `CONFIG=N` or
/// `CONFIG=A..B` (inclusive), comma-separated, where CONFIG is a kind name
/// (its default falloff and options) or a configuration id such as
/// `point:windowed`; unlisted configurations get no lights.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LightSpec {
    /// Inclusive range per light configuration slot.
    pub ranges: Vec<(u32, u32)>,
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
    #[error("`{item}`: configuration `{config}` is already given as `{previous}`")]
    Repeated {
        item: String,
        config: String,
        previous: String,
    },
}

impl LightSpec {
    pub fn parse(spec: &str, library: &Library) -> Result<Self, LightSpecError> {
        let mut ranges = vec![(0u32, 0u32); library.configs.len()];
        let mut given: Vec<Option<String>> = vec![None; library.configs.len()];
        for item in spec.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let (kind, range) = item
                .split_once('=')
                .ok_or_else(|| LightSpecError::Syntax { item: item.into() })?;
            let kind = kind.trim();
            let Some((index, config)) = library.config(kind) else {
                return Err(LightSpecError::UnknownKind {
                    kind: kind.into(),
                    help: suggestion(kind, library.configs.iter().map(|c| c.label.as_str())),
                });
            };
            if let Some(previous) = &given[index] {
                return Err(LightSpecError::Repeated {
                    item: item.into(),
                    config: config.label.clone(),
                    previous: previous.clone(),
                });
            }
            given[index] = Some(item.to_string());
            let num = |s: &str| -> Result<u32, LightSpecError> {
                s.trim().parse::<u32>().map_err(|_| LightSpecError::Range {
                    item: item.into(),
                    message: format!("`{}` is not a count from 0 to {}", s.trim(), u32::MAX),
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
}

/// How many lights of a kind get a variant with the counts as
/// compile-time constants (the seed's MAXLIGHTS); more get the dynamic
/// variant, which loops to counts read at run time. Per material
/// (`[lights] specialize_up_to`), overridden for a whole build or run
/// (`--specialize-up-to`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Specialization {
    pub override_up_to: Option<u32>,
}

impl Specialization {
    /// Every material at this threshold.
    pub fn up_to(n: u32) -> Self {
        Self {
            override_up_to: Some(n),
        }
    }

    pub fn threshold(&self, m: &Material) -> u32 {
        self.override_up_to
            .or(m.lights.specialize_up_to.as_ref().map(|(n, _)| *n))
            .unwrap_or(glaze_key::DEFAULT_SPECIALIZE_UP_TO)
    }
}

/// What the lights of a scene are for one material, under a threshold:
/// per kind, exact counts when the kind has at most `threshold` lights,
/// else every configuration of the kind dynamic. `counts` holds
/// `(slot, count)`; kinds the material does not take must have none.
pub fn specialize(
    library: &Library,
    accepted_kinds: &[usize],
    threshold: u32,
    counts: &[(usize, u32)],
) -> Result<LightKey, LightsError> {
    // Totals of the kinds present, in a fixed array: a key holds at most
    // MAX_LIGHT_CONFIGS configurations, so at most that many kinds. No
    // allocation: a runtime does this every frame.
    let mut totals = [(usize::MAX, 0u64); glaze_key::MAX_LIGHT_CONFIGS];
    let mut present = 0usize;
    let mut configs = 0usize;
    for &(slot, c) in counts {
        if c == 0 {
            continue;
        }
        configs += 1;
        let kind = library.configs[slot].kind;
        if !accepted_kinds.contains(&kind) {
            return Err(LightsError::KindNotTaken {
                kind: library.lights[kind].name.clone(),
                count: c,
            });
        }
        match totals[..present].iter_mut().find(|(k, _)| *k == kind) {
            Some((_, t)) => *t += c as u64,
            None if present < glaze_key::MAX_LIGHT_CONFIGS => {
                totals[present] = (kind, c as u64);
                present += 1;
            }
            None => {}
        }
    }
    if configs > glaze_key::MAX_LIGHT_CONFIGS {
        return Err(LightsError::Key(KeyError::TooManyConfigs {
            count: configs,
        }));
    }
    let total_of = |kind: usize| {
        totals[..present]
            .iter()
            .find(|(k, _)| *k == kind)
            .map_or(0, |(_, t)| *t)
    };
    let entries = counts.iter().filter(|(_, c)| *c > 0).map(|&(slot, c)| {
        let count = if total_of(library.configs[slot].kind) > threshold as u64 {
            Count::Dynamic
        } else {
            Count::Exact(c)
        };
        (slot, count)
    });
    LightKey::new(entries).map_err(LightsError::Key)
}

/// Lights a material cannot be given.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum LightsError {
    #[error("it does not take {kind} lights, and there are {count}")]
    KindNotTaken { kind: String, count: u32 },
    #[error("{0}")]
    Key(KeyError),
}

/// One variant to build, or to compile on a runtime's miss: its key and,
/// typed, what the key packs — a value index per feature, the `(slot,
/// count)` of each configuration with lights (the key's, in slot order)
/// and the fragment output (the key's `output` is its index; the
/// workflow is the key's own).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct VariantSpec {
    pub key: VariantKey,
    /// Value index per material feature.
    pub features: Vec<usize>,
    /// `(slot, count)` per light configuration with lights, slot order.
    pub lights: Vec<(usize, Count)>,
    /// What the fragment stage writes (`key.output` is its index).
    pub output: glaze_graph::FragmentOutput,
}

impl VariantSpec {
    /// The variant `key` names, with the feature values it packs, writing
    /// `output` (set in the key too).
    pub fn new(key: VariantKey, features: Vec<usize>, output: glaze_graph::FragmentOutput) -> Self {
        Self {
            key: key.with_output(output.index()),
            features,
            lights: key.lights.iter().collect(),
            output,
        }
    }

    /// The same variant in another workflow.
    pub fn with_workflow(mut self, workflow: glaze_key::Workflow) -> Self {
        self.key = self.key.with_workflow(workflow);
        self
    }

    /// The same variant writing another fragment output.
    pub fn with_output(mut self, output: glaze_graph::FragmentOutput) -> Self {
        self.key = self.key.with_output(output.index());
        self.output = output;
        self
    }
}

/// How the manifest and descriptions spell a feature value read at run
/// time (an ubershader's dynamic axis).
pub const ANY: &str = "any";

/// `gooch-rim {rim=true} [directional=1 point=2]`, for messages.
pub struct Describe<'a> {
    pub material: &'a Material,
    pub library: &'a Library,
    pub features: &'a [usize],
    pub lights: &'a [(usize, Count)],
    /// Named after the lights unless opaque.
    pub output: glaze_graph::FragmentOutput,
}

impl<'a> Describe<'a> {
    pub fn spec(material: &'a Material, library: &'a Library, spec: &'a VariantSpec) -> Self {
        Self {
            material,
            library,
            features: &spec.features,
            lights: &spec.lights,
            output: spec.output,
        }
    }
}

impl fmt::Display for Describe<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.material.name)?;
        let feats: Vec<String> = self
            .material
            .features
            .iter()
            .zip(self.features)
            .map(|(a, v)| match a.values.get(*v) {
                Some(value) => format!("{}={value}", a.name),
                None => format!("{}={ANY}", a.name),
            })
            .collect();
        if !feats.is_empty() {
            write!(f, " {{{}}}", feats.join(" "))?;
        }
        let lights: Vec<String> = self
            .lights
            .iter()
            .filter(|(_, c)| *c != Count::Exact(0))
            .map(|(slot, c)| format!("{}={c}", self.library.configs[*slot].label))
            .collect();
        write!(
            f,
            " [{}]",
            if lights.is_empty() {
                "no lights".into()
            } else {
                lights.join(" ")
            }
        )?;
        if self.output != glaze_graph::FragmentOutput::Opaque {
            write!(f, " ({})", self.output.name())?;
        }
        Ok(())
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
        assert_eq!(
            LightSpec::parse("point=0..65536", &lib).unwrap().ranges,
            [(0, 0), (0, 65536)]
        );
    }

    #[test]
    fn light_spec_rejects_typos_empty_ranges_overflow_and_repeats() {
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
            LightSpec::parse("point=4294967296", &lib),
            Err(LightSpecError::Range { .. })
        ));
        assert!(matches!(
            LightSpec::parse("point", &lib),
            Err(LightSpecError::Syntax { .. })
        ));
        // The regression: the second silently replaced the first.
        assert_eq!(
            LightSpec::parse("point=1,point=2", &lib),
            Err(LightSpecError::Repeated {
                item: "point=2".into(),
                config: "point".into(),
                previous: "point=1".into()
            })
        );
    }
}
