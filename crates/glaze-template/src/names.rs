//! Names glaze writes into every generated shader, and the names WGSL
//! keeps for itself: what a template, a material or library.toml may not
//! use, checked where the user wrote the name.

/// A generated variant's vertex entry point (and every full-screen
/// pass's).
pub const VERTEX_ENTRY: &str = "vs_main";
/// A generated variant's fragment entry point.
pub const FRAGMENT_ENTRY: &str = "fs_main";
/// The fragment entry point the runtime adds on GL, bit-casting the
/// colour into an `Rgba32Uint` target.
pub const BITS_ENTRY: &str = "fs_main_bits";
/// The float entry point added beside it (a half-float target).
pub const FLOAT_ENTRY: &str = "fs_main_float";
/// A hoist compute shader's entry point.
pub const HOIST_ENTRY: &str = "hoist_main";
/// The uniform struct of a material's parameters (group 1, binding 0).
pub const PARAMS_STRUCT: &str = "MaterialParams";
/// The struct of a variant's hoisted material-rate values (group 1,
/// binding 1).
pub const HOISTED_STRUCT: &str = "Hoisted";

/// A texture parameter `t` is bound as `glaze_texture_t` and its sampler
/// as `glaze_sampler_t` (the `glaze_` prefix is reserved).
pub const TEXTURE_PREFIX: &str = "glaze_texture_";
pub const SAMPLER_PREFIX: &str = "glaze_sampler_";

/// Declarations and locals of glaze's skeleton: a template declaring one
/// of these would collide with, or be shadowed by, generated code.
pub const GENERATED: &[&str] = &[
    // Module scope.
    "Frame",
    "Object",
    "VertexInput",
    "VertexOutput",
    PARAMS_STRUCT,
    HOISTED_STRUCT,
    "frame",
    "object",
    "material",
    "hoisted",
    VERTEX_ENTRY,
    FRAGMENT_ENTRY,
    BITS_ENTRY,
    FLOAT_ENTRY,
    HOIST_ENTRY,
    // Locals of the entry points and light loops.
    "in",
    "out",
    "world",
    "n",
    "v",
    "p",
    "l",
    "c_light",
    "light",
    "i",
    "j",
    "q",
];

/// Prefixes of generated names (`glaze_unit`, `node_rim`, `lights_point`,
/// `LIGHT_COUNT_POINT`).
pub const GENERATED_PREFIXES: &[&str] = &["glaze_", "node_", "lights_", "LIGHT_COUNT_"];

/// A WGSL keyword or reserved word (naga's list, from the WGSL spec).
pub fn is_wgsl_reserved(name: &str) -> bool {
    naga::keywords::wgsl::RESERVED.contains(&name)
}

/// A predeclared WGSL type or built-in function (`vec3`, `normalize`):
/// generated code calls these, so a template must not redeclare them.
pub fn is_wgsl_builtin(name: &str) -> bool {
    naga::keywords::wgsl::BUILTIN_IDENTIFIERS.contains(&name)
}

/// Why glaze's generated code keeps `name`, if it does.
pub fn generated_use(name: &str) -> Option<String> {
    if GENERATED.contains(&name) {
        return Some(format!(
            "`{name}` is a name glaze declares in every variant"
        ));
    }
    GENERATED_PREFIXES
        .iter()
        .find(|p| name.starts_with(**p))
        .map(|p| format!("names starting with `{p}` are glaze's generated names"))
}

/// A WGSL identifier: a letter or `_` then letters, digits and `_`, not
/// `_` alone and not starting with `__`.
pub fn is_identifier(s: &str) -> bool {
    let mut c = s.chars();
    c.next()
        .is_some_and(|f| f.is_ascii_alphabetic() || f == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
        && s != "_"
        && !s.starts_with("__")
}

/// Why `name` cannot name a template declaration, if it cannot.
pub fn template_name_problem(name: &str) -> Option<String> {
    if is_wgsl_builtin(name) {
        return Some(format!(
            "`{name}` is a WGSL built-in, which generated code calls; a template may not redeclare it"
        ));
    }
    generated_use(name)
}

/// Why `name` cannot be a WGSL member or local name glaze writes (a
/// parameter, a node), if it cannot.
pub fn member_name_problem(name: &str) -> Option<String> {
    if !is_identifier(name) {
        return Some(format!(
            "`{name}` is not an identifier: use letters, digits and `_`, starting with a letter"
        ));
    }
    if is_wgsl_reserved(name) {
        return Some(format!("`{name}` is a WGSL keyword or reserved word"));
    }
    None
}

/// Why `name` cannot name a light kind, falloff, option or evaluation in
/// library.toml, if it cannot: these become WGSL names (`lights_point`)
/// and parts of configuration ids (`spot:windowed:frostbite`) and of
/// `--lights` (`point=0..4`).
pub fn library_name_problem(name: &str) -> Option<String> {
    if name.is_empty() {
        return Some("a name may not be empty".into());
    }
    if !name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_')
        || name.starts_with(|c: char| c.is_ascii_digit())
    {
        return Some(format!(
            "`{name}` is not an identifier: light kinds, falloffs, options and evaluations are spelled with letters, digits and `_` (they appear in WGSL and in ids like `spot:windowed`)"
        ));
    }
    if name.starts_with("__") || name == "_" {
        return Some(format!("`{name}` is not a WGSL identifier"));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keywords_builtins_and_generated_names_are_known() {
        for k in ["fn", "let", "var", "self", "enum", "true", "override"] {
            assert!(member_name_problem(k).is_some(), "{k}");
        }
        assert!(member_name_problem("rim_color").is_none());
        for g in [
            "vs_main",
            "glaze_unit",
            "Frame",
            "MaterialParams",
            "frame",
            "hoisted",
            "node_x",
        ] {
            assert!(template_name_problem(g).is_some(), "{g}");
        }
        assert!(template_name_problem("normalize").is_some());
        assert!(template_name_problem("gooch_lit").is_none());
        for bad in ["spot-light", "sp:ot", "", "2x", "a b"] {
            assert!(library_name_problem(bad).is_some(), "{bad:?}");
        }
        assert!(library_name_problem("spot").is_none());
    }
}
