//! How a variant's lights reach it: one binding per light kind with
//! lights, exact or dynamic, and the loops over each configuration.
//!
//! - **Exact**: `array<S, LIGHT_COUNT_K>` in a uniform; every
//!   configuration loops over a range of compile-time constants (the
//!   seed's MAXLIGHTS).
//! - **Dynamic**: a storage buffer `{ counts: array<u32, C>, lights:
//!   array<S> }` with one count per configuration of the kind present in
//!   the variant (slot order) and the lights after it; each configuration
//!   loops to the counts the runtime wrote, so any number of lights draws
//!   with one variant.

use std::fmt::Write;

use glaze_key::Count;
use glaze_template::Library;

/// A light count that is a compile-time constant of the variant: the
/// length of an exact binding's array and its loop's bound. The rest of the
/// variant's text names it rather than spelling its value, so variants that
/// differ only in these values differ only in their declarations
/// ([`count_declarations`]) — the compiler parses one of them and sets the
/// values in naga's IR for the others. (Where several configurations of a
/// kind share one array, their loops' sub-ranges are literals: such
/// variants differ in more than the declarations, and each is parsed.)
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct CountConstant {
    pub name: String,
    pub value: u32,
}

/// The WGSL declarations of count constants, as every variant has them.
pub fn count_declarations(counts: &[CountConstant]) -> String {
    let mut s = String::new();
    for c in counts {
        let _ = writeln!(s, "const {}: u32 = {}u;", c.name, c.value);
    }
    if !s.is_empty() {
        s.push('\n');
    }
    s
}

/// How one light kind reaches a variant (group 0, binding `1 + kind`).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct LightBinding {
    /// Index of the kind in `Library::lights`.
    pub kind: usize,
    pub binding: u32,
    /// The kind's configurations in the variant, `(slot, count)` in slot
    /// order. In a dynamic binding this is also the order of `counts`.
    pub configs: Vec<(usize, Count)>,
    /// A storage buffer with counts at run time, else a uniform array.
    pub dynamic: bool,
    /// The length of the uniform array (exact bindings; 0 when dynamic).
    pub len: u32,
}

impl LightBinding {
    /// Every kind with lights in the variant, in library order.
    pub(crate) fn plan(library: &Library, lights: &[(usize, Count)]) -> Vec<LightBinding> {
        let mut out: Vec<LightBinding> = Vec::new();
        for &(slot, count) in lights {
            let kind = library.configs[slot].kind;
            let b = match out.iter_mut().find(|b| b.kind == kind) {
                Some(b) => b,
                None => {
                    out.push(LightBinding {
                        kind,
                        binding: 1 + kind as u32,
                        configs: Vec::new(),
                        dynamic: false,
                        len: 0,
                    });
                    out.last_mut().expect("just pushed")
                }
            };
            b.configs.push((slot, count));
        }
        for b in &mut out {
            b.configs.sort_by_key(|(s, _)| *s);
            b.dynamic = b.configs.iter().any(|(_, c)| c.is_dynamic());
            b.len = if b.dynamic {
                0
            } else {
                b.configs.iter().filter_map(|(_, c)| c.exact()).sum()
            };
        }
        out.sort_by_key(|b| b.kind);
        out
    }

    /// The storage struct of a dynamic binding.
    pub fn storage_struct(kind_name: &str) -> String {
        format!("glaze_lights_{kind_name}")
    }

    /// Declarations before the bindings: the count constant of an exact
    /// binding, the wrapper struct of a dynamic one.
    pub(crate) fn write_types(&self, library: &Library, out: &mut String) {
        let kind = &library.lights[self.kind];
        if !self.dynamic {
            return;
        }
        let _ = writeln!(
            out,
            "\n// Lights of kind `{}` at run time: one count per configuration, then the lights.\nstruct {} {{\n    counts: array<u32, {}>,\n    lights: array<{}>,\n}}",
            kind.name,
            Self::storage_struct(&kind.name),
            self.configs.len(),
            kind.struct_name
        );
    }

    /// The compile-time length of an exact binding's array.
    pub(crate) fn count_constant(&self, library: &Library) -> Option<CountConstant> {
        (!self.dynamic).then(|| CountConstant {
            name: format!(
                "LIGHT_COUNT_{}",
                library.lights[self.kind].name.to_uppercase()
            ),
            value: self.len,
        })
    }

    pub(crate) fn declaration(&self, library: &Library) -> String {
        let kind = &library.lights[self.kind];
        if self.dynamic {
            format!(
                "@group(0) @binding({}) var<storage, read> lights_{}: {};\n",
                self.binding,
                kind.name,
                Self::storage_struct(&kind.name)
            )
        } else {
            format!(
                "@group(0) @binding({}) var<uniform> lights_{}: array<{}, LIGHT_COUNT_{}>;\n",
                self.binding,
                kind.name,
                kind.struct_name,
                kind.name.to_uppercase()
            )
        }
    }

    /// The loop header over the `j`-th configuration's lights (exact
    /// bindings).
    pub(crate) fn loop_bounds(&self, library: &Library, j: usize) -> String {
        let kind = &library.lights[self.kind].name;
        let start: u32 = self.configs[..j]
            .iter()
            .filter_map(|(_, c)| c.exact())
            .sum();
        let end = start + self.configs[j].1.exact().unwrap_or(0);
        // A configuration that fills its kind's array loops to the count
        // constant, as the seed's MAXLIGHTS.
        if start == 0 && end == self.len {
            format!(
                "var i = 0u; i < LIGHT_COUNT_{}; i += 1u",
                kind.to_uppercase()
            )
        } else {
            format!("var i = {start}u; i < {end}u; i += 1u")
        }
    }

    /// The first index and the end of the `j`-th configuration's lights
    /// in a dynamic binding: sums of the counts before it.
    pub(crate) fn dynamic_range(&self, library: &Library, j: usize) -> (String, String) {
        let kind = &library.lights[self.kind].name;
        let count = |k: usize| match self.configs[k].1 {
            Count::Exact(n) => format!("{n}u"),
            Count::Dynamic => format!("lights_{kind}.counts[{k}]"),
        };
        let start = if j == 0 {
            "0u".to_string()
        } else {
            (0..j).map(count).collect::<Vec<_>>().join(" + ")
        };
        let end = if j == 0 {
            count(0)
        } else {
            format!("{start} + {}", count(j))
        };
        (start, end)
    }

    /// The expression of the `i`-th light.
    pub(crate) fn element(&self, library: &Library) -> String {
        let kind = &library.lights[self.kind].name;
        if self.dynamic {
            format!("lights_{kind}.lights[i]")
        } else {
            format!("lights_{kind}[i]")
        }
    }
}
