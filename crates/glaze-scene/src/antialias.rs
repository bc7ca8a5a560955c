//! `[output.antialias]`: the antialiasing a scene asks for, read with a
//! span per field so that every error points at the field in question,
//! and on its own for overrides (`glaze render --antialias`).

use std::collections::BTreeMap;

use glaze_diag::{FileId, Loc, suggestion};
use serde::Deserialize;
use toml::{Spanned, Value};

use crate::ctx::{Ctx, num};
use crate::{AaMethod, Antialias, Morphological, SceneError, Supersampling};

/// `[output.antialias]`, field by field with spans.
pub(crate) type AaTable = BTreeMap<Spanned<String>, Spanned<Value>>;

#[derive(Deserialize)]
pub(crate) struct AaDoc {
    pub(crate) output: Option<AaOutput>,
}

#[derive(Deserialize)]
pub(crate) struct AaOutput {
    pub(crate) antialias: Option<Spanned<AaTable>>,
    pub(crate) transparency: Option<Spanned<AaTable>>,
}

/// An `[output.antialias]` table on its own (`text` holds its fields, as
/// in a scene: `method = "ssaa"`, ...), for overrides such as `glaze
/// render --antialias`. `Ok(None)` for `method = "none"`.
pub fn parse_antialias(file: FileId, text: &str) -> Result<Option<Antialias>, Vec<SceneError>> {
    #[derive(Deserialize)]
    struct Doc {
        antialias: Spanned<AaTable>,
    }
    const HEADER: &str = "[antialias]\n";
    let doc: Doc = toml::from_str(&format!("{HEADER}{text}")).map_err(|e| {
        let r = e.span().unwrap_or(0..0);
        vec![SceneError::Toml {
            loc: Loc::new(
                file,
                r.start.saturating_sub(HEADER.len())..r.end.saturating_sub(HEADER.len()),
            ),
            message: format!("invalid antialias fields: {}", e.message().trim_end()),
        }]
    })?;
    let mut errors = Vec::new();
    let mut c = Ctx {
        file,
        errors: &mut errors,
        shift: HEADER.len(),
    };
    let aa = antialias(&mut c, &doc.antialias);
    match aa {
        Some(aa) if errors.is_empty() => Ok(aa),
        _ => Err(errors),
    }
}

/// `--antialias METHOD[:PATTERN[:SAMPLES]]` as the `[output.antialias]`
/// fields it stands for, as TOML text for [`parse_antialias`] (so the
/// flag is checked, and located, as a scene's table is). For `msaa` the
/// second part is the sample count (`msaa:4`).
pub fn antialias_flag_fields(spec: &str) -> Result<String, String> {
    let parts: Vec<&str> = spec.split(':').collect();
    let quote = |s: &str| format!("{s:?}");
    let mut fields = vec![format!("method = {}", quote(parts[0]))];
    let count = |s: &str| match s.parse::<u32>() {
        Ok(n) => Ok(n.to_string()),
        Err(_) => Err(format!("--antialias {spec}: `{s}` is not a sample count")),
    };
    match (parts[0], &parts[1..]) {
        (_, []) => {}
        ("msaa", [n]) => fields.push(format!("samples = {}", count(n)?)),
        ("ssaa" | "accumulation", [p]) => fields.push(format!("pattern = {}", quote(p))),
        ("ssaa" | "accumulation", [p, n]) => {
            fields.push(format!("pattern = {}", quote(p)));
            fields.push(format!("samples = {}", count(n)?));
        }
        _ => {
            return Err(format!(
                "--antialias {spec}: expected METHOD[:PATTERN[:SAMPLES]] (ssaa and accumulation take a pattern, msaa a sample count)"
            ));
        }
    }
    Ok(fields.join("\n") + "\n")
}

/// The fields of an `[output.antialias]` table, read by name; a value of
/// the wrong type is reported at it.
struct Fields<'t>(&'t AaTable);

impl<'t> Fields<'t> {
    fn get(&self, k: &str) -> Option<&'t Spanned<Value>> {
        self.0
            .iter()
            .find(|(n, _)| n.get_ref() == k)
            .map(|(_, v)| v)
    }

    /// A string field: `Some(None)` when absent, `None` after an error.
    fn text(&self, c: &mut Ctx<'_>, k: &str) -> Option<Option<Spanned<String>>> {
        match self.get(k) {
            None => Some(None),
            Some(v) => match v.get_ref() {
                Value::String(s) => Some(Some(Spanned::new(v.span(), s.clone()))),
                other => {
                    c.invalid(
                        v,
                        format!("antialias `{k}` is a string, not {}", other.type_str()),
                        None,
                    );
                    None
                }
            },
        }
    }

    /// A finite number field: `Some(None)` when absent, `None` after an
    /// error.
    fn number(&self, c: &mut Ctx<'_>, k: &str) -> Option<Option<(f64, &'t Spanned<Value>)>> {
        match self.get(k) {
            None => Some(None),
            Some(v) => match v.get_ref() {
                Value::Integer(i) => Some(Some((*i as f64, v))),
                Value::Float(f) if f.is_finite() => Some(Some((*f, v))),
                other => {
                    c.invalid(
                        v,
                        format!(
                            "antialias `{k}` is a finite number, not {}",
                            other.type_str()
                        ),
                        None,
                    );
                    None
                }
            },
        }
    }
}

const AA_FIELDS: &[&str] = &[
    "method",
    "pattern",
    "samples",
    "filter",
    "radius",
    "seed",
    "threshold",
    "relative_threshold",
    "subpixel",
];

/// A whole number of samples, at least 1.
fn whole(x: f64) -> Option<u32> {
    (x >= 1.0 && x.fract() == 0.0 && x <= u32::MAX as f64).then_some(x as u32)
}

/// `[output.antialias]`: `Some(None)` for `method = "none"`, `None` after
/// an error. Errors point at the field in question.
pub(crate) fn antialias(c: &mut Ctx<'_>, table: &Spanned<AaTable>) -> Option<Option<Antialias>> {
    let t = table.get_ref();
    let methods = ["none", "ssaa", "msaa", "accumulation", "morphological"];
    if let Some(k) = t
        .keys()
        .find(|k| !AA_FIELDS.contains(&k.get_ref().as_str()))
    {
        let loc = c.loc(k);
        c.errors.push(SceneError::Unknown {
            what: "antialias field",
            name: k.get_ref().clone(),
            loc,
            help: suggestion(k.get_ref(), AA_FIELDS.iter().copied()),
        });
        return None;
    }
    let fields = Fields(t);
    let method_field = fields.text(c, "method")?;
    let method = method_field
        .as_ref()
        .map_or("none", |m| m.get_ref().as_str())
        .to_string();
    if !methods.contains(&method.as_str()) {
        let m = method_field.as_ref().expect("a method was given");
        c.invalid(
            m,
            format!("unknown antialias method `{method}`"),
            Some(&suggestion(&method, methods)),
        );
        return None;
    }
    // Fields the method does not read are an error, not ignored (as in
    // `[output.transparency]`).
    let reads: &[&str] = match method.as_str() {
        "none" => &[],
        "msaa" => &["samples"],
        "morphological" => &["threshold", "relative_threshold", "subpixel"],
        _ => &["pattern", "samples", "filter", "radius", "seed"],
    };
    if let Some(k) = t
        .keys()
        .find(|k| k.get_ref() != "method" && !reads.contains(&k.get_ref().as_str()))
    {
        let list: Vec<String> = reads.iter().map(|r| format!("`{r}`")).collect();
        let help = if reads.is_empty() {
            format!("`{method}` has no parameters")
        } else {
            format!("`{method}` reads {}", list.join(", "))
        };
        c.invalid(
            k,
            format!(
                "`{}` does not apply to antialias method `{method}`",
                k.get_ref()
            ),
            Some(&help),
        );
        return None;
    }
    let samples = fields.number(c, "samples")?;
    // Where an error about the samples, or the method as a whole, points.
    let samples_at = match (samples, &method_field) {
        (Some((_, v)), _) => c.loc(v),
        (None, Some(m)) => c.loc(m),
        (None, None) => c.loc(table),
    };
    let method = match method.as_str() {
        "none" => return Some(None),
        "msaa" => msaa(c, samples.map(|s| s.0), &samples_at)?,
        "morphological" => morphological(c, &fields)?,
        held => {
            let ss = supersampling(c, &fields, table, samples.map(|s| s.0), &samples_at)?;
            if held == "ssaa" {
                AaMethod::Ssaa(ss)
            } else {
                AaMethod::Accumulation(ss)
            }
        }
    };
    Some(Some(Antialias {
        method,
        loc: samples_at,
    }))
}

/// MSAA: 1, 2, 4 (the default), 8 or 16 samples.
fn msaa(c: &mut Ctx<'_>, samples: Option<f64>, at: &glaze_diag::Loc) -> Option<AaMethod> {
    let n = samples.unwrap_or(4.0);
    match whole(n).filter(|n| [1, 2, 4, 8, 16].contains(n)) {
        Some(n) => Some(AaMethod::Msaa { samples: n }),
        None => {
            c.errors.push(SceneError::Invalid {
                loc: at.clone(),
                message: format!("MSAA takes 1, 2, 4, 8 or 16 samples, not {n}"),
                help: Some("the device may offer fewer; lavapipe offers 4".into()),
            });
            None
        }
    }
}

/// The morphological pass's thresholds, FXAA 3.11's quality defaults
/// (edgeThresholdMin, edgeThreshold, subpix) where not given.
fn morphological(c: &mut Ctx<'_>, fields: &Fields<'_>) -> Option<AaMethod> {
    let mut values = [0.0833, 0.166, 0.75];
    for (k, value) in ["threshold", "relative_threshold", "subpixel"]
        .iter()
        .zip(values.iter_mut())
    {
        if let Some((x, v)) = fields.number(c, k)? {
            if !(0.0..=1.0).contains(&x) {
                c.invalid(
                    v,
                    format!("antialias `{k}` lies in [0, 1], not {}", num(x)),
                    None,
                );
                return None;
            }
            *value = x;
        }
    }
    Some(AaMethod::Morphological(Morphological {
        threshold: values[0],
        relative: values[1],
        subpixel: values[2],
    }))
}

/// SSAA or the accumulation buffer: the pattern, its samples, the filter
/// and the seed, which together must make a resolve.
fn supersampling(
    c: &mut Ctx<'_>,
    fields: &Fields<'_>,
    table: &Spanned<AaTable>,
    samples: Option<f64>,
    samples_at: &glaze_diag::Loc,
) -> Option<Supersampling> {
    let pattern_field = fields.text(c, "pattern")?;
    let pattern_name = pattern_field
        .as_ref()
        .map_or("grid", |p| p.get_ref().as_str())
        .to_string();
    let Some(pattern) = glaze_sampling::Pattern::parse(&pattern_name) else {
        let p = pattern_field.as_ref().expect("a pattern was given");
        c.invalid(
            p,
            format!("unknown sampling pattern `{pattern_name}`"),
            Some(&suggestion(&pattern_name, glaze_sampling::Pattern::NAMES)),
        );
        return None;
    };
    let default_samples = match pattern {
        glaze_sampling::Pattern::Quincunx => 5,
        _ => 4,
    };
    let n = samples.unwrap_or(default_samples as f64);
    let Some(n) = whole(n) else {
        c.errors.push(SceneError::Invalid {
            loc: samples_at.clone(),
            message: format!("`samples` is a whole number of at least 1, not {n}"),
            help: None,
        });
        return None;
    };
    if let Err(e) = glaze_sampling::samples(pattern, n, 0) {
        c.errors.push(SceneError::Invalid {
            loc: samples_at.clone(),
            message: e.to_string(),
            help: (n > glaze_sampling::MAX_SAMPLES).then(|| {
                format!(
                    "at most {} samples: each is a frame of the image, held at once for ssaa",
                    glaze_sampling::MAX_SAMPLES
                )
            }),
        });
        return None;
    }
    let filter = filter(c, fields, pattern)?;
    let seed = match fields.number(c, "seed")? {
        None => 1,
        Some((x, v)) => {
            if !(x >= 0.0 && x.fract() == 0.0 && x < 2f64.powi(53)) {
                c.invalid(
                    v,
                    format!("`seed` is a whole number of at least 0, not {}", num(x)),
                    None,
                );
                return None;
            }
            x as u64
        }
    };
    let ss = Supersampling {
        pattern,
        samples: n,
        filter,
        seed,
    };
    if let Err(e) = glaze_sampling::samples(pattern, n, ss.seed)
        .and_then(|set| glaze_sampling::plan(&set, filter))
    {
        c.invalid(table, e.to_string(), None);
        return None;
    }
    Some(ss)
}

/// The resolve filter and its radius (`Some(None)`: a pattern that
/// weighs its own samples takes none).
fn filter(
    c: &mut Ctx<'_>,
    fields: &Fields<'_>,
    pattern: glaze_sampling::Pattern,
) -> Option<Option<(glaze_sampling::Filter, f64)>> {
    match (fields.text(c, "filter")?, pattern.weighted()) {
        (None, true) => Some(None),
        (Some(f), true) => {
            c.invalid(
                &f,
                "pattern `quincunx` weighs its own samples; it takes no `filter`",
                Some("remove `filter` (and `radius`)"),
            );
            None
        }
        (f, false) => {
            let name = f
                .as_ref()
                .map_or("box", |f| f.get_ref().as_str())
                .to_string();
            let Some(fil) = glaze_sampling::Filter::parse(&name) else {
                let f = f.as_ref().expect("a filter was given");
                c.invalid(
                    f,
                    format!("unknown filter `{name}`"),
                    Some(&suggestion(&name, glaze_sampling::Filter::NAMES)),
                );
                return None;
            };
            let r = match fields.number(c, "radius")? {
                None => fil.default_radius(),
                Some((r, v)) => {
                    if !(r > 0.0 && r <= 4.0) {
                        c.invalid(
                            v,
                            format!(
                                "a filter radius must be positive and at most 4 pixels, not {}",
                                num(r)
                            ),
                            Some("the support is radius pixels either side of the pixel centre; box takes 0.5 for the pixel itself"),
                        );
                        return None;
                    }
                    r
                }
            };
            Some(Some((fil, r)))
        }
    }
}
