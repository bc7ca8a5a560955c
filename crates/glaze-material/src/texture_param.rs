//! A texture parameter's table checked field by field (`apply_texture`),
//! each mistake located; the types are `texture.rs`'s.

use glaze_diag::{FileId, Loc, Mistake, suggestion};

use crate::MaterialError;
use crate::texture::*;
use crate::values::loc;

fn invalid(at: Loc, message: String, help: Option<String>) -> MaterialError {
    MaterialError::Common(Mistake::Invalid {
        loc: at,
        message,
        help,
    })
}

/// A field naming one of `names` (`parse` reads them), or an "unknown
/// `what`" error with the nearest name.
fn word<T>(
    file: FileId,
    v: &Option<toml::Spanned<String>>,
    what: &'static str,
    names: &[&'static str],
    parse: fn(&str) -> Option<T>,
    errors: &mut Vec<MaterialError>,
) -> Option<T> {
    let v = v.as_ref()?;
    let parsed = parse(v.get_ref());
    if parsed.is_none() {
        errors.push(MaterialError::Common(Mistake::Unknown {
            what,
            name: v.get_ref().clone(),
            loc: loc(file, v),
            help: suggestion(v.get_ref(), names.iter().copied()),
        }));
    }
    parsed
}

/// A `[params.NAME]` table of `type = "texture2d"` (or one inheriting a
/// texture): checked field by field, each mistake located.
pub(crate) fn apply_texture(
    file: FileId,
    key: &crate::raw::Key,
    p: &toml::Spanned<crate::raw::RawParam>,
    textures: &mut std::collections::BTreeMap<String, TextureParam>,
    errors: &mut Vec<MaterialError>,
) {
    let rp = p.get_ref();
    let name = key.get_ref().clone();
    let inherited = textures.get(&name).cloned();
    let before = errors.len();
    for (field, at) in [
        ("min", rp.min.as_ref().map(|v| loc(file, v))),
        ("max", rp.max.as_ref().map(|v| loc(file, v))),
    ] {
        if let Some(at) = at {
            errors.push(invalid(
                at,
                format!("texture `{name}` has no `{field}`: its texels are what the image holds"),
                None,
            ));
        }
    }
    let color_space = word(
        file,
        &rp.color_space,
        "colour space",
        &ColorSpace::NAMES,
        ColorSpace::parse,
        errors,
    )
    .or(inherited.as_ref().map(|t| t.color_space))
    .unwrap_or(ColorSpace::Srgb);
    let base = inherited.as_ref().map(|t| t.sampling).unwrap_or_default();
    let filter = word(
        file,
        &rp.filter,
        "texture filter",
        &Filter::NAMES,
        Filter::parse,
        errors,
    )
    .unwrap_or(base.filter);
    let address = word(
        file,
        &rp.address,
        "address mode",
        &Address::NAMES,
        Address::parse,
        errors,
    )
    .unwrap_or(base.address);
    let anisotropy = match &rp.anisotropy {
        Some(a) => match anisotropy(*a.get_ref()) {
            Ok(x) => x,
            Err(m) => {
                errors.push(invalid(loc(file, a), m, None));
                1
            }
        },
        None if filter == Filter::Anisotropic => base.anisotropy.max(1),
        None => 1,
    };
    if anisotropy > 1
        && filter != Filter::Anisotropic
        && let Some(a) = &rp.anisotropy
    {
        errors.push(invalid(
            loc(file, a),
            format!(
                "`anisotropy` = {anisotropy} with `filter` = \"{}\": only the anisotropic filter takes more than one tap",
                filter.name()
            ),
            Some("set `filter = \"anisotropic\"`, or drop `anisotropy`".into()),
        ));
    }
    let default = texture_default(file, key, p, inherited.as_ref(), errors);
    let (Some(default), true) = (default, errors.len() == before) else {
        return;
    };
    let doc = rp
        .doc
        .clone()
        .or(inherited.as_ref().map(|t| t.doc.clone()))
        .unwrap_or_default();
    let feature = rp
        .feature
        .as_ref()
        .map(|f| crate::Named {
            name: f.get_ref().clone(),
            loc: loc(file, f),
        })
        .or_else(|| inherited.as_ref().and_then(|t| t.feature.clone()));
    textures.insert(
        name.clone(),
        TextureParam {
            name,
            default,
            color_space,
            feature,
            sampling: Sampling {
                filter,
                anisotropy,
                address,
            },
            doc,
            loc: loc(file, key),
        },
    );
}

/// A texture's `default`: a path, a colour in [0, 1], or what it inherits.
fn texture_default(
    file: FileId,
    key: &crate::raw::Key,
    p: &toml::Spanned<crate::raw::RawParam>,
    inherited: Option<&TextureParam>,
    errors: &mut Vec<MaterialError>,
) -> Option<TextureSource> {
    let rp = p.get_ref();
    let name = key.get_ref();
    let default = match (&rp.default, inherited) {
        (Some(d), _) => match d.get_ref() {
            toml::Value::String(path) => Some(TextureSource::File {
                path: path.clone(),
                from: file,
            }),
            _ => match crate::values::numbers(file, d) {
                Ok(v) if v.len() == 4 => Some(TextureSource::Constant([v[0], v[1], v[2], v[3]])),
                Ok(v) if v.len() == 3 => Some(TextureSource::Constant([v[0], v[1], v[2], 1.0])),
                Ok(v) => {
                    errors.push(MaterialError::Type {
                        loc: loc(file, d),
                        expected: "an image path, or an RGBA (or RGB) colour for a `texture2d`"
                            .into(),
                        found: format!("{} number(s)", v.len()),
                    });
                    None
                }
                Err(e) => {
                    errors.push(e);
                    None
                }
            },
        },
        (None, Some(prev)) => Some(prev.default.clone()),
        (None, None) => {
            errors.push(invalid(
                loc(file, key),
                format!("texture `{name}` has no `default`"),
                Some(
                    "give an image path relative to this file, or a constant colour `[r, g, b, a]`"
                        .into(),
                ),
            ));
            None
        }
    };
    if let Some(TextureSource::Constant(c)) = &default
        && let Some(x) = c.iter().find(|x| !(0.0..=1.0).contains(*x))
        && let Some(d) = &rp.default
    {
        errors.push(invalid(
            loc(file, d),
            format!("texture `{name}`'s constant has {x}, outside [0, 1]"),
            Some("a texture holds 8-bit codes: its values are in [0, 1]".into()),
        ));
    }
    default
}
