//! Variants that differ only in their light counts share a *shape*: the
//! same text but for the declarations of their count constants
//! (`VariantCode::counts`). naga's WGSL parser is nearly all of a
//! variant's cost, so a build parses each shape once — with sentinel
//! counts — and makes each variant's module from the shape's IR by setting
//! its counts: the constants' values and the lengths of the arrays they
//! size. The module is then validated whole, like a parsed one.
//!
//! The shape's key is the text around the declarations, so variants whose
//! text spells a count elsewhere simply have shapes of their own. Within a
//! shape, the emitter names the constants rather than spelling their values
//! (array lengths, loop bounds); the parse checks what it can of that: a shape whose IR holds a
//! sentinel anywhere but those places, or sizes a struct member or an
//! array element by one, is not used, and its variants parse their own
//! text. tests/variants.rs checks, over the shipped materials and many
//! counts, that the module made here writes (through naga's WGSL backend)
//! exactly what parsing the variant's own text gives.

use std::collections::HashMap;
use std::num::NonZeroU32;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};

use glaze_graph::VariantCode;
use naga::{ArraySize, Expression, Handle, Literal, Type, TypeInner};

/// The sentinel of count `i` is `SENTINEL + i`: values no generated text
/// spells (checked per shape, see `Shape::parse`).
const SENTINEL: u32 = 61_417;

/// A shape, parsed once (`None`: it could not be used); shared so that the
/// map's lock is not held while it is parsed.
type Cell = Arc<OnceLock<Option<Shape>>>;

/// Parsed shapes, shared by the threads that compile a run of light
/// combinations (`build` gives each run its own) or by one
/// `CompileContext`. Each is parsed once: a thread that asks for a shape
/// another is parsing waits for it.
#[derive(Debug, Default)]
pub struct Shapes {
    map: Mutex<HashMap<u128, Cell>>,
    parsed: AtomicUsize,
    /// Compiling one variant alone: keeping its shape would only cost a
    /// copy of its module.
    alone: bool,
}

impl Shapes {
    /// For compiling a single variant (`compile_variant`): every variant
    /// is parsed from its own text, nothing is kept.
    pub fn alone() -> Self {
        Shapes {
            alone: true,
            ..Default::default()
        }
    }

    /// `code`'s module: its shape's IR with `code`'s counts, not yet
    /// validated. `None` where the shape cannot be used (it does not parse,
    /// or its IR depends on a count beyond the places set here): the caller
    /// parses `code.wgsl` itself, which also locates any error.
    pub fn module(&self, code: &VariantCode) -> Option<naga::Module> {
        // Without count constants a shape is one text: nothing to share
        // (equal texts are validated once by the build anyway).
        if code.counts.is_empty() || self.alone {
            return None;
        }
        let cell = {
            let mut map = self.map.lock().ok()?;
            map.entry(shape_key(code)).or_default().clone()
        };
        let shape = cell.get_or_init(|| {
            self.parsed.fetch_add(1, Ordering::Relaxed);
            Shape::parse(code)
        });
        shape.as_ref()?.instantiate(code)
    }

    /// Counts a variant parsed from its own text (no usable shape).
    pub(crate) fn note_parsed(&self) {
        self.parsed.fetch_add(1, Ordering::Relaxed);
    }

    /// How many shader texts this build parsed: one per shape, and the
    /// variants parsed from their own text.
    pub fn parsed(&self) -> usize {
        self.parsed.load(Ordering::Relaxed)
    }
}

/// What identifies a shape: the text around the count declarations, and
/// the constants' names.
fn shape_key(code: &VariantCode) -> u128 {
    let mut h = xxhash_rust::xxh3::Xxh3::new();
    h.update(&code.wgsl.as_bytes()[..code.counts_at.start]);
    for c in &code.counts {
        h.update(c.name.as_bytes());
        h.update(&[0]);
    }
    h.update(&[0xff]);
    h.update(&code.wgsl.as_bytes()[code.counts_at.end..]);
    h.digest128()
}

#[derive(Debug)]
struct Shape {
    module: naga::Module,
    /// The initialiser of each count constant, in `VariantCode::counts`
    /// order.
    inits: Vec<Handle<Expression>>,
    /// Each array type sized by a count: `(count index, type)`.
    arrays: Vec<(usize, Handle<Type>)>,
}

/// An integer (or integral float) literal's value, if it fits a `u32`.
fn literal_u32(l: &Literal) -> Option<u32> {
    match *l {
        Literal::U32(v) => Some(v),
        Literal::I32(v) => u32::try_from(v).ok(),
        Literal::U64(v) => u32::try_from(v).ok(),
        Literal::I64(v) | Literal::AbstractInt(v) => u32::try_from(v).ok(),
        Literal::F32(v) if v.fract() == 0.0 && v >= 0.0 && v <= u32::MAX as f32 => Some(v as u32),
        Literal::F64(v) | Literal::AbstractFloat(v)
            if v.fract() == 0.0 && v >= 0.0 && v <= u32::MAX as f64 =>
        {
            Some(v as u32)
        }
        _ => None,
    }
}

impl Shape {
    fn parse(code: &VariantCode) -> Option<Shape> {
        let n = code.counts.len() as u32;
        let sentinels: Vec<u32> = (0..n).map(|i| SENTINEL + i).collect();
        let module = naga::front::wgsl::parse_str(&code.with_counts(&sentinels)).ok()?;
        let sentinel = |v: u32| (SENTINEL..SENTINEL + n).contains(&v).then(|| v - SENTINEL);
        let holds_sentinel = |e: &Expression| matches!(e, Expression::Literal(l) if literal_u32(l).and_then(sentinel).is_some());
        let mut inits = Vec::with_capacity(code.counts.len());
        for (i, c) in code.counts.iter().enumerate() {
            let (_, k) = module
                .constants
                .iter()
                .find(|(_, k)| k.name.as_deref() == Some(c.name.as_str()))?;
            if module.global_expressions[k.init] != Expression::Literal(Literal::U32(sentinels[i]))
            {
                return None;
            }
            inits.push(k.init);
        }
        if module
            .global_expressions
            .iter()
            .any(|(h, e)| !inits.contains(&h) && holds_sentinel(e))
        {
            return None;
        }
        let functions = module.functions.iter().map(|(_, f)| f);
        for f in functions.chain(module.entry_points.iter().map(|e| &e.function)) {
            if f.expressions.iter().any(|(_, e)| holds_sentinel(e)) {
                return None;
            }
        }
        let mut arrays = Vec::new();
        for (h, t) in module.types.iter() {
            if let TypeInner::Array {
                size: ArraySize::Constant(s),
                ..
            } = t.inner
                && let Some(i) = sentinel(s.get())
            {
                arrays.push((i as usize, h));
            }
        }
        // A struct holding such an array, or an array of them, has a size
        // computed from the sentinel: not set here, so not used.
        let sized = |ty: Handle<Type>| arrays.iter().any(|&(_, a)| a == ty);
        for (_, t) in module.types.iter() {
            match &t.inner {
                TypeInner::Struct { members, .. } if members.iter().any(|m| sized(m.ty)) => {
                    return None;
                }
                TypeInner::Array { base, .. } | TypeInner::BindingArray { base, .. }
                    if sized(*base) =>
                {
                    return None;
                }
                _ => {}
            }
        }
        Some(Shape {
            module,
            inits,
            arrays,
        })
    }

    fn instantiate(&self, code: &VariantCode) -> Option<naga::Module> {
        let mut m = self.module.clone();
        for (c, &init) in code.counts.iter().zip(&self.inits) {
            m.global_expressions[init] = Expression::Literal(Literal::U32(c.value));
        }
        for &(i, h) in &self.arrays {
            let TypeInner::Array { base, stride, .. } = m.types[h].inner else {
                return None;
            };
            let ty = Type {
                name: m.types[h].name.clone(),
                inner: TypeInner::Array {
                    base,
                    size: ArraySize::Constant(NonZeroU32::new(code.counts[i].value)?),
                    stride,
                },
            };
            // The arena holds each type once: an equal type elsewhere
            // would merge with this one.
            if m.types.get(&ty).is_some() {
                return None;
            }
            m.types.replace(h, ty);
        }
        Some(m)
    }
}
