//! Variant keys: what identifies one shader variant of a project.
//!
//! A [`VariantKey`] is a `Copy` value of exactly 64 bytes (one cache line)
//! that hashes as eight machine words, for run-time lookups that allocate
//! nothing. Every field has a designed capacity; a project past one gets a
//! [`KeyError`] that names the number and the limit, never a wrapped or
//! clamped key, so two different variants never share a key:
//!
//! | field | holds | capacity |
//! | --- | --- | --- |
//! | `material` | index among the project's concrete materials, by name | `u32` |
//! | `features` | the feature values as one mixed-radix number | product of the axes' sizes ≤ 2⁶⁴ − 1 ([`FeatureRadices`]) |
//! | `workflow` | linear, or encoded with one of the library's encodings | `u16` ([`MAX_WORKFLOWS`]) |
//! | `output` | what the fragment stage writes: opaque, blended alpha, a transparency method's form | `u16` |
//! | `lights` | `(configuration slot, count)` per light configuration in use | [`MAX_LIGHT_CONFIGS`] per variant, slots < 65,535, counts ≤ [`MAX_EXACT_COUNT`] or [`Count::Dynamic`] |
//!
//! ```
//! use glaze_key::{Count, LightKey, VariantKey};
//! let lights = LightKey::new([(4, Count::Exact(2)), (0, Count::Exact(1)), (9, Count::Dynamic)]).unwrap();
//! let key = VariantKey::new(3, 5, lights);
//! assert_eq!(key.lights.iter().collect::<Vec<_>>(),
//!            [(0, Count::Exact(1)), (4, Count::Exact(2)), (9, Count::Dynamic)]);
//! assert_eq!(std::mem::size_of::<VariantKey>(), 64);
//! ```

use std::fmt;
use std::hash::{Hash, Hasher};

/// Lights of one scene that cast shadows: each has a map (a layer of the
/// frame's maps) and an entry of the variants' `glaze_shadows` array —
/// six of each for a light with a cube of maps; a scene with more is told
/// so at the light past it.
pub const MAX_SHADOWED_LIGHTS: usize = 8;

/// The most maps one shadowed light has (a cube's six faces).
pub const MAX_MAPS_PER_LIGHT: usize = 6;

/// `glaze_shadows`' length: every shadowed light a cube.
pub const MAX_SHADOW_ENTRIES: usize = MAX_SHADOWED_LIGHTS * MAX_MAPS_PER_LIGHT;

/// Distinct light configurations one variant can hold. Twelve entries
/// make the key exactly one 64-byte cache line; a scene that mixes more
/// configurations in one draw is told so (`KeyError::TooManyConfigs`).
pub const MAX_LIGHT_CONFIGS: usize = 12;

/// Light configurations a library can declare: a slot is stored in 16
/// bits and `u16::MAX` is never a slot.
pub const MAX_SLOTS: usize = u16::MAX as usize;

/// The largest exact count a key can store (16 bits, `u16::MAX` meaning
/// dynamic). The specialisation policy keeps exact counts far lower.
pub const MAX_EXACT_COUNT: u32 = u16::MAX as u32 - 1;

const DYNAMIC_BITS: u32 = u16::MAX as u32;

/// Default specialisation threshold: a kind with at most this many lights
/// in a scene gets a variant with its counts as compile-time constants,
/// more get the dynamic variant. See docs/performance.md for what the
/// choice costs.
pub const DEFAULT_SPECIALIZE_UP_TO: u32 = 8;

/// The largest threshold a material or a build may set. Exact lights live
/// in a uniform array: 256 of the largest shipped light struct (64 bytes)
/// fill 16 KiB, the uniform binding size every WebGPU/WebGL2 device
/// offers; a larger struct is checked per variant against 64 KiB.
pub const MAX_SPECIALIZE_UP_TO: u32 = 256;

/// How many lights of one configuration a variant is compiled for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Count {
    /// A compile-time constant: the loop runs exactly this many times.
    Exact(u32),
    /// Read at run time: the lights are in a storage buffer and the loop
    /// runs to a count the runtime writes.
    Dynamic,
}

impl Count {
    pub fn is_dynamic(self) -> bool {
        self == Self::Dynamic
    }

    /// The exact count, `None` when dynamic.
    pub fn exact(self) -> Option<u32> {
        match self {
            Self::Exact(n) => Some(n),
            Self::Dynamic => None,
        }
    }
}

impl fmt::Display for Count {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Exact(n) => write!(f, "{n}"),
            Self::Dynamic => f.write_str("dynamic"),
        }
    }
}

/// In JSON a count is a number, or the string `"dynamic"`.
impl serde::Serialize for Count {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Self::Exact(n) => s.serialize_u32(*n),
            Self::Dynamic => s.serialize_str("dynamic"),
        }
    }
}

impl<'de> serde::Deserialize<'de> for Count {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl serde::de::Visitor<'_> for V {
            type Value = Count;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a light count or \"dynamic\"")
            }
            fn visit_u64<E: serde::de::Error>(self, v: u64) -> Result<Count, E> {
                u32::try_from(v)
                    .map(Count::Exact)
                    .map_err(|_| E::custom(format!("light count {v} is too large")))
            }
            fn visit_i64<E: serde::de::Error>(self, v: i64) -> Result<Count, E> {
                u64::try_from(v)
                    .map_err(|_| E::custom(format!("light count {v} is negative")))
                    .and_then(|v| self.visit_u64(v))
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Count, E> {
                if v == "dynamic" {
                    Ok(Count::Dynamic)
                } else {
                    Err(E::custom(format!(
                        "`{v}` is not a light count (a number or \"dynamic\")"
                    )))
                }
            }
        }
        d.deserialize_any(V)
    }
}

/// A variant that does not fit a key: the number and the limit.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KeyError {
    #[error(
        "{count} light configurations are in use at once; a variant holds at most {MAX_LIGHT_CONFIGS}"
    )]
    TooManyConfigs { count: usize },
    #[error("light configuration slot {slot} is past the key's {MAX_SLOTS} slots")]
    SlotOutOfRange { slot: usize },
    #[error("an exact count of {count} lights is past the key's limit of {MAX_EXACT_COUNT}")]
    CountTooLarge { count: u32 },
    #[error("light configuration slot {slot} is listed twice")]
    DuplicateSlot { slot: usize },
    #[error("encoding index {index} is past the key's {} workflows", MAX_WORKFLOWS)]
    WorkflowOutOfRange { index: usize },
    #[error("material index {index} is past the key's limit of {}", u32::MAX)]
    MaterialOutOfRange { index: usize },
    #[error(
        "the feature axes span {space} combinations; a key holds at most {} (2^64 - 1)",
        u64::MAX
    )]
    FeatureSpaceTooLarge { space: String },
}

/// The light configurations of a variant and how many lights of each it
/// is compiled for, sorted by slot. Configurations with no lights are
/// absent; unused entries are zero (no real entry is zero: its count is
/// at least 1 or dynamic).
#[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default)]
#[repr(C)]
pub struct LightKey {
    entries: [u32; MAX_LIGHT_CONFIGS],
}

impl LightKey {
    /// No lights.
    pub const NONE: Self = Self {
        entries: [0; MAX_LIGHT_CONFIGS],
    };

    /// From `(slot, count)` pairs in any order; `Exact(0)` entries are
    /// dropped. Allocates nothing (a runtime calls it every frame).
    pub fn new(entries: impl IntoIterator<Item = (usize, Count)>) -> Result<Self, KeyError> {
        let mut key = Self::NONE;
        let mut len = 0usize;
        let mut extra = 0usize;
        for (slot, count) in entries {
            let bits = match count {
                Count::Exact(0) => continue,
                Count::Dynamic => DYNAMIC_BITS,
                Count::Exact(n) if n > MAX_EXACT_COUNT => {
                    return Err(KeyError::CountTooLarge { count: n });
                }
                Count::Exact(n) => n,
            };
            if slot >= MAX_SLOTS {
                return Err(KeyError::SlotOutOfRange { slot });
            }
            if len == MAX_LIGHT_CONFIGS {
                // Keep counting, to say how many there are.
                extra += 1;
                continue;
            }
            let entry = ((slot as u32) << 16) | bits;
            // Insertion into the sorted prefix.
            let at = key.entries[..len].partition_point(|e| (e >> 16) < slot as u32);
            if at < len && key.entries[at] >> 16 == slot as u32 {
                return Err(KeyError::DuplicateSlot { slot });
            }
            key.entries.copy_within(at..len, at + 1);
            key.entries[at] = entry;
            len += 1;
        }
        if extra > 0 {
            return Err(KeyError::TooManyConfigs {
                count: MAX_LIGHT_CONFIGS + extra,
            });
        }
        Ok(key)
    }

    /// `(slot, count)` in slot order.
    pub fn iter(&self) -> impl Iterator<Item = (usize, Count)> + '_ {
        self.entries.iter().take_while(|e| **e != 0).map(|e| {
            let slot = (e >> 16) as usize;
            let count = match e & 0xFFFF {
                DYNAMIC_BITS => Count::Dynamic,
                n => Count::Exact(n),
            };
            (slot, count)
        })
    }

    /// The count of one slot (`Exact(0)` when absent).
    pub fn get(&self, slot: usize) -> Count {
        self.iter()
            .find(|(s, _)| *s == slot)
            .map_or(Count::Exact(0), |(_, c)| c)
    }

    pub fn len(&self) -> usize {
        self.entries.iter().take_while(|e| **e != 0).count()
    }

    pub fn is_empty(&self) -> bool {
        self.entries[0] == 0
    }

    pub fn has_dynamic(&self) -> bool {
        self.iter().any(|(_, c)| c.is_dynamic())
    }
}

impl fmt::Debug for LightKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_map().entries(self.iter()).finish()
    }
}

/// A feature value index that stands for every value of its axis: the
/// axis is read at run time (an ubershader's dynamic axis). It packs as
/// digit 0, and a key holding one has [`VariantKey::ANY_FEATURES`] set, so
/// it never equals a key of fixed values.
pub const ANY_VALUE: usize = usize::MAX;

/// The most fragment output forms a key can name: `output`'s low 15 bits
/// (its top bit is [`VariantKey::ANY_FEATURES`]).
pub const MAX_OUTPUT_FORMS: u16 = VariantKey::ANY_FEATURES;

/// Identifies a variant. See the crate docs for each field's capacity.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
#[repr(C)]
pub struct VariantKey {
    pub features: u64,
    pub material: u32,
    /// The workflow: 0 is linear (light sums in linear values); `1 + e`
    /// is the encoded workflow with encoding `e` (library.toml's
    /// `[encodings]` in name order), which changes the code.
    pub workflow: u16,
    /// What the fragment stage writes (`glaze_graph::FragmentOutput`'s
    /// index, below [`MAX_OUTPUT_FORMS`]): 0 is opaque, the colour with
    /// alpha 1; the top bit marks an ubershader ([`Self::ANY_FEATURES`]).
    pub output: u16,
    pub lights: LightKey,
}

/// Workflows a key can name: linear and one per encoding, so a library
/// declares at most `MAX_WORKFLOWS - 1` encodings.
pub const MAX_WORKFLOWS: usize = u16::MAX as usize;

/// Where a variant's light sums happen: in linear values (the encode pass
/// encodes the frame), or encoded per light term with one of the
/// library's encodings (by index in `[encodings]`' name order; the
/// library names it: `glaze_template::Library::workflow_label`). A key's
/// `workflow` field is [`Workflow::index`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Workflow {
    #[default]
    Linear,
    Encoded(u16),
}

impl Workflow {
    /// The encoded workflow with encoding `index`, checked against the
    /// key's capacity.
    pub fn encoded(index: usize) -> Result<Self, KeyError> {
        if index + 1 < MAX_WORKFLOWS {
            Ok(Self::Encoded(index as u16))
        } else {
            Err(KeyError::WorkflowOutOfRange { index })
        }
    }

    /// The key's `workflow` field: 0 linear, `1 + e` encoded with `e`.
    pub fn index(self) -> u16 {
        match self {
            Self::Linear => 0,
            // `encoded` keeps `e + 1` within u16.
            Self::Encoded(e) => e + 1,
        }
    }

    /// The workflow a key's `workflow` field names.
    pub fn from_index(index: u16) -> Self {
        match index {
            0 => Self::Linear,
            i => Self::Encoded(i - 1),
        }
    }

    /// The encoding's index, in the encoded workflow.
    pub fn encoding(self) -> Option<usize> {
        match self {
            Self::Linear => None,
            Self::Encoded(e) => Some(e as usize),
        }
    }
}

const _: () = assert!(std::mem::size_of::<VariantKey>() == 64);

impl VariantKey {
    pub fn new(material: u32, features: u64, lights: LightKey) -> Self {
        Self {
            features,
            material,
            workflow: 0,
            output: 0,
            lights,
        }
    }

    /// The same variant in another workflow.
    pub fn with_workflow(self, workflow: Workflow) -> Self {
        Self {
            workflow: workflow.index(),
            ..self
        }
    }

    /// The workflow the key's `workflow` field names.
    pub fn workflow(&self) -> Workflow {
        Workflow::from_index(self.workflow)
    }

    /// `output`'s bit for a variant whose dynamic feature axes are read
    /// at run time (their digits in `features` are 0).
    pub const ANY_FEATURES: u16 = 0x8000;

    /// The same variant writing another fragment output form (an index
    /// below [`MAX_OUTPUT_FORMS`]; whether features are any is kept).
    pub fn with_output(self, output: u16) -> Self {
        debug_assert!(output < MAX_OUTPUT_FORMS, "form index {output}");
        Self {
            output: (self.output & Self::ANY_FEATURES) | (output & !Self::ANY_FEATURES),
            ..self
        }
    }

    /// The fragment output form's index (`output` without its top bit).
    pub fn form(&self) -> u16 {
        self.output & !Self::ANY_FEATURES
    }

    /// Whether this is an ubershader's key: some feature axes are read at
    /// run time.
    pub fn any_features(&self) -> bool {
        self.output & Self::ANY_FEATURES != 0
    }

    /// The same key marked as an ubershader's.
    pub fn with_any_features(self) -> Self {
        Self {
            output: self.output | Self::ANY_FEATURES,
            ..self
        }
    }

    /// A material index as a key field, checked.
    pub fn material_index(index: usize) -> Result<u32, KeyError> {
        u32::try_from(index).map_err(|_| KeyError::MaterialOutOfRange { index })
    }
}

/// Sorted by material, then features, workflow, output and lights: the
/// manifest's order.
impl Ord for VariantKey {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        (
            self.material,
            self.features,
            self.workflow,
            self.output,
            self.lights,
        )
            .cmp(&(
                other.material,
                other.features,
                other.workflow,
                other.output,
                other.lights,
            ))
    }
}

impl PartialOrd for VariantKey {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

/// Three words: the features, and the material with the twelve light
/// entries folded into two by rotations (independent XORs, so the fold
/// costs no multiply latency). FxHash chains one multiply per word, so
/// three words instead of eight take the hash from ~8 to ~3 ns. Keys that
/// fold alike only share a bucket: equality still compares all 64 bytes.
impl Hash for VariantKey {
    #[inline]
    fn hash<H: Hasher>(&self, state: &mut H) {
        let e = &self.lights.entries;
        let w = |i: usize| e[i] as u64 | (e[i + 1] as u64) << 32;
        let a = w(0) ^ w(4).rotate_left(21) ^ w(8).rotate_left(42);
        let b = w(2) ^ w(6).rotate_left(21) ^ w(10).rotate_left(42);
        state.write_u64(self.features);
        state.write_u64(
            a ^ (self.material as u64).rotate_left(13)
                ^ (self.workflow as u64 | (self.output as u64) << 16).rotate_left(45),
        );
        state.write_u64(b);
    }
}

/// The radix of each feature axis (its number of values), first axis the
/// most significant digit. Built only when the whole space fits in a u64.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FeatureRadices {
    radices: Vec<u64>,
}

impl FeatureRadices {
    /// Checks that every combination of values has its own number.
    pub fn new(radices: impl IntoIterator<Item = usize>) -> Result<Self, KeyError> {
        let radices: Vec<u64> = radices.into_iter().map(|r| r as u64).collect();
        match Self::space(&radices) {
            Some(_) => Ok(Self { radices }),
            None => Err(KeyError::FeatureSpaceTooLarge {
                space: Self::describe_space(&radices),
            }),
        }
    }

    /// The number of combinations, `None` past `u64::MAX`.
    pub fn space(radices: &[u64]) -> Option<u64> {
        radices.iter().try_fold(1u64, |acc, r| acc.checked_mul(*r))
    }

    /// The exact number of combinations as decimal text, however large.
    pub fn describe_space(radices: &[u64]) -> String {
        // Schoolbook multiplication in base 10^9.
        let mut digits: Vec<u64> = vec![1];
        for &r in radices {
            let mut carry = 0u128;
            for d in digits.iter_mut() {
                let v = *d as u128 * r as u128 + carry;
                *d = (v % 1_000_000_000) as u64;
                carry = v / 1_000_000_000;
            }
            while carry > 0 {
                digits.push((carry % 1_000_000_000) as u64);
                carry /= 1_000_000_000;
            }
        }
        let mut s = digits.last().copied().unwrap_or(0).to_string();
        for d in digits.iter().rev().skip(1) {
            s.push_str(&format!("{d:09}"));
        }
        s
    }

    pub fn len(&self) -> usize {
        self.radices.len()
    }

    pub fn is_empty(&self) -> bool {
        self.radices.is_empty()
    }

    /// Value indices (one per axis, each below its radix, or
    /// [`ANY_VALUE`], packed as 0) → the number.
    #[inline]
    pub fn pack(&self, values: &[usize]) -> u64 {
        debug_assert_eq!(values.len(), self.radices.len());
        self.radices.iter().zip(values).fold(0u64, |acc, (r, v)| {
            acc * r + if *v == ANY_VALUE { 0 } else { *v as u64 }
        })
    }

    /// As [`pack`](Self::pack), each axis where `dynamic` is true taken
    /// as [`ANY_VALUE`]: the features of the ubershader serving `values`.
    #[inline]
    pub fn pack_static(&self, values: &[usize], dynamic: &[bool]) -> u64 {
        debug_assert_eq!(values.len(), self.radices.len());
        self.radices
            .iter()
            .zip(values)
            .zip(dynamic)
            .fold(0u64, |acc, ((r, v), d)| {
                acc * r + if *d || *v == ANY_VALUE { 0 } else { *v as u64 }
            })
    }

    /// The inverse of [`pack`](Self::pack).
    pub fn unpack(&self, mut packed: u64) -> Vec<usize> {
        let mut out = vec![0; self.radices.len()];
        for (i, r) in self.radices.iter().enumerate().rev() {
            out[i] = (packed % r) as usize;
            packed /= r;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::HashSet;

    #[test]
    fn light_keys_sort_drop_zero_counts_and_round_trip() {
        let k = LightKey::new([
            (7, Count::Dynamic),
            (2, Count::Exact(0)),
            (1, Count::Exact(3)),
        ])
        .unwrap();
        assert_eq!(
            k.iter().collect::<Vec<_>>(),
            [(1, Count::Exact(3)), (7, Count::Dynamic)]
        );
        assert_eq!(k.get(7), Count::Dynamic);
        assert_eq!(k.get(2), Count::Exact(0));
        assert_eq!(k.len(), 2);
        assert!(LightKey::new([]).unwrap().is_empty());
    }

    #[test]
    fn workflows_round_trip_through_the_key_and_the_last_index_is_refused() {
        for w in [
            Workflow::Linear,
            Workflow::Encoded(0),
            Workflow::encoded(MAX_WORKFLOWS - 2).unwrap(),
        ] {
            let k = VariantKey::new(1, 2, LightKey::NONE).with_workflow(w);
            assert_eq!(k.workflow(), w);
            assert_eq!(Workflow::from_index(w.index()), w);
        }
        assert_eq!(
            Workflow::encoded(MAX_WORKFLOWS - 1),
            Err(KeyError::WorkflowOutOfRange {
                index: MAX_WORKFLOWS - 1
            })
        );
        assert_ne!(
            VariantKey::new(0, 0, LightKey::NONE),
            VariantKey::new(0, 0, LightKey::NONE).with_workflow(Workflow::Encoded(0))
        );
    }

    #[test]
    fn an_ubershader_key_never_equals_a_key_of_fixed_values() {
        let r = FeatureRadices::new([2, 4]).unwrap();
        let fixed = VariantKey::new(0, r.pack(&[1, 0]), LightKey::NONE).with_output(3);
        let any = VariantKey::new(0, r.pack(&[1, ANY_VALUE]), LightKey::NONE)
            .with_output(3)
            .with_any_features();
        assert_eq!(fixed.features, any.features);
        assert_ne!(fixed, any);
        assert!(any.any_features() && !fixed.any_features());
        assert_eq!((any.form(), fixed.form()), (3, 3));
        // Another form keeps the mark.
        assert!(any.with_output(1).any_features());
        assert_eq!(any.with_output(1).form(), 1);
    }

    #[test]
    fn slot_zero_with_one_light_is_not_an_empty_entry() {
        let k = LightKey::new([(0, Count::Exact(1))]).unwrap();
        assert_eq!(k.iter().collect::<Vec<_>>(), [(0, Count::Exact(1))]);
        assert_ne!(k, LightKey::NONE);
    }

    #[test]
    fn over_capacity_keys_are_errors_with_the_number() {
        let many = (0..13).map(|s| (s, Count::Exact(1)));
        assert_eq!(
            LightKey::new(many),
            Err(KeyError::TooManyConfigs { count: 13 })
        );
        assert_eq!(
            LightKey::new([(MAX_SLOTS, Count::Exact(1))]),
            Err(KeyError::SlotOutOfRange { slot: MAX_SLOTS })
        );
        assert_eq!(
            LightKey::new([(0, Count::Exact(MAX_EXACT_COUNT + 1))]),
            Err(KeyError::CountTooLarge {
                count: MAX_EXACT_COUNT + 1
            })
        );
        assert!(LightKey::new([(0, Count::Exact(MAX_EXACT_COUNT))]).is_ok());
        assert_eq!(
            LightKey::new([(3, Count::Exact(1)), (3, Count::Exact(2))]),
            Err(KeyError::DuplicateSlot { slot: 3 })
        );
    }

    #[test]
    fn feature_space_past_u64_is_an_error_with_its_exact_size() {
        let e = FeatureRadices::new([2usize; 65]).unwrap_err();
        assert_eq!(
            e,
            KeyError::FeatureSpaceTooLarge {
                space: "36893488147419103232".into()
            }
        );
        // 63 booleans and a 2-valued axis: exactly 2^64, one too many.
        assert!(FeatureRadices::new([2usize; 64]).is_err());
        assert!(FeatureRadices::new([2usize; 63]).is_ok());
        assert_eq!(FeatureRadices::describe_space(&[]), "1");
        assert_eq!(FeatureRadices::describe_space(&[3, 5]), "15");
    }

    #[test]
    fn thirty_three_boolean_features_give_distinct_keys() {
        // The regression: a u32 feature number wrapped at 33 booleans.
        let r = FeatureRadices::new([2usize; 33]).unwrap();
        let mut a = vec![0; 33];
        let b = vec![0; 33];
        a[0] = 1;
        assert_ne!(r.pack(&a), r.pack(&b));
        assert_eq!(r.pack(&a), 1 << 32);
    }

    #[test]
    fn counts_serialise_as_numbers_or_dynamic() {
        let v = serde_json::to_string(&[Count::Exact(3), Count::Dynamic]).unwrap();
        assert_eq!(v, r#"[3,"dynamic"]"#);
        let back: Vec<Count> = serde_json::from_str(&v).unwrap();
        assert_eq!(back, [Count::Exact(3), Count::Dynamic]);
        assert!(serde_json::from_str::<Count>("\"many\"").is_err());
        assert!(serde_json::from_str::<Count>("-1").is_err());
    }

    proptest::proptest! {
        #[test]
        fn packing_round_trips(radices in proptest::collection::vec(1usize..7, 0..20), seed in proptest::num::u64::ANY) {
            let r = FeatureRadices::new(radices.iter().copied()).unwrap();
            let mut s = seed;
            let values: Vec<usize> = radices.iter().map(|&x| { let v = (s % x as u64) as usize; s = s.rotate_left(7) ^ 0x9e37; v }).collect();
            proptest::prop_assert_eq!(r.unpack(r.pack(&values)), values);
        }

        /// Distinct light sets give distinct keys and distinct hashes
        /// inputs (the hash writes every entry).
        #[test]
        fn distinct_light_sets_give_distinct_keys(sets in proptest::collection::vec(proptest::collection::btree_map(0usize..40, 0u32..6, 0..6), 1..30)) {
            let mut seen: HashSet<VariantKey> = HashSet::new();
            let mut distinct: HashSet<Vec<(usize, u32)>> = HashSet::new();
            for s in &sets {
                let entries: Vec<(usize, u32)> = s.iter().filter(|(_, c)| **c > 0).map(|(a, b)| (*a, *b)).collect();
                let lights = LightKey::new(entries.iter().map(|(a, c)| (*a, if *c == 5 { Count::Dynamic } else { Count::Exact(*c) }))).unwrap();
                seen.insert(VariantKey::new(0, 0, lights));
                distinct.insert(entries);
            }
            proptest::prop_assert_eq!(seen.len(), distinct.len());
        }
    }
}
