//! Reading TOML values with their locations: what resolving a material
//! and checking a texture parameter both need.

use glaze_diag::{FileId, Loc, Mistake};
use toml::{Spanned, Value};

use crate::MaterialError;

pub(crate) fn loc<T>(file: FileId, s: &Spanned<T>) -> Loc {
    Loc::new(file, s.span())
}

pub(crate) fn numbers(file: FileId, v: &Spanned<Value>) -> Result<Vec<f64>, MaterialError> {
    let bad = |found: &str| MaterialError::Type {
        loc: loc(file, v),
        expected: "a number or an array of numbers".into(),
        found: found.into(),
    };
    let one = |x: &Value| match x {
        Value::Integer(i) => Ok(*i as f64),
        Value::Float(f) => Ok(*f),
        other => Err(bad(other.type_str())),
    };
    let out = match v.get_ref() {
        // Written in sRGB: decoded exactly, once.
        x if crate::srgb::srgb_value(x).is_some() => crate::srgb::parse(
            crate::srgb::srgb_value(x).expect("just matched"),
        )
        .map_err(|message| {
            MaterialError::Common(Mistake::Invalid {
                loc: loc(file, v),
                message,
                help: None,
            })
        })?,
        Value::Array(items) => items.iter().map(one).collect::<Result<Vec<_>, _>>()?,
        other => vec![one(other)?],
    };
    if out.iter().any(|x| !x.is_finite()) {
        return Err(MaterialError::Common(Mistake::Invalid {
            loc: loc(file, v),
            message: "numbers must be finite".into(),
            help: Some("NaN and infinities have no defined shading".into()),
        }));
    }
    // The shader holds f32: a number finite in f64 may not be.
    if let Some(x) = out.iter().find(|x| !(**x as f32).is_finite()) {
        return Err(MaterialError::Common(Mistake::Invalid {
            loc: loc(file, v),
            message: format!("{x:e} is outside f32's range (±{:e})", f32::MAX),
            help: Some("the shader sees f32 values: this would be an infinity there".into()),
        }));
    }
    Ok(out)
}
