//! The `[[light]]` kinds of library.toml, checked against the templates:
//! the struct (with its `color`), the direction, distance and option
//! functions' signatures, the falloffs it takes and the fields they read,
//! its evaluations (sampled or closed form) and its shadow projection.

use std::collections::BTreeMap;

use glaze_diag::{FileId, suggestion};
use toml::Spanned;

use crate::builder::LibraryBuilder;
use crate::library::{
    Axis, Evaluation, Falloff, Library, LightKind, LightOption, Method, Projection,
};
use crate::raw::{EvaluationToml, LightToml, OptionToml, ShadowToml, sloc, sloc_u32};
use crate::{ItemKind, TemplateError, TypeRef};

impl LibraryBuilder {
    /// One light kind, checked, into `lib.lights` (`falloffs`: every
    /// falloff library.toml names, to tell one whose function was
    /// rejected from one that does not exist).
    pub(crate) fn check_light(
        &mut self,
        file: FileId,
        l: &LightToml,
        falloffs: &BTreeMap<Spanned<String>, Spanned<String>>,
        lib: &mut Library,
    ) {
        if let Some(why) = crate::names::library_name_problem(l.name.get_ref()) {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, &l.name),
                message: format!("light kind name: {why}"),
            });
            return;
        }
        // `LIGHT_COUNT_POINT` is the upper-cased name: `Point` and
        // `point` would share it.
        if let Some(k) = lib
            .lights
            .iter()
            .find(|k| k.name.eq_ignore_ascii_case(l.name.get_ref()))
        {
            let message = if &k.name == l.name.get_ref() {
                format!("light kind `{}` is declared twice", l.name.get_ref())
            } else {
                format!(
                    "light kinds `{}` and `{}` differ only in case; their generated names would be the same",
                    k.name,
                    l.name.get_ref()
                )
            };
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, &l.name),
                message,
            });
            return;
        }
        let sname = l.struct_name.get_ref();
        let fields = match self.items.get(sname) {
            Some(it) if it.kind == ItemKind::Struct => it.fields.clone(),
            _ => {
                let structs = self.items.values().filter(|i| i.kind == ItemKind::Struct);
                let e = TemplateError::Unknown {
                    what: "struct",
                    name: sname.clone(),
                    loc: sloc(file, &l.struct_name),
                    help: suggestion(sname, structs.map(|i| i.name.as_str())),
                };
                self.errors.push(e);
                return;
            }
        };
        if !fields
            .iter()
            .any(|(n, t)| n == "color" && *t == TypeRef::VecF(3))
        {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, &l.struct_name),
                message: format!("light struct `{sname}` needs a field `color: vec3<f32>`"),
            });
        }
        let s = TypeRef::Struct(sname.clone());
        let args = [s, TypeRef::VecF(3)];
        self.expect_fn(
            file,
            &l.direction,
            "a light direction",
            &args,
            &TypeRef::VecF(3),
        );
        if let Some(d) = &l.distance {
            self.expect_fn(file, d, "a light distance", &args, &TypeRef::F32);
        }
        if !l.falloffs.is_empty() && l.distance.is_none() {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, &l.falloffs[0]),
                message: "falloffs need a `distance` function".into(),
            });
        }
        if l.falloffs.is_empty()
            && let Some(d) = &l.distance
        {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, d),
                message: format!(
                    "light kind `{}` has a distance function but no falloffs",
                    l.name.get_ref()
                ),
            });
        }
        for (i, f) in l.falloffs.iter().enumerate() {
            if l.falloffs[..i].iter().any(|g| g.get_ref() == f.get_ref()) {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, f),
                    message: format!(
                        "falloff `{}` is listed twice for light kind `{}`",
                        f.get_ref(),
                        l.name.get_ref()
                    ),
                });
            }
        }
        for f in &l.falloffs {
            match lib.falloffs.get(f.get_ref()).cloned() {
                // A falloff whose function was rejected is already reported.
                None if falloffs.keys().any(|k| k.get_ref() == f.get_ref()) => {}
                None => self.errors.push(TemplateError::Unknown {
                    what: "falloff",
                    name: f.get_ref().clone(),
                    loc: sloc(file, f),
                    help: suggestion(f.get_ref(), lib.falloffs.keys().map(String::as_str)),
                }),
                Some(fo) => self.check_falloff_fields(file, f, &fo, &fields),
            }
        }
        let options = l
            .option
            .iter()
            .map(|o| self.light_option(file, o, &args))
            .collect();
        let evaluations = l
            .evaluation
            .iter()
            .filter_map(|e| self.evaluation(file, e, sname))
            .collect();
        let s = TypeRef::Struct(sname.clone());
        if let Some(sc) = &l.scale {
            self.expect_fn(
                file,
                sc,
                "a light's representative scale",
                &[s, TypeRef::VecF(3)],
                &TypeRef::F32,
            );
        }
        lib.lights.push(LightKind {
            name: l.name.get_ref().clone(),
            struct_name: sname.clone(),
            direction: l.direction.get_ref().clone(),
            distance: l.distance.as_ref().map(|d| d.get_ref().clone()),
            falloffs: l.falloffs.iter().map(|f| f.get_ref().clone()).collect(),
            options,
            scale: l.scale.as_ref().map(|x| x.get_ref().clone()),
            evaluations,
            shadow: l
                .shadow
                .as_ref()
                .and_then(|sh| self.projection(file, sh, &fields)),
            loc: sloc(file, &l.name),
        });
    }

    /// An option of a light kind: its values' functions, the default first.
    fn light_option(&mut self, file: FileId, o: &OptionToml, args: &[TypeRef]) -> LightOption {
        if let Some(why) = crate::names::library_name_problem(o.name.get_ref()) {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, &o.name),
                message: format!("option name: {why}"),
            });
        }
        let mut values: Vec<(String, String)> = Vec::new();
        for (v, func) in &o.values {
            if let Some(why) = crate::names::library_name_problem(v.get_ref()) {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, v),
                    message: format!("option value: {why}"),
                });
            }
            self.expect_fn(file, func, "a light option", args, &TypeRef::F32);
            values.push((v.get_ref().clone(), func.get_ref().clone()));
        }
        match values.iter().position(|(v, _)| v == o.default.get_ref()) {
            Some(i) => {
                let d = values.remove(i);
                values.insert(0, d);
            }
            None => self.errors.push(TemplateError::Unknown {
                what: "option value",
                name: o.default.get_ref().clone(),
                loc: sloc(file, &o.default),
                help: suggestion(o.default.get_ref(), values.iter().map(|(v, _)| v.as_str())),
            }),
        }
        LightOption {
            name: o.name.get_ref().clone(),
            values,
        }
    }

    /// An evaluation of a light kind: sampled (`samples` and `sample`,
    /// with an optional `weight`) or a closed form (`vector`).
    fn evaluation(&mut self, file: FileId, e: &EvaluationToml, sname: &str) -> Option<Evaluation> {
        if let Some(why) = crate::names::library_name_problem(e.name.get_ref()) {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, &e.name),
                message: format!("evaluation name: {why}"),
            });
        }
        if e.name.get_ref() == "representative" {
            self.errors.push(TemplateError::Manifest {
                loc: sloc(file, &e.name),
                message: "`representative` is the evaluation every light kind has (its direction and distance functions)".into(),
            });
        }
        let s = TypeRef::Struct(sname.to_string());
        let v3 = TypeRef::VecF(3);
        let method = match (&e.samples, &e.sample, &e.weight, &e.vector) {
            (Some(samples), Some(sample), weight, None) => {
                // The shaded point is an optional second parameter.
                let reads_p = self
                    .items
                    .get(sample.get_ref())
                    .and_then(|i| i.signature.as_ref())
                    .is_some_and(|sig| sig.params.get(1).is_some_and(|p| p.ty == TypeRef::VecF(3)));
                let params: Vec<TypeRef> = if reads_p {
                    vec![s.clone(), v3.clone(), TypeRef::U32, TypeRef::U32]
                } else {
                    vec![s.clone(), TypeRef::U32, TypeRef::U32]
                };
                self.expect_fn(file, sample, "a light sample", &params, &v3);
                if let Some(w) = weight {
                    self.expect_fn(
                        file,
                        w,
                        "a light sample's weight",
                        &[s.clone(), v3.clone(), v3.clone()],
                        &TypeRef::F32,
                    );
                }
                if *samples.get_ref() == 0 || *samples.get_ref() > 1024 {
                    self.errors.push(TemplateError::Manifest {
                        loc: sloc_u32(file, samples),
                        message: "`samples` must be 1..=1024".into(),
                    });
                }
                Method::Sampled {
                    samples: *samples.get_ref(),
                    sample: sample.get_ref().clone(),
                    sample_reads_p: reads_p,
                    weight: weight.as_ref().map(|w| w.get_ref().clone()),
                }
            }
            (None, None, None, Some(vector)) => {
                self.expect_fn(
                    file,
                    vector,
                    "a light's vector irradiance",
                    &[s.clone(), v3.clone()],
                    &v3,
                );
                Method::Vector {
                    vector: vector.get_ref().clone(),
                    loops: e.loops.as_ref().map_or(0, |l| *l.get_ref()),
                }
            }
            _ => {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, &e.name),
                    message: "an evaluation is either sampled (`samples`, `sample` and an optional `weight`) or a closed form (`vector`)".into(),
                });
                return None;
            }
        };
        if let (Method::Sampled { .. }, Some(l)) = (&method, &e.loops) {
            self.errors.push(TemplateError::Manifest {
                loc: sloc_u32(file, l),
                message: "`loops` belongs to a closed form (`vector`); a sampled evaluation's loop is its `samples`".into(),
            });
        }
        Some(Evaluation {
            name: e.name.get_ref().clone(),
            method,
        })
    }

    fn projection(
        &mut self,
        file: FileId,
        sh: &ShadowToml,
        fields: &[(String, TypeRef)],
    ) -> Option<Projection> {
        let mut field = |f: &Spanned<String>, ty: TypeRef| -> bool {
            let ok = fields.iter().any(|(n, t)| n == f.get_ref() && *t == ty);
            if !ok {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, f),
                    message: format!("the light struct has no field `{}: {ty}`", f.get_ref()),
                });
            }
            ok
        };
        let axis = match (&sh.axis, sh.axis_cross.as_deref()) {
            (Some(a), None) => field(a, TypeRef::VecF(3)).then(|| Axis::Field(a.get_ref().clone())),
            (None, Some([a, b])) => (field(a, TypeRef::VecF(3)) & field(b, TypeRef::VecF(3)))
                .then(|| Axis::Cross(a.get_ref().clone(), b.get_ref().clone())),
            _ => None,
        };
        match (sh.projection.get_ref().as_str(), axis, &sh.origin, &sh.cone) {
            ("orthographic", Some(Axis::Field(axis)), None, None) => {
                Some(Projection::Orthographic { axis })
            }
            ("perspective", Some(axis), Some(o), cone) => {
                let ok = field(o, TypeRef::VecF(3))
                    & cone.as_ref().is_none_or(|c| field(c, TypeRef::F32));
                ok.then(|| Projection::Perspective {
                    origin: o.get_ref().clone(),
                    axis,
                    cone: cone.as_ref().map(|c| c.get_ref().clone()),
                })
            }
            ("cube", None, Some(o), None) if sh.axis.is_none() && sh.axis_cross.is_none() => {
                field(o, TypeRef::VecF(3)).then(|| Projection::Cube {
                    origin: o.get_ref().clone(),
                })
            }
            _ => {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, &sh.projection),
                    message: "a shadow is `{ projection = \"orthographic\", axis = FIELD }`, `{ projection = \"perspective\", origin = FIELD, axis = FIELD (or axis_cross = [FIELD, FIELD]), cone = FIELD (optional) }` or `{ projection = \"cube\", origin = FIELD }`".into(),
                });
                None
            }
        }
    }

    /// A falloff's arguments after `r` must be f32 fields of the light.
    fn check_falloff_fields(
        &mut self,
        file: FileId,
        at: &Spanned<String>,
        fo: &Falloff,
        fields: &[(String, TypeRef)],
    ) {
        let Some(sig) = self
            .items
            .get(&fo.function)
            .and_then(|i| i.signature.clone())
        else {
            return;
        };
        for p in sig.params.iter().skip(1) {
            if !fields.iter().any(|(n, t)| n == &p.name && t == &p.ty) {
                self.errors.push(TemplateError::Manifest {
                    loc: sloc(file, at),
                    message: format!(
                        "falloff `{}` reads `{}: {}`, which the light struct does not have",
                        fo.name, p.name, p.ty
                    ),
                });
            }
        }
    }
}
