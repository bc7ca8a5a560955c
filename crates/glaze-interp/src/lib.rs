//! An interpreter of naga IR: a shader's functions evaluated on the CPU,
//! in f64 (the reference) or rounded to f32 after every operation (what
//! the GPU's arithmetic does to the same code).
//!
//! glaze uses it on a generated variant's own module — the material's
//! selected, pruned nodes in their order, every template function they
//! call, the library's light and falloff functions, the light loops — so
//! any material, a user's included, has an f64 reference without a line
//! of formula written for it. It covers what templates may contain:
//! scalars, vectors, matrices, structs and arrays; `let`, `var`, pointers
//! into variables; `if`, `switch`, loops with `break`/`continue`; calls;
//! the WGSL built-ins of arithmetic and geometry; `discard`; texture
//! samples through a [`Host`]. What it cannot evaluate — a derivative, an
//! atomic, a texture query — is an [`Error`] naming it, never a guess.
//!
//! ```
//! let module = naga::front::wgsl::parse_str(
//!     "fn f(x: vec3<f32>) -> f32 { return length(x) / 2.0; }",
//! ).unwrap();
//! let mut it = glaze_interp::Interpreter::new(&module, glaze_interp::Precision::F64);
//! let v = it.call("f", vec![glaze_interp::Value::floats(&[3.0, 4.0, 0.0])]).unwrap();
//! assert_eq!(v, Some(glaze_interp::Value::F(2.5)));
//! ```

mod masking;
mod ops;
mod value;

use std::collections::BTreeMap;

use naga::{Expression, Function, Handle, Module, Span, Statement, TypeInner};

use ops::Round;
pub use value::{Place, Root, Value, from_floats, struct_by_name, zero};

/// How floats are rounded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Precision {
    /// No rounding: the reference.
    F64,
    /// Every float result rounded to f32, as the GPU holds it.
    F32,
}

/// What the interpreter cannot do itself: sampling textures.
pub trait Host {
    /// `textureSample(image, sampler, coordinate)` (at `level`, when the
    /// shader names one): RGBA.
    fn sample(
        &self,
        image: Handle<naga::GlobalVariable>,
        coordinate: &[f64],
        level: Option<f64>,
    ) -> Result<[f64; 4], String>;
}

/// A host without textures: a sample is an error naming the texture.
pub struct NoTextures;

impl Host for NoTextures {
    fn sample(
        &self,
        _: Handle<naga::GlobalVariable>,
        _: &[f64],
        _: Option<f64>,
    ) -> Result<[f64; 4], String> {
        Err("a texture sample (no textures given)".into())
    }
}

/// Where evaluation stopped, or what it met first.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{what} (in `{function}`)")]
pub struct Error {
    pub what: String,
    pub function: String,
    /// In the module's source, where the front end recorded it.
    pub span: Span,
}

/// An expression whose value held a NaN or an infinity.
#[derive(Clone, Debug, PartialEq)]
pub struct NonFinite {
    pub function: String,
    pub span: Span,
    pub value: Value,
    /// Where it was computed: the call depth, the expression, and the
    /// call statements' results that led there (one per enclosing
    /// depth), so that a caller that masks the value can retract it.
    depth: u32,
    handle: Handle<Expression>,
    calls: Vec<u64>,
}

/// What an entry point or function did.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    Returned(Option<Value>),
    /// It executed `discard`.
    Discarded,
}

enum Flow {
    Next,
    Break,
    Continue,
    Return(Option<Value>),
    Kill,
}

/// The deepest call chain evaluated (templates do not recurse; WGSL
/// forbids it).
const MAX_DEPTH: u32 = 64;

/// The most iterations of one loop: past it, the loop is reported rather
/// than run forever.
pub const MAX_ITERATIONS: u64 = 1 << 20;

pub struct Interpreter<'m> {
    module: &'m Module,
    round: Round,
    globals: Vec<Option<Value>>,
    host: &'m dyn Host,
    /// The module's WGSL, where known: an f32 literal is read in f64 as
    /// it is written there.
    source: Option<&'m str>,
    /// Each active call's local variables, by depth (a pointer argument
    /// names its caller's).
    stack: Vec<Vec<Value>>,
    /// The non-finite values met and not masked since (see
    /// [`Interpreter::first_non_finite`]), in evaluation order.
    non_finite: Vec<NonFinite>,
    /// Each active call statement's serial number, by depth: a record
    /// made inside a call names it, so that masking the call's result
    /// retracts that call's records and no earlier iteration's.
    calls: Vec<u64>,
    next_call: u64,
    /// With [`Interpreter::with_trace`]: every float value computed, with
    /// where, in evaluation order (at most `MAX_TRACE`).
    trace: Option<Vec<(Span, Vec<f64>)>>,
}

/// The most values a trace holds.
pub const MAX_TRACE: usize = 1 << 20;

struct Frame<'a> {
    function: &'a Function,
    name: &'a str,
    args: Vec<Value>,
    values: Vec<Option<Value>>,
    /// Its index in the interpreter's stack of locals.
    depth: u32,
    /// Each call result's call, by serial number (see `calls`).
    call_serials: BTreeMap<Handle<Expression>, u64>,
}

impl<'m> Interpreter<'m> {
    pub fn new(module: &'m Module, precision: Precision) -> Self {
        Self {
            module,
            round: Round(precision == Precision::F32),
            globals: vec![None; module.global_variables.len()],
            host: &NoTextures,
            source: None,
            stack: Vec::new(),
            non_finite: Vec::new(),
            calls: Vec::new(),
            next_call: 0,
            trace: None,
        }
    }

    pub fn with_host(mut self, host: &'m dyn Host) -> Self {
        self.host = host;
        self
    }

    /// The WGSL `module` was parsed from: in f64 mode each float literal
    /// is then the number written (`3.14159265358979`, not the f32 nearest
    /// it).
    pub fn with_source(mut self, source: &'m str) -> Self {
        self.source = Some(source);
        self
    }

    /// Records every float value computed, with its span: two runs in
    /// different precisions can then be compared expression by
    /// expression.
    pub fn with_trace(mut self) -> Self {
        self.trace = Some(Vec::new());
        self
    }

    /// The recorded values (empty without [`Interpreter::with_trace`]).
    pub fn take_trace(&mut self) -> Vec<(Span, Vec<f64>)> {
        self.trace.take().unwrap_or_default()
    }

    /// The first NaN or infinity met that reached a result: a value that
    /// a later operation masked (the branch `select` did not take, the
    /// infinity `min` clamped, a comparison's operand) is retracted, so
    /// that `select(0.0, d * inverseSqrt(r2), r2 > 1e-30)` at r2 = 0 is
    /// not reported. A value masked by control flow (stored, then left
    /// unused by an `if`) stays recorded.
    pub fn first_non_finite(&self) -> Option<&NonFinite> {
        self.non_finite.first()
    }

    pub fn module(&self) -> &'m Module {
        self.module
    }

    /// The global variable named `name`.
    pub fn global(&self, name: &str) -> Option<Handle<naga::GlobalVariable>> {
        self.module
            .global_variables
            .iter()
            .find(|(_, g)| g.name.as_deref() == Some(name))
            .map(|(h, _)| h)
    }

    /// Sets the value global `h` holds (a uniform's contents), rounded to
    /// f32 in f32 mode.
    pub fn set_global(&mut self, h: Handle<naga::GlobalVariable>, v: Value) {
        let v = if self.round.0 { v.to_f32() } else { v };
        self.globals[h.index()] = Some(v);
    }

    /// Calls the function or entry point named `name`.
    pub fn call(&mut self, name: &'m str, args: Vec<Value>) -> Result<Option<Value>, Error> {
        match self.run(name, args)? {
            Outcome::Returned(v) => Ok(v),
            Outcome::Discarded => Err(Error {
                what: "discard outside a fragment entry point".into(),
                function: name.into(),
                span: Span::UNDEFINED,
            }),
        }
    }

    /// Runs the function or entry point named `name` on `args` (rounded to
    /// f32 in f32 mode).
    pub fn run(&mut self, name: &'m str, args: Vec<Value>) -> Result<Outcome, Error> {
        let args: Vec<Value> = if self.round.0 {
            args.iter().map(Value::to_f32).collect()
        } else {
            args
        };
        let module = self.module;
        if let Some(ep) = module.entry_points.iter().find(|e| e.name == name) {
            return self.invoke(&ep.function, &ep.name, args, 0);
        }
        let (_, f) = module
            .functions
            .iter()
            .find(|(_, f)| f.name.as_deref() == Some(name))
            .ok_or_else(|| Error {
                what: format!("no function `{name}`"),
                function: name.into(),
                span: Span::UNDEFINED,
            })?;
        self.invoke(f, name, args, 0)
    }

    fn invoke(
        &mut self,
        function: &'m Function,
        name: &'m str,
        args: Vec<Value>,
        depth: u32,
    ) -> Result<Outcome, Error> {
        let fail = |what: String| Error {
            what,
            function: name.into(),
            span: Span::UNDEFINED,
        };
        if depth > MAX_DEPTH {
            return Err(fail("calls nested too deeply".into()));
        }
        let mut frame = Frame {
            function,
            name,
            args,
            values: vec![None; function.expressions.len()],
            depth,
            call_serials: BTreeMap::new(),
        };
        self.stack.truncate(depth as usize);
        self.stack
            .push(Vec::with_capacity(function.local_variables.len()));
        for (_, lv) in function.local_variables.iter() {
            let v = match lv.init {
                Some(init) => self.expr(&mut frame, init, depth)?,
                None => zero(self.module, lv.ty)
                    .ok_or_else(|| fail("a local without a zero value".into()))?,
            };
            self.stack[depth as usize].push(v);
        }
        let out = match self.block(&mut frame, &function.body, depth)? {
            Flow::Return(v) => Outcome::Returned(v),
            Flow::Kill => Outcome::Discarded,
            _ => Outcome::Returned(None),
        };
        self.stack.truncate(depth as usize);
        Ok(out)
    }

    fn block(
        &mut self,
        f: &mut Frame<'m>,
        block: &'m naga::Block,
        depth: u32,
    ) -> Result<Flow, Error> {
        for (s, span) in block.span_iter() {
            let flow = self.statement(f, s, *span, depth)?;
            if !matches!(flow, Flow::Next) {
                return Ok(flow);
            }
        }
        Ok(Flow::Next)
    }

    fn statement(
        &mut self,
        f: &mut Frame<'m>,
        s: &'m Statement,
        span: Span,
        depth: u32,
    ) -> Result<Flow, Error> {
        let fail = |what: String, f: &Frame<'_>| Error {
            what,
            function: f.name.into(),
            span,
        };
        Ok(match s {
            Statement::Emit(range) => {
                for h in range.clone() {
                    let v = self.compute(f, h, depth)?;
                    f.values[h.index()] = Some(v);
                }
                Flow::Next
            }
            Statement::Block(b) => self.block(f, b, depth)?,
            Statement::If {
                condition,
                accept,
                reject,
            } => match self.expr(f, *condition, depth)? {
                Value::B(true) => self.block(f, accept, depth)?,
                Value::B(false) => self.block(f, reject, depth)?,
                other => return Err(fail(format!("if on {other:?}"), f)),
            },
            Statement::Switch { selector, cases } => {
                let sel = self.expr(f, *selector, depth)?;
                let at = cases
                    .iter()
                    .position(|c| match (c.value, &sel) {
                        (naga::SwitchValue::I32(x), Value::I(y)) => x == *y,
                        (naga::SwitchValue::U32(x), Value::U(y)) => x == *y,
                        _ => false,
                    })
                    .or_else(|| {
                        cases
                            .iter()
                            .position(|c| c.value == naga::SwitchValue::Default)
                    });
                let mut flow = Flow::Next;
                if let Some(mut i) = at {
                    loop {
                        flow = self.block(f, &cases[i].body, depth)?;
                        if !cases[i].fall_through || !matches!(flow, Flow::Next) {
                            break;
                        }
                        i += 1;
                        if i == cases.len() {
                            break;
                        }
                    }
                }
                // A `break` leaves the switch, not an enclosing loop.
                match flow {
                    Flow::Break => Flow::Next,
                    other => other,
                }
            }
            Statement::Loop {
                body,
                continuing,
                break_if,
            } => {
                let mut n = 0u64;
                loop {
                    n += 1;
                    if n > MAX_ITERATIONS {
                        return Err(fail(
                            format!("a loop ran past {MAX_ITERATIONS} iterations"),
                            f,
                        ));
                    }
                    match self.block(f, body, depth)? {
                        Flow::Break => break Flow::Next,
                        flow @ (Flow::Return(_) | Flow::Kill) => break flow,
                        Flow::Next | Flow::Continue => {}
                    }
                    match self.block(f, continuing, depth)? {
                        Flow::Break => break Flow::Next,
                        flow @ (Flow::Return(_) | Flow::Kill) => break flow,
                        _ => {}
                    }
                    if let Some(b) = break_if
                        && matches!(self.expr(f, *b, depth)?, Value::B(true))
                    {
                        break Flow::Next;
                    }
                }
            }
            Statement::Break => Flow::Break,
            Statement::Continue => Flow::Continue,
            Statement::Return { value } => Flow::Return(match value {
                Some(v) => Some(self.expr(f, *v, depth)?),
                None => None,
            }),
            Statement::Kill => Flow::Kill,
            Statement::Store { pointer, value } => {
                let v = self.expr(f, *pointer, depth)?;
                let Value::Pointer(place) = v else {
                    return Err(fail(format!("a store through {v:?}"), f));
                };
                let value = self.expr(f, *value, depth)?;
                let name = f.name;
                let slot = self.place_mut(&place).ok_or_else(|| Error {
                    what: "a store to an unset place".into(),
                    function: name.into(),
                    span,
                })?;
                *slot = value;
                Flow::Next
            }
            Statement::Call {
                function,
                arguments,
                result,
            } => {
                let args = arguments
                    .iter()
                    .map(|a| self.expr(f, *a, depth))
                    .collect::<Result<Vec<_>, _>>()?;
                let callee = &self.module.functions[*function];
                let name = callee.name.as_deref().unwrap_or("<unnamed>");
                let serial = self.next_call;
                self.next_call += 1;
                self.calls.truncate(depth as usize);
                self.calls.push(serial);
                let out = self.invoke(callee, name, args, depth + 1);
                self.calls.truncate(depth as usize);
                if let Some(r) = result {
                    f.call_serials.insert(*r, serial);
                }
                let out = match out? {
                    Outcome::Returned(v) => v,
                    Outcome::Discarded => return Ok(Flow::Kill),
                };
                if let (Some(r), Some(v)) = (result, out) {
                    f.values[r.index()] = Some(v);
                }
                Flow::Next
            }
            other => return Err(fail(format!("statement {}", statement_name(other)), f)),
        })
    }

    fn place_mut(&mut self, place: &Place) -> Option<&mut Value> {
        let mut v = match place.root {
            Root::Local(d, h) => self.stack.get_mut(d as usize)?.get_mut(h.index())?,
            Root::Global(h) => self.globals[h.index()].as_mut()?,
        };
        for &i in &place.path {
            v = v.element_mut(i)?;
        }
        Some(v)
    }

    fn load(&self, place: &Place) -> Option<Value> {
        let mut v = match place.root {
            Root::Local(d, h) => self.stack.get(d as usize)?.get(h.index())?,
            Root::Global(h) => self.globals[h.index()].as_ref()?,
        };
        for &i in &place.path {
            v = v.element(i)?;
        }
        Some(v.clone())
    }

    /// The value of `h`: as emitted, or (for what is never emitted:
    /// literals, constants, arguments, variables) computed now.
    fn expr(
        &mut self,
        f: &mut Frame<'m>,
        h: Handle<Expression>,
        depth: u32,
    ) -> Result<Value, Error> {
        if let Some(v) = &f.values[h.index()] {
            return Ok(v.clone());
        }
        let v = self.compute(f, h, depth)?;
        if !matches!(f.function.expressions[h], Expression::Load { .. }) {
            f.values[h.index()] = Some(v.clone());
        }
        Ok(v)
    }

    fn compute(
        &mut self,
        f: &mut Frame<'m>,
        h: Handle<Expression>,
        depth: u32,
    ) -> Result<Value, Error> {
        let span = f.function.expressions.get_span(h);
        let name = f.name;
        let v = self.compute_inner(f, h, depth).map_err(|e| match e {
            Fail::Here(what) => Error {
                what,
                function: name.into(),
                span,
            },
            Fail::Inner(e) => e,
        })?;
        if let Some(t) = &mut self.trace
            && t.len() < MAX_TRACE
            && let Some(floats) = v.as_floats()
        {
            t.push((span, floats));
        }
        if v.any_non_finite() {
            if self.non_finite.len() < masking::MAX_RECORDS {
                self.non_finite.push(NonFinite {
                    function: name.into(),
                    span,
                    value: v.clone(),
                    depth,
                    handle: h,
                    calls: self
                        .calls
                        .get(..depth as usize)
                        .map(<[_]>::to_vec)
                        .unwrap_or_default(),
                });
            }
        } else if !self.non_finite.is_empty() {
            masking::retract(&mut self.non_finite, f, h);
        }
        Ok(v)
    }

    // Long: one arm per naga expression kind, in the IR's order, so a
    // missing kind is easy to spot against naga's `Expression`.
    fn compute_inner(
        &mut self,
        f: &mut Frame<'m>,
        h: Handle<Expression>,
        depth: u32,
    ) -> Result<Value, Fail> {
        let module = self.module;
        let r = self.round;
        let e = &f.function.expressions[h];
        let sub = |this: &mut Self, f: &mut Frame<'m>, x: Handle<Expression>| {
            this.expr(f, x, depth).map_err(Fail::Inner)
        };
        Ok(match e {
            Expression::Literal(l) => {
                literal(*l, r, self.written(f.function.expressions.get_span(h)))?
            }
            Expression::Constant(c) => self.constant(module.constants[*c].init)?,
            Expression::ZeroValue(ty) => {
                zero(module, *ty).ok_or_else(|| Fail::Here("a zero value of this type".into()))?
            }
            Expression::Compose { ty, components } => {
                let parts = components
                    .iter()
                    .map(|c| sub(self, f, *c))
                    .collect::<Result<Vec<_>, _>>()?;
                compose(module, *ty, parts)?
            }
            Expression::Access { base, index } => {
                let i = match sub(self, f, *index)? {
                    // A negative index is out of range, as one past the end is.
                    Value::I(i) => usize::try_from(i)
                        .map_err(|_| Fail::Here(format!("index {i} out of range")))?,
                    Value::U(i) => i as usize,
                    other => return Err(Fail::Here(format!("an index {other:?}"))),
                };
                access(sub(self, f, *base)?, i)?
            }
            Expression::AccessIndex { base, index } => {
                access(sub(self, f, *base)?, *index as usize)?
            }
            Expression::Splat { size, value } => {
                Value::Vector(vec![sub(self, f, *value)?; *size as usize])
            }
            Expression::Swizzle {
                size,
                vector,
                pattern,
            } => {
                let v = sub(self, f, *vector)?;
                Value::Vector(
                    pattern[..*size as usize]
                        .iter()
                        .map(|c| {
                            v.element(*c as usize)
                                .cloned()
                                .ok_or_else(|| Fail::Here("a swizzle out of range".into()))
                        })
                        .collect::<Result<_, _>>()?,
                )
            }
            Expression::FunctionArgument(i) => f
                .args
                .get(*i as usize)
                .cloned()
                .ok_or_else(|| Fail::Here(format!("argument {i} not given")))?,
            Expression::GlobalVariable(g) => {
                match module.types[module.global_variables[*g].ty].inner {
                    TypeInner::Image { .. } | TypeInner::Sampler { .. } => Value::Handle(*g),
                    _ => Value::Pointer(Place {
                        root: Root::Global(*g),
                        path: Vec::new(),
                    }),
                }
            }
            Expression::LocalVariable(l) => Value::Pointer(Place {
                root: Root::Local(f.depth, *l),
                path: Vec::new(),
            }),
            Expression::Load { pointer } => match sub(self, f, *pointer)? {
                Value::Pointer(p) => self.load(&p).ok_or_else(|| {
                    let what = match p.root {
                        Root::Global(g) => format!(
                            "global `{}` was given no value",
                            module.global_variables[g].name.as_deref().unwrap_or("?")
                        ),
                        Root::Local(..) => "a load out of range".into(),
                    };
                    Fail::Here(what)
                })?,
                other => return Err(Fail::Here(format!("a load from {other:?}"))),
            },
            Expression::ImageSample {
                image,
                coordinate,
                level,
                ..
            } => {
                let Value::Handle(g) = sub(self, f, *image)? else {
                    return Err(Fail::Here("a sample of a non-texture".into()));
                };
                let c = sub(self, f, *coordinate)?
                    .as_floats()
                    .ok_or_else(|| Fail::Here("texture coordinates that are not floats".into()))?;
                let lod = match level {
                    naga::SampleLevel::Exact(l) => sub(self, f, *l)?.as_floats().map(|v| v[0]),
                    naga::SampleLevel::Zero => Some(0.0),
                    _ => None,
                };
                let texel = self.host.sample(g, &c, lod).map_err(Fail::Here)?;
                Value::Vector(texel.iter().map(|x| Value::F(r.f(*x))).collect())
            }
            Expression::Unary { op, expr } => ops::unary(*op, &sub(self, f, *expr)?, r)?,
            Expression::Binary { op, left, right } => {
                let (a, b) = (sub(self, f, *left)?, sub(self, f, *right)?);
                ops::binary(*op, &a, &b, r)?
            }
            Expression::Select {
                condition,
                accept,
                reject,
            } => {
                let (c, a, b) = (
                    sub(self, f, *condition)?,
                    sub(self, f, *accept)?,
                    sub(self, f, *reject)?,
                );
                ops::select(&c, &a, &b)?
            }
            Expression::Relational { fun, argument } => {
                ops::relational(*fun, &sub(self, f, *argument)?)?
            }
            Expression::Math {
                fun,
                arg,
                arg1,
                arg2,
                arg3,
            } => {
                let mut args = vec![sub(self, f, *arg)?];
                for a in [arg1, arg2, arg3].into_iter().flatten() {
                    args.push(sub(self, f, *a)?);
                }
                let refs: Vec<&Value> = args.iter().collect();
                ops::math(*fun, &refs, r)?
            }
            Expression::As {
                expr,
                kind,
                convert,
            } => ops::cast(&sub(self, f, *expr)?, *kind, convert.is_some(), r)?,
            Expression::CallResult(_) => {
                return Err(Fail::Here("a call's result before the call".into()));
            }
            Expression::Derivative { axis, .. } => {
                return Err(Fail::Here(format!(
                    "a derivative ({}): it needs the neighbouring pixels",
                    match axis {
                        naga::DerivativeAxis::X => "dpdx",
                        naga::DerivativeAxis::Y => "dpdy",
                        naga::DerivativeAxis::Width => "fwidth",
                    }
                )));
            }
            Expression::ImageLoad { .. } => return Err(Fail::Here("textureLoad".into())),
            Expression::ImageQuery { .. } => {
                return Err(Fail::Here("a texture query (textureDimensions…)".into()));
            }
            Expression::ArrayLength(_) => return Err(Fail::Here("arrayLength".into())),
            Expression::Override(_) => return Err(Fail::Here("a pipeline override".into())),
            other => return Err(Fail::Here(format!("expression {}", expression_name(other)))),
        })
    }

    /// The number a literal's source text spells, where it spells one.
    fn written(&self, span: Span) -> Option<f64> {
        let text = self.source?.get(span.to_range()?)?;
        text.trim_end_matches(['f', 'h']).parse().ok()
    }

    /// A module-scope constant expression.
    fn constant(&mut self, h: Handle<Expression>) -> Result<Value, Fail> {
        let module = self.module;
        let r = self.round;
        Ok(match &module.global_expressions[h] {
            Expression::Literal(l) => {
                literal(*l, r, self.written(module.global_expressions.get_span(h)))?
            }
            Expression::Constant(c) => self.constant(module.constants[*c].init)?,
            Expression::ZeroValue(ty) => {
                zero(module, *ty).ok_or_else(|| Fail::Here("a zero value of this type".into()))?
            }
            Expression::Compose { ty, components } => {
                let parts = components
                    .iter()
                    .map(|c| self.constant(*c))
                    .collect::<Result<Vec<_>, _>>()?;
                compose(module, *ty, parts)?
            }
            Expression::Splat { size, value } => {
                Value::Vector(vec![self.constant(*value)?; *size as usize])
            }
            other => {
                return Err(Fail::Here(format!(
                    "constant expression {}",
                    expression_name(other)
                )));
            }
        })
    }
}

enum Fail {
    /// At the expression being computed.
    Here(String),
    /// Already located (in a callee, or a sub-expression).
    Inner(Error),
}

impl From<String> for Fail {
    fn from(s: String) -> Self {
        Self::Here(s)
    }
}

fn literal(l: naga::Literal, r: Round, written: Option<f64>) -> Result<Value, Fail> {
    use naga::Literal as L;
    Ok(match l {
        // In f64 the literal the author wrote (from the source where it is
        // known and rounds to this f32; else the shortest decimal that
        // does: 0.55, not 0.550000011920929); in f32 the f32.
        L::F32(x) if !r.0 => Value::F(
            written
                .filter(|w| *w as f32 == x)
                .unwrap_or_else(|| x.to_string().parse().unwrap_or(x as f64)),
        ),
        L::F32(x) => Value::F(x as f64),
        L::F64(x) | L::AbstractFloat(x) => Value::F(r.f(x)),
        L::I32(x) => Value::I(x),
        L::U32(x) => Value::U(x),
        L::AbstractInt(x) => Value::I(x as i32),
        L::Bool(b) => Value::B(b),
        other => return Err(Fail::Here(format!("literal {other:?}"))),
    })
}

fn compose(module: &Module, ty: Handle<naga::Type>, parts: Vec<Value>) -> Result<Value, Fail> {
    Ok(match module.types[ty].inner {
        // vec4(v3, 1.0): the components' scalars, in order.
        TypeInner::Vector { .. } => Value::Vector(
            parts
                .into_iter()
                .flat_map(|p| match p {
                    Value::Vector(c) => c,
                    s => vec![s],
                })
                .collect(),
        ),
        TypeInner::Matrix { .. } => Value::Matrix(parts),
        TypeInner::Struct { .. } => Value::Struct(parts),
        TypeInner::Array { .. } => Value::Array(parts),
        _ => return Err(Fail::Here("a composite of this type".into())),
    })
}

fn access(base: Value, i: usize) -> Result<Value, Fail> {
    match base {
        Value::Pointer(mut p) => {
            p.path.push(i);
            Ok(Value::Pointer(p))
        }
        v => v
            .element(i)
            .cloned()
            // WGSL clamps (or zeroes) an index out of range; a template
            // indexing past its array is reported instead.
            .ok_or_else(|| Fail::Here(format!("index {i} out of range"))),
    }
}

fn statement_name(s: &Statement) -> &'static str {
    match s {
        Statement::ControlBarrier(_) | Statement::MemoryBarrier(_) => "barrier",
        Statement::ImageStore { .. } => "textureStore",
        Statement::Atomic { .. } | Statement::ImageAtomic { .. } => "atomic",
        Statement::WorkGroupUniformLoad { .. } => "workgroupUniformLoad",
        _ => "(ray query, subgroup or cooperative operation)",
    }
}

fn expression_name(e: &Expression) -> &'static str {
    match e {
        Expression::AtomicResult { .. } => "atomic result",
        Expression::WorkGroupUniformLoadResult { .. } => "workgroupUniformLoad result",
        _ => "(ray query, subgroup or cooperative operation)",
    }
}

#[cfg(test)]
mod tests;
