//! The variant space: light-count ranges, the specialisation policy and
//! the enumeration of a material's variants.

use std::collections::BTreeSet;
use std::fmt;

use glaze_diag::suggestion;
use glaze_graph::MaterialGraph;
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

/// The variants a material may span when neither it (`max_variants`) nor
/// the build (`--max-variants`) says: a gate against a feature or light
/// range that multiplies the space past what anyone meant to compile.
pub const DEFAULT_MAX_VARIANTS: u64 = 65_536;

/// A material's variant space does not fit a key, or its budget.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SpaceError {
    #[error("material `{material}`: {error}")]
    Key { material: String, error: KeyError },
    #[error(
        "material `{material}` spans {product} = {} variants, over the budget of {} ({from})",
        thousands(*total),
        thousands(*budget as u128)
    )]
    OverBudget {
        material: String,
        /// The factors, e.g. `2^30 (30 boolean features) × 15 light
        /// combinations`.
        product: String,
        total: u128,
        budget: u64,
        /// Where the budget comes from.
        from: String,
        /// The material's `max_variants`, when it set one.
        loc: Option<glaze_diag::Loc>,
    },
}

/// 16106127360 → `16,106,127,360`.
pub fn thousands(n: u128) -> String {
    let digits = n.to_string();
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i).is_multiple_of(3) {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// The factors of a material's count: boolean axes as one power of two,
/// other axes by name and size, then the light combinations.
fn factors(material: &Material, axes: &[Vec<usize>], lights: usize) -> String {
    let mut parts = Vec::new();
    let booleans = material
        .features
        .iter()
        .zip(axes)
        .filter(|(f, a)| f.is_bool && a.len() == 2)
        .count();
    if booleans > 0 {
        parts.push(format!(
            "2^{booleans} ({booleans} boolean feature{})",
            if booleans == 1 { "" } else { "s" }
        ));
    }
    for (f, a) in material.features.iter().zip(axes) {
        if a.len() > 1 && !(f.is_bool && a.len() == 2) {
            parts.push(format!("{} ({} values)", f.name, a.len()));
        }
    }
    parts.push(format!(
        "{lights} light combination{}",
        if lights == 1 { "" } else { "s" }
    ));
    parts.join(" × ")
}

/// One way the lights of one kind can be in a variant.
struct KindChoice {
    entries: Vec<(usize, Count)>,
    /// The totals of actual light counts this choice stands for.
    min: u64,
    max: u64,
}

/// Every choice for one kind: exact combinations with at most `t` lights
/// in all, and one dynamic choice per set of configurations present.
fn kind_choices(configs: &[(usize, u32, u32)], t: u32) -> Vec<KindChoice> {
    let mut out = Vec::new();
    // Exact: depth-first over the configurations, the running total kept
    // within the threshold.
    fn exact(
        configs: &[(usize, u32, u32)],
        t: u32,
        at: usize,
        total: u32,
        entries: &mut Vec<(usize, Count)>,
        out: &mut Vec<KindChoice>,
    ) {
        let Some(&(slot, lo, hi)) = configs.get(at) else {
            out.push(KindChoice {
                entries: entries.clone(),
                min: total as u64,
                max: total as u64,
            });
            return;
        };
        let room = t.saturating_sub(total);
        if lo > room {
            return;
        }
        for c in lo..=hi.min(room) {
            if c > 0 {
                entries.push((slot, Count::Exact(c)));
            }
            exact(configs, t, at + 1, total + c, entries, out);
            if c > 0 {
                entries.pop();
            }
        }
    }
    exact(configs, t, 0, 0, &mut Vec::new(), &mut out);
    // Dynamic: which configurations have lights decides the code.
    let n = configs.len();
    if n < 63 {
        for mask in 1u64..(1 << n) {
            let present = |i: usize| mask & (1 << i) != 0;
            if (0..n).any(|i| !present(i) && configs[i].1 > 0)
                || (0..n).any(|i| present(i) && configs[i].2 == 0)
            {
                continue;
            }
            let min: u64 = (0..n)
                .filter(|&i| present(i))
                .map(|i| configs[i].1.max(1) as u64)
                .sum();
            let max: u64 = (0..n)
                .filter(|&i| present(i))
                .map(|i| configs[i].2 as u64)
                .sum();
            if max > t as u64 {
                out.push(KindChoice {
                    entries: (0..n)
                        .filter(|&i| present(i))
                        .map(|i| (configs[i].0, Count::Dynamic))
                        .collect(),
                    min: min.max(t as u64 + 1),
                    max,
                });
            }
        }
    }
    out
}

/// Every variant of a material within `spec`, in key order — counted
/// first, and refused past the material's `max_variants` or else
/// `budget` before any is materialised.
pub fn enumerate(
    material_index: u32,
    material: &Material,
    graph: &MaterialGraph<'_>,
    library: &Library,
    spec: &LightSpec,
    policy: Specialization,
    budget: u64,
) -> Result<Vec<VariantSpec>, SpaceError> {
    let axes: Vec<Vec<usize>> = (0..material.features.len())
        .map(|a| material.axis_values(a))
        .collect();

    // Light counts: only kinds the material accepts, and none at all when
    // no light sum survives in its graph.
    let t = policy.threshold(material);
    let mut per_kind: Vec<Vec<KindChoice>> = Vec::new();
    if graph.uses_lights() {
        for &k in &graph.light_kinds {
            let configs: Vec<(usize, u32, u32)> = library
                .configs
                .iter()
                .enumerate()
                .filter(|(_, c)| c.kind == k)
                .map(|(slot, _)| {
                    let (lo, hi) = spec.ranges.get(slot).copied().unwrap_or((0, 0));
                    (slot, lo, hi)
                })
                .filter(|(_, _, hi)| *hi > 0)
                .collect();
            per_kind.push(kind_choices(&configs, t));
        }
    }
    let lights = &material.lights;
    let (want_min, want_max) = (lights.min as u64, lights.max.map_or(u64::MAX, |m| m as u64));
    let mut light_sets: BTreeSet<LightKey> = BTreeSet::new();
    let mut combo: Vec<usize> = vec![0; per_kind.len()];
    let fail = |error| SpaceError::Key {
        material: material.name.clone(),
        error,
    };
    // Every combination of one choice per kind (an odometer, the last
    // kind fastest), kept when its totals can meet the material's range.
    if per_kind.iter().all(|c| !c.is_empty()) {
        'combos: loop {
            let (min, max) = combo
                .iter()
                .enumerate()
                .fold((0u64, 0u64), |(a, b), (k, &i)| {
                    (a + per_kind[k][i].min, b.saturating_add(per_kind[k][i].max))
                });
            if min <= want_max && max >= want_min {
                let entries = combo
                    .iter()
                    .enumerate()
                    .flat_map(|(k, &i)| per_kind[k][i].entries.iter().copied());
                light_sets.insert(LightKey::new(entries).map_err(fail)?);
            }
            let mut k = per_kind.len();
            loop {
                if k == 0 {
                    break 'combos;
                }
                k -= 1;
                combo[k] += 1;
                if combo[k] < per_kind[k].len() {
                    break;
                }
                combo[k] = 0;
            }
        }
    }

    let total = axes.iter().fold(light_sets.len() as u128, |n, a| {
        n.saturating_mul(a.len() as u128)
    });
    let (budget, from) = match &material.max_variants {
        Some((b, _)) => (*b, "the material's `max_variants`".to_string()),
        None if budget == DEFAULT_MAX_VARIANTS => (budget, "glaze's default".to_string()),
        None => (budget, "`--max-variants`".to_string()),
    };
    if total > budget as u128 {
        return Err(SpaceError::OverBudget {
            material: material.name.clone(),
            product: factors(material, &axes, light_sets.len()),
            total,
            budget,
            from,
            loc: material.max_variants.as_ref().map(|(_, l)| l.clone()),
        });
    }
    // Feature combinations, last axis fastest: packed keys ascend.
    let feature_sets = product(&axes);
    let mut out = Vec::with_capacity(feature_sets.len() * light_sets.len());
    for f in &feature_sets {
        for l in &light_sets {
            out.push(VariantSpec::new(
                VariantKey::new(material_index, material.pack_features(f), *l),
                f.clone(),
                glaze_graph::FragmentOutput::Opaque,
            ));
        }
    }
    Ok(out)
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
            .map(|(a, v)| format!("{}={}", a.name, a.values[*v]))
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

    #[test]
    fn kind_choices_are_exact_up_to_the_threshold_then_one_dynamic_per_presence() {
        // One configuration 0..300 at threshold 8: 0..=8 exactly, then dynamic.
        let c = kind_choices(&[(4, 0, 300)], 8);
        let exact: Vec<u64> = c
            .iter()
            .filter(|k| k.entries.iter().all(|(_, n)| !n.is_dynamic()))
            .map(|k| k.min)
            .collect();
        assert_eq!(exact, (0..=8).collect::<Vec<u64>>());
        let dynamic: Vec<&KindChoice> = c
            .iter()
            .filter(|k| k.entries.iter().any(|(_, n)| n.is_dynamic()))
            .collect();
        assert_eq!(dynamic.len(), 1);
        assert_eq!((dynamic[0].min, dynamic[0].max), (9, 300));
        // Two configurations: exact combinations total at most 2; dynamic
        // for each non-empty presence set that can exceed 2.
        let c = kind_choices(&[(1, 0, 2), (2, 0, 2)], 2);
        assert_eq!(c.iter().filter(|k| k.max <= 2).count(), 6);
        let dyns: Vec<Vec<usize>> = c
            .iter()
            .filter(|k| k.min > 2)
            .map(|k| k.entries.iter().map(|(s, _)| *s).collect())
            .collect();
        assert_eq!(dyns, [vec![1, 2]], "only both together exceed 2");
        // Threshold 0: every count is dynamic.
        let c = kind_choices(&[(0, 1, 5)], 0);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].entries, [(0, Count::Dynamic)]);
    }
}
