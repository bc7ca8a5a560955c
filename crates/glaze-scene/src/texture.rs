//! A texture parameter set by an object: `albedo = "bricks.png"`, a
//! colour `[r, g, b, a]`, or a table of the parameter's own fields
//! (`default` — a path or a colour —, or `file`, `color`; `color_space`,
//! `filter`, `anisotropy`, `address`),
//! each unset field the material's. Paths are relative to the scene file.

use glaze_diag::Loc;
use glaze_material::{
    Address, ColorSpace, Filter, Sampling, TextureParam, TextureSource, anisotropy,
};
use toml::{Spanned, Value};

use crate::ctx::Ctx;

/// The texture an object reads for one parameter.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectTexture {
    pub source: TextureSource,
    pub color_space: ColorSpace,
    pub sampling: Sampling,
    /// Where the scene set it, else the material's declaration.
    pub loc: Loc,
    /// Its texels: a constant's from the start, a file's once the scene
    /// loader (glaze-compile's `load_scene`, which does the I/O) read it.
    pub texels: Option<std::sync::Arc<glaze_texture::Texels>>,
}

impl ObjectTexture {
    /// The material's declaration as it is.
    pub fn default_of(t: &TextureParam) -> Self {
        let mut o = Self {
            source: t.default.clone(),
            color_space: t.color_space,
            sampling: t.sampling,
            loc: t.loc.clone(),
            texels: None,
        };
        o.fill_constant();
        o
    }

    /// A constant's 1×1 texels (a file's come from the loader).
    fn fill_constant(&mut self) {
        self.texels = match self.source {
            TextureSource::Constant(c) => Some(std::sync::Arc::new(
                glaze_texture::Texels::constant(c, self.color_space),
            )),
            TextureSource::File { .. } | TextureSource::Embedded { .. } => None,
        };
    }
}

/// The fields of a texture parameter's table that a scene may give:
/// `default` (a path or a colour, as in the material) or, plainer, `file`
/// or `color`, and the sampling fields.
const FIELDS: [&str; 7] = [
    "default",
    "file",
    "color",
    "color_space",
    "filter",
    "anisotropy",
    "address",
];

pub(crate) fn texture(
    c: &mut Ctx<'_>,
    v: &Spanned<Value>,
    t: &TextureParam,
) -> Option<ObjectTexture> {
    let mut out = ObjectTexture {
        loc: c.loc(v),
        ..ObjectTexture::default_of(t)
    };
    let colour = |c: &mut Ctx<'_>, x: &Value| -> Option<TextureSource> {
        let s = Spanned::new(v.span(), x.clone());
        let n = match x {
            Value::Array(a) if a.len() == 3 => 3,
            _ => 4,
        };
        let vals = c.numbers(&s, n, &format!("texture `{}`'s colour", t.name))?;
        if let Some(x) = vals.iter().find(|x| !(0.0..=1.0).contains(*x)) {
            c.invalid(
                v,
                format!("texture `{}`'s colour has {x}, outside [0, 1]", t.name),
                Some("a texture holds 8-bit codes: its values are in [0, 1]"),
            );
            return None;
        }
        Some(TextureSource::Constant([
            vals[0],
            vals[1],
            vals[2],
            vals.get(3).copied().unwrap_or(1.0),
        ]))
    };
    match v.get_ref() {
        Value::String(path) => {
            out.source = TextureSource::File {
                path: path.clone(),
                from: c.file,
            };
        }
        Value::Table(table) => {
            for (k, x) in table {
                // A name's mistake is located at the table (TOML gives no
                // spans inside an inline value).
                let word = |c: &mut Ctx<'_>, what, names: &[&str]| {
                    c.choice(&Spanned::new(v.span(), x.clone()), what, names, None)
                };
                match k.as_str() {
                    "file" => match x {
                        Value::String(path) => {
                            out.source = TextureSource::File {
                                path: path.clone(),
                                from: c.file,
                            }
                        }
                        other => {
                            c.invalid(
                                v,
                                format!("`file` is a path, not {}", other.type_str()),
                                None,
                            );
                            return None;
                        }
                    },
                    "color" => out.source = colour(c, x)?,
                    "default" => match x {
                        Value::String(path) => {
                            out.source = TextureSource::File {
                                path: path.clone(),
                                from: c.file,
                            }
                        }
                        other => out.source = colour(c, other)?,
                    },
                    "color_space" => {
                        out.color_space =
                            ColorSpace::parse(&word(c, "colour space", &ColorSpace::NAMES)?)?
                    }
                    "filter" => {
                        out.sampling.filter =
                            Filter::parse(&word(c, "texture filter", &Filter::NAMES)?)?
                    }
                    "address" => {
                        out.sampling.address =
                            Address::parse(&word(c, "address mode", &Address::NAMES)?)?
                    }
                    "anisotropy" => match x.as_integer().map(anisotropy) {
                        Some(Ok(a)) => out.sampling.anisotropy = a,
                        Some(Err(m)) => {
                            c.invalid(v, m, None);
                            return None;
                        }
                        None => {
                            c.invalid(
                                v,
                                format!("`anisotropy` is an integer 1..=16, not {}", x.type_str()),
                                None,
                            );
                            return None;
                        }
                    },
                    other => {
                        let field = Spanned::new(v.span(), Value::String(other.to_string()));
                        c.choice(&field, "texture field", &FIELDS, None);
                        return None;
                    }
                }
            }
            let sources = ["default", "file", "color"]
                .iter()
                .filter(|k| table.contains_key(**k))
                .count();
            if sources > 1 {
                c.invalid(
                    v,
                    format!(
                        "texture `{}` is given more than one of `default`, `file` and `color`",
                        t.name
                    ),
                    Some("a texture is one image: keep one"),
                );
                return None;
            }
            if out.sampling.filter != Filter::Anisotropic {
                if table.contains_key("anisotropy") && out.sampling.anisotropy > 1 {
                    c.invalid(v, format!("`anisotropy` = {} with `filter` = \"{}\": only the anisotropic filter takes more than one tap", out.sampling.anisotropy, out.sampling.filter.name()), Some("set `filter = \"anisotropic\"`, or drop `anisotropy`"));
                    return None;
                }
                out.sampling.anisotropy = 1;
            }
        }
        other @ Value::Array(_) => out.source = colour(c, other)?,
        other => {
            c.invalid(
                v,
                format!(
                    "texture `{}` is set by a path, a colour or a table, not {}",
                    t.name,
                    other.type_str()
                ),
                Some("e.g. `albedo = \"textures/bricks.png\"` or `albedo = { file = \"bricks.png\", filter = \"nearest\" }`"),
            );
            return None;
        }
    }
    out.fill_constant();
    Some(out)
}
