//! A material's variant space: its feature axes times its light key
//! combinations, counted before anything is made, and enumerated in key
//! order only when it fits the budget and what glaze can hold.

use std::collections::BTreeSet;

use glaze_graph::MaterialGraph;
use glaze_key::{Count, KeyError, LightKey, VariantKey};
use glaze_material::Material;
use glaze_template::Library;

use crate::space::{LightSpec, Specialization, VariantSpec};

/// The variants a material may span when neither it (`max_variants`) nor
/// the build (`--max-variants`) says: a gate against a feature or light
/// range that multiplies the space past what anyone meant to compile.
pub const DEFAULT_MAX_VARIANTS: u64 = 65_536;

/// The most variants glaze holds at once — one material's, or one
/// build's — whatever the budgets say: each is a spec in memory (its key
/// and feature values) before it is compiled, and 4,194,304 of them are
/// most of a GiB. A budget raised past it is refused here, before
/// anything is allocated, never by running out of memory.
pub const MAX_HELD_VARIANTS: u64 = 1 << 22;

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
    #[error(
        "material `{material}` spans {product} = {} variants, more than glaze holds at once ({}) whatever the budget",
        thousands(*total),
        thousands(MAX_HELD_VARIANTS as u128)
    )]
    Unholdable {
        material: String,
        product: String,
        total: u128,
    },
    #[error(
        "the materials built span {} variants in all, more than glaze holds at once ({})",
        thousands(*total),
        thousands(MAX_HELD_VARIANTS as u128)
    )]
    BuildUnholdable { total: u128 },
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

/// A material's variant space, counted: what `glaze variants` shows
/// without making a variant.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SpaceCount {
    /// Feature value combinations.
    pub features: u128,
    /// Light key combinations.
    pub lights: usize,
    /// `features × lights`.
    pub total: u128,
    /// The factors, as a budget error names them.
    pub product: String,
}

/// The axes' values and the light keys of a material within `spec`.
struct Space {
    axes: Vec<Vec<usize>>,
    light_sets: BTreeSet<LightKey>,
}

impl Space {
    fn of(
        material: &Material,
        graph: &MaterialGraph<'_>,
        library: &Library,
        spec: &LightSpec,
        policy: Specialization,
    ) -> Result<Self, SpaceError> {
        let axes: Vec<Vec<usize>> = (0..material.features.len())
            .map(|a| material.axis_values(a))
            .collect();
        // Light counts: only kinds the material accepts, and none at all
        // when no light sum survives in its graph.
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
        // kind fastest), kept when its totals can meet the material's
        // range.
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
        Ok(Self { axes, light_sets })
    }

    fn count(&self, material: &Material) -> SpaceCount {
        let features = self
            .axes
            .iter()
            .fold(1u128, |n, a| n.saturating_mul(a.len() as u128));
        SpaceCount {
            features,
            lights: self.light_sets.len(),
            total: features.saturating_mul(self.light_sets.len() as u128),
            product: factors(material, &self.axes, self.light_sets.len()),
        }
    }
}

/// How many variants a material spans within `spec`, refused past the
/// material's `max_variants` or else `budget`; nothing is enumerated.
pub fn count(
    material: &Material,
    graph: &MaterialGraph<'_>,
    library: &Library,
    spec: &LightSpec,
    policy: Specialization,
    budget: u64,
) -> Result<SpaceCount, SpaceError> {
    let c = Space::of(material, graph, library, spec, policy)?.count(material);
    within_budget(material, &c, budget)?;
    Ok(c)
}

fn within_budget(material: &Material, c: &SpaceCount, budget: u64) -> Result<(), SpaceError> {
    let (budget, from) = match &material.max_variants {
        Some((b, _)) => (*b, "the material's `max_variants`".to_string()),
        None if budget == DEFAULT_MAX_VARIANTS => (budget, "glaze's default".to_string()),
        None => (budget, "`--max-variants`".to_string()),
    };
    if c.total > budget as u128 {
        return Err(SpaceError::OverBudget {
            material: material.name.clone(),
            product: c.product.clone(),
            total: c.total,
            budget,
            from,
            loc: material.max_variants.as_ref().map(|(_, l)| l.clone()),
        });
    }
    Ok(())
}

/// Every variant of a material within `spec`, in key order — counted
/// first, and refused past the material's `max_variants` or else
/// `budget`, and past `MAX_HELD_VARIANTS` whatever the budget, before any
/// is materialised.
pub fn enumerate(
    material_index: u32,
    material: &Material,
    graph: &MaterialGraph<'_>,
    library: &Library,
    spec: &LightSpec,
    policy: Specialization,
    budget: u64,
) -> Result<Vec<VariantSpec>, SpaceError> {
    let space = Space::of(material, graph, library, spec, policy)?;
    let c = space.count(material);
    within_budget(material, &c, budget)?;
    if c.total > MAX_HELD_VARIANTS as u128 {
        return Err(SpaceError::Unholdable {
            material: material.name.clone(),
            product: c.product,
            total: c.total,
        });
    }
    // Feature combinations, last axis fastest: packed keys ascend.
    let feature_sets = product(&space.axes);
    let mut out = Vec::with_capacity(c.total as usize);
    for f in &feature_sets {
        for l in &space.light_sets {
            out.push(VariantSpec::new(
                VariantKey::new(material_index, material.pack_features(f), *l),
                f.clone(),
                glaze_graph::FragmentOutput::Opaque,
            ));
        }
    }
    Ok(out)
}

/// A material's ubershaders within `spec` (`glaze build` makes them unless
/// `--no-ubershader` or the material's `ubershader = false`): one per
/// combination of its static axes, every dynamic axis read at run time
/// (`glaze_key::ANY_VALUE`), and every configuration `spec` gives lights
/// — of a kind it takes — dynamic, so one serves any light counts of
/// them (a configuration absent from a frame loops zero times). A
/// material without dynamic axes gets its dynamic-lights variants.
pub fn ubershaders(
    material_index: u32,
    material: &Material,
    graph: &MaterialGraph<'_>,
    library: &Library,
    spec: &LightSpec,
) -> Result<Vec<VariantSpec>, SpaceError> {
    let dynamic = graph.dynamic_axes();
    let axes: Vec<Vec<usize>> = (0..material.features.len())
        .map(|a| {
            if dynamic[a] {
                vec![glaze_key::ANY_VALUE]
            } else {
                material.axis_values(a)
            }
        })
        .collect();
    let entries: Vec<(usize, Count)> = if graph.uses_lights() {
        library
            .configs
            .iter()
            .enumerate()
            .filter(|(slot, c)| {
                graph.light_kinds.contains(&c.kind)
                    && spec.ranges.get(*slot).is_some_and(|(_, hi)| *hi > 0)
            })
            .map(|(slot, _)| (slot, Count::Dynamic))
            .collect()
    } else {
        Vec::new()
    };
    let lights = LightKey::new(entries).map_err(|error| SpaceError::Key {
        material: material.name.clone(),
        error,
    })?;
    Ok(product(&axes)
        .into_iter()
        .map(|f| {
            let key = VariantKey::new(material_index, material.pack_features(&f), lights);
            // Without a dynamic axis the dynamic-lights variant is the
            // ubershader: an ordinary key.
            let key = if f.contains(&glaze_key::ANY_VALUE) {
                key.with_any_features()
            } else {
                key
            };
            VariantSpec::new(key, f, glaze_graph::FragmentOutput::Opaque)
        })
        .collect())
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

#[cfg(test)]
mod tests {
    use super::*;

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
