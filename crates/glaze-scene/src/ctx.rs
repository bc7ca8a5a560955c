//! What checking a scene file carries: the file its locations are in,
//! the errors found so far, and the readers of TOML values every part of
//! the scene uses (numbers, vectors, ranges, names), each reporting a
//! mistake at the value's span.

use glam::DVec3;
use glaze_diag::{FileId, Loc, suggestion};
use glaze_material::MaterialSet;
use glaze_template::Library;
use toml::{Spanned, Value};

use crate::SceneError;

/// The largest coordinate (camera, translation, light position) a scene
/// may use: f32 has 24 bits of mantissa, so at 1e8 neighbouring values
/// are 8 units apart and unit-sized geometry no longer has a shape.
pub const MAX_COORDINATE: f64 = 1e8;

/// A number as a message spells it: `0`, `0.25`, `1e16`, `1e-8`.
pub(crate) fn num(x: f64) -> String {
    if x == 0.0 || (1e-3..1e5).contains(&x.abs()) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

pub(crate) struct Ctx<'a> {
    pub(crate) file: FileId,
    pub(crate) errors: &'a mut Vec<SceneError>,
    /// Bytes the parsed text has before the user's (an override wrapped
    /// in a table header).
    pub(crate) shift: usize,
}

impl Ctx<'_> {
    pub(crate) fn loc<T>(&self, s: &Spanned<T>) -> Loc {
        let r = s.span();
        Loc::new(
            self.file,
            r.start.saturating_sub(self.shift)..r.end.saturating_sub(self.shift),
        )
    }

    pub(crate) fn invalid<T>(
        &mut self,
        at: &Spanned<T>,
        message: impl Into<String>,
        help: Option<&str>,
    ) {
        let loc = self.loc(at);
        self.errors.push(SceneError::Invalid {
            loc,
            message: message.into(),
            help: help.map(str::to_string),
        });
    }

    /// `n` finite numbers (a number when n = 1, else an array of n).
    pub(crate) fn numbers(&mut self, v: &Spanned<Value>, n: usize, what: &str) -> Option<Vec<f64>> {
        let num = |x: &Value| match x {
            Value::Integer(i) => Some(*i as f64),
            Value::Float(f) => Some(*f),
            _ => None,
        };
        // A colour may be written in sRGB: decoded exactly, once.
        if let Some(srgb) = glaze_material::srgb::srgb_value(v.get_ref()) {
            return match glaze_material::srgb::parse(srgb) {
                Ok(vs) if vs.len() == n => Some(vs),
                Ok(vs) => {
                    self.invalid(
                        v,
                        format!(
                            "{what}: expected {n} components, the sRGB colour gives {}",
                            vs.len()
                        ),
                        None,
                    );
                    None
                }
                Err(message) => {
                    self.invalid(v, format!("{what}: {message}"), None);
                    None
                }
            };
        }
        let values: Option<Vec<f64>> = match (v.get_ref(), n) {
            (Value::Array(items), n) if n > 1 => items.iter().map(num).collect(),
            (x, 1) => num(x).map(|x| vec![x]),
            _ => None,
        };
        let expected = if n == 1 {
            "a number".to_string()
        } else {
            format!("an array of {n} numbers")
        };
        match values {
            Some(vs) if vs.len() == n => {
                if let Some(x) = vs
                    .iter()
                    .find(|x| x.is_finite() && !(**x as f32).is_finite())
                {
                    self.invalid(
                        v,
                        format!("{what}: {x:e} is outside f32's range (±{:e})", f32::MAX),
                        Some("the GPU computes in f32: this would be an infinity there"),
                    );
                    None
                } else if vs.iter().all(|x| x.is_finite()) {
                    Some(vs)
                } else {
                    self.invalid(
                        v,
                        format!("{what} must be finite"),
                        Some("NaN and infinities have no defined image"),
                    );
                    None
                }
            }
            Some(vs) => {
                self.invalid(
                    v,
                    format!("{what}: expected {expected}, found {} numbers", vs.len()),
                    None,
                );
                None
            }
            None => {
                self.invalid(
                    v,
                    format!(
                        "{what}: expected {expected}, found {}",
                        v.get_ref().type_str()
                    ),
                    None,
                );
                None
            }
        }
    }

    /// A string that must be one of `names`; otherwise an "unknown `what`"
    /// error with a suggestion (and `context` after it).
    pub(crate) fn choice(
        &mut self,
        v: &Spanned<Value>,
        what: &'static str,
        names: &[&str],
        context: Option<&str>,
    ) -> Option<String> {
        let shown = match v.get_ref() {
            Value::String(s) if names.contains(&s.as_str()) => return Some(s.clone()),
            Value::String(s) => s.clone(),
            x => x.type_str().to_string(),
        };
        let help = suggestion(&shown, names.iter().copied());
        let loc = self.loc(v);
        self.errors.push(SceneError::Unknown {
            what,
            name: shown,
            loc,
            help: match context {
                Some(ctx) => format!("{help} ({ctx})"),
                None => help,
            },
        });
        None
    }

    pub(crate) fn vec3(&mut self, v: &Spanned<Value>, what: &str) -> Option<DVec3> {
        self.numbers(v, 3, what)
            .map(|x| DVec3::new(x[0], x[1], x[2]))
    }

    /// A position: a vec3 within `MAX_COORDINATE` of the origin.
    pub(crate) fn point(&mut self, v: &Spanned<Value>, what: &str) -> Option<DVec3> {
        let p = self.vec3(v, what)?;
        if p.abs().max_element() > MAX_COORDINATE {
            self.invalid(
                v,
                format!("{what} is farther than {MAX_COORDINATE:e} from the origin"),
                Some("f32 cannot place geometry that far out; move the scene closer to the origin"),
            );
            return None;
        }
        Some(p)
    }

    pub(crate) fn scalar(&mut self, v: &Spanned<Value>, what: &str) -> Option<f64> {
        self.numbers(v, 1, what).map(|x| x[0])
    }
}

/// What a scene is checked against.
pub struct SceneContext<'a> {
    pub materials: &'a MaterialSet,
    pub library: &'a Library,
}
