use super::*;

fn run(src: &str, f: &str, args: Vec<Value>, p: Precision) -> Result<Option<Value>, Error> {
    let module = naga::front::wgsl::parse_str(src).expect("test WGSL parses");
    Interpreter::new(&module, p).call(f, args)
}

fn f64_of(src: &str, args: Vec<Value>) -> f64 {
    match run(src, "f", args, Precision::F64).unwrap() {
        Some(Value::F(x)) => x,
        other => panic!("{other:?}"),
    }
}

#[test]
fn loops_switches_and_variables_run_as_wgsl_says() {
    let src = "
fn f(n: u32) -> f32 {
    var s = 0.0;
    for (var i = 0u; i < n; i += 1u) {
        if i == 2u { continue; }
        switch i {
            case 0u, 1u: { s += 1.0; }
            case 5u: { break; }
            default: { s += f32(i); }
        }
        if i > 6u { break; }
    }
    return s;
}";
    // i = 0, 1 add 1 each; 2 skipped; 3, 4, 6, 7 add themselves; 5 leaves
    // only the switch; 7 > 6 ends the loop.
    assert_eq!(
        f64_of(src, vec![Value::U(100)]),
        2.0 + 3.0 + 4.0 + 6.0 + 7.0
    );
}

#[test]
fn matrices_multiply_column_major_as_wgsl_does() {
    let src = "
fn f(v: vec4<f32>) -> f32 {
    let m = mat4x4<f32>(vec4<f32>(1.0, 0.0, 0.0, 0.0), vec4<f32>(0.0, 2.0, 0.0, 0.0),
                        vec4<f32>(0.0, 0.0, 3.0, 0.0), vec4<f32>(10.0, 20.0, 30.0, 1.0));
    let w = m * v;
    let u = v * m;
    return w.x + 100.0 * w.y + 10000.0 * w.z + u.w;
}";
    // m * (1,1,1,1) = (11, 22, 33, 1); (1,1,1,1) * m's last column = 61.
    assert_eq!(
        f64_of(src, vec![Value::floats(&[1.0, 1.0, 1.0, 1.0])]),
        11.0 + 2200.0 + 330000.0 + 61.0
    );
}

#[test]
fn structs_arrays_and_pointers_read_and_write_their_members() {
    let src = "
struct L { position: vec3<f32>, r0: f32 }
fn g(p: ptr<function, f32>) { *p = *p * 2.0; }
fn f(x: f32) -> f32 {
    var ls = array<L, 2>(L(vec3<f32>(1.0, 2.0, 3.0), 0.5), L(vec3<f32>(4.0), 1.5));
    ls[1].position.y = x;
    var t = ls[0].r0;
    g(&t);
    return ls[1].position.y + ls[1].r0 + t;
}";
    assert_eq!(f64_of(src, vec![Value::F(7.0)]), 7.0 + 1.5 + 1.0);
}

#[test]
fn f32_mode_rounds_each_operation_and_f64_mode_does_not() {
    let src = "fn f(x: f32) -> f32 { return (x + 1e-8) - x; }";
    let exact = f64_of(src, vec![Value::F(1.0)]);
    // The literal is an f32: 1e-8 to its nearest f32.
    assert!((exact - 1e-8f32 as f64).abs() < 1e-22, "{exact}");
    let gpu = run(src, "f", vec![Value::F(1.0)], Precision::F32).unwrap();
    assert_eq!(gpu, Some(Value::F(0.0)), "1 + 1e-8 is 1 in f32");
}

#[test]
fn the_first_non_finite_value_is_located_at_its_expression() {
    let src = "fn f(d: f32) -> f32 {\n    let k = 1.0;\n    let q = k / d;\n    return q * 0.0;\n}";
    let module = naga::front::wgsl::parse_str(src).unwrap();
    let mut it = Interpreter::new(&module, Precision::F64);
    let v = it.call("f", vec![Value::F(0.0)]).unwrap();
    assert!(matches!(v, Some(Value::F(x)) if x.is_nan()));
    let first = it.first_non_finite().expect("inf met").clone();
    assert_eq!(first.value, Value::F(f64::INFINITY));
    let at = first.span.location(src);
    assert_eq!(
        (at.line_number, &src[first.span.to_range().unwrap()]),
        (3, "k / d")
    );
}

#[test]
fn a_derivative_is_named_not_guessed() {
    let src = "@fragment fn f(@location(0) p: vec3<f32>) -> @location(0) vec4<f32> {\n    return vec4<f32>(dpdx(p), 1.0);\n}";
    let e = run(src, "f", vec![Value::floats(&[0.0; 3])], Precision::F64).unwrap_err();
    assert!(e.what.contains("dpdx"), "{e}");
}

#[test]
fn discard_is_an_outcome_of_a_fragment_entry_point() {
    let src = "@fragment fn f(@location(0) a: f32) -> @location(0) vec4<f32> {\n    if a < 0.5 { discard; }\n    return vec4<f32>(a);\n}";
    let module = naga::front::wgsl::parse_str(src).unwrap();
    let mut it = Interpreter::new(&module, Precision::F64);
    assert_eq!(
        it.run("f", vec![Value::F(0.2)]).unwrap(),
        Outcome::Discarded
    );
    assert_eq!(
        it.run("f", vec![Value::F(0.7)]).unwrap(),
        Outcome::Returned(Some(Value::floats(&[0.7; 4])))
    );
}

#[test]
fn built_ins_follow_wgsl_definitions() {
    let src = "
fn f(x: vec3<f32>) -> f32 {
    let n = normalize(x);
    let r = reflect(vec3<f32>(1.0, -1.0, 0.0), vec3<f32>(0.0, 1.0, 0.0));
    let s = smoothstep(0.0, 2.0, x.x + 1.0);
    let c = clamp(vec3<f32>(-1.0, 0.5, 3.0), vec3<f32>(0.0), vec3<f32>(1.0));
    let m = mix(vec3<f32>(0.0), vec3<f32>(2.0), 0.25);
    let sel = select(1.0, 2.0, all(c >= vec3<f32>(x.x)));
    return n.z + r.y + s + c.x + c.y + c.z + m.x + sel + round(x.y - 0.5) + fract(x.x - 0.25);
}";
    let want = 0.8 + 1.0 + 0.5 + 0.0 + 0.5 + 1.0 + 0.5 + 2.0 + 2.0 + 0.75;
    let got = f64_of(src, vec![Value::floats(&[0.0, 3.0, 4.0])]);
    assert!((got - want).abs() < 1e-12, "{got} vs {want}");
}

#[test]
fn integer_division_by_zero_is_defined_as_wgsl_defines_it() {
    let src = "fn f(a: i32, b: i32) -> f32 { return f32(a / b) + 10.0 * f32(a % b); }";
    assert_eq!(f64_of(src, vec![Value::I(7), Value::I(0)]), 7.0);
}

#[test]
fn a_masked_infinity_is_not_reported_but_the_one_that_propagates_is() {
    // `towards` at r2 = 0: inverseSqrt(0) is inf, d * inf is NaN, and the
    // select throws both away. The falloff's 1 / r2 reaches the result.
    let src = "fn towards(d: vec3<f32>) -> vec3<f32> {\n    let r2 = dot(d, d);\n    return select(vec3<f32>(0.0), d * inverseSqrt(r2), r2 > 1e-30);\n}\nfn f(r: f32) -> f32 {\n    let l = towards(vec3<f32>(r, 0.0, 0.0));\n    let clamped = min(1.0 / r, 1e8);\n    let falloff = 1.0 / (r * r);\n    return l.x + clamped + falloff;\n}";
    let module = naga::front::wgsl::parse_str(src).unwrap();
    let mut it = Interpreter::new(&module, Precision::F32);
    let v = it.call("f", vec![Value::F(0.0)]).unwrap();
    assert_eq!(v, Some(Value::F(f64::INFINITY)));
    let first = it.first_non_finite().expect("the falloff's inf");
    assert_eq!(&src[first.span.to_range().unwrap()], "1.0 / (r * r)");
    assert_eq!(first.function, "f");
    // Where nothing propagates, nothing is left.
    let guarded =
        "fn g(r: f32) -> f32 {\n    return select(0.0, 1.0 / r, r > 0.0) + min(1.0 / r, 1e8);\n}";
    let module = naga::front::wgsl::parse_str(guarded).unwrap();
    let mut it = Interpreter::new(&module, Precision::F32);
    assert_eq!(
        it.call("g", vec![Value::F(0.0)]).unwrap(),
        Some(Value::F(1e8))
    );
    assert_eq!(it.first_non_finite(), None);
}
