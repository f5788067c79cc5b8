//! The kernel's facts against Rust's, read from the kernel (`shaders/*.wgsl`, `SHADER`) by naga, with no GPU: every
//! `const` of the shader, its workgroup size and its divergence codes. A change on one side
//! fails here on a machine without Vulkan.

use naga::{BinaryOperator, Block, Expression, Function, Handle, Literal, Module, Statement};
use silentblock::backend::gpu::SHADER;
use silentblock::backend::gpu::buffers::{MAX_BATCH_EVENTS, RAY_UNIFORM_SLOTS};
use silentblock::backend::gpu::layout::WORKGROUP_SIZE;
use silentblock::model::dynamics::{
    FOLD_STEPS, N_STATE, OMEGA, Q, S_D, THETA, V_B, VX_A, VZ_A, X_A, Z_A,
};
use silentblock::model::outcome::{DivergenceReason, WELFORD_BLOCK};
use silentblock::model::params::{MODULE, RODS};
use silentblock::model::real::Real;
use silentblock::model::road::{NO_HIT, ROAD_ARCS, ROAD_SEGMENTS};

/// A scalar as the kernel holds it.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Value {
    U32(u32),
    F32(f32),
}

/// A Rust count or index as the kernel's u32.
fn u(x: impl TryInto<u32, Error: std::fmt::Debug>) -> Value {
    Value::U32(x.try_into().expect("fits a u32"))
}

/// A Rust f64 as the kernel's f32: its rounding.
fn f(x: f64) -> Value {
    Value::F32(x as f32)
}

/// Every `const` of the kernel with its Rust twin: (name in the shader, Rust's value). A new
/// const of the shader is one line here, or one in `SHADER_LOCAL`.
fn twins() -> Vec<(&'static str, Value)> {
    vec![
        ("N_STATE", u(N_STATE)),
        ("RODS", u(RODS)),
        ("MODULE", u(MODULE)),
        ("NO_HIT", f(NO_HIT)),
        ("FOLD_STEPS", u(FOLD_STEPS)),
        ("ROAD_SEGMENTS", u(ROAD_SEGMENTS)),
        ("ROAD_ARCS", u(ROAD_ARCS)),
        ("RAY_UNIFORM_SLOTS", u(RAY_UNIFORM_SLOTS)),
        ("BATCH_EVENTS", u(MAX_BATCH_EVENTS)),
        ("X_A", u(X_A)),
        ("Z_A", u(Z_A)),
        ("VX_A", u(VX_A)),
        ("VZ_A", u(VZ_A)),
        ("Q", u(Q)),
        ("THETA", u(THETA)),
        ("V_B", u(V_B)),
        ("OMEGA", u(OMEGA)),
        ("S_D", u(S_D)),
        // The kernel counts samples in f32 (Welford's n).
        ("WELFORD_BLOCK", f(WELFORD_BLOCK.into())),
        // The rotation kinematics' series thresholds, the kernel's f32 ones.
        ("SINC_SERIES_BELOW", f(<f32 as Real>::SINC_SERIES_BELOW)),
        ("RATE_SERIES_BELOW", f(<f32 as Real>::RATE_SERIES_BELOW)),
    ]
}

/// Consts of the kernel that have no Rust twin, each with the reason: (name, why).
const SHADER_LOCAL: &[(&str, &str)] = &[(
    "REACH_MARGIN_M",
    "how far a hub may move along x within one step, for a software adapter's chunk budget \
     (schedule.rs); no physics reads it",
)];

fn module() -> Module {
    naga::front::wgsl::parse_str(SHADER).unwrap_or_else(|e| panic!("{}", e.emit_to_string(SHADER)))
}

/// The value of a constant expression of the module (naga evaluates const expressions, so
/// an initializer written as `A + 1u` is a literal here too).
fn global_value(module: &Module, e: Handle<Expression>) -> Value {
    match module.global_expressions[e] {
        Expression::Literal(Literal::U32(v)) => Value::U32(v),
        Expression::Literal(Literal::F32(v)) => Value::F32(v),
        Expression::Constant(c) => global_value(module, module.constants[c].init),
        ref other => panic!("a const of a form this test does not read: {other:?}"),
    }
}

/// (name, value) of every `const` of the shader.
fn shader_consts(module: &Module) -> Vec<(String, Value)> {
    module
        .constants
        .iter()
        .map(|(_, c)| {
            let name = c.name.clone().expect("a named const");
            (name, global_value(module, c.init))
        })
        .collect()
}

#[test]
fn every_const_of_the_kernel_equals_its_rust_twin() {
    let module = module();
    let twins = twins();
    let consts = shader_consts(&module);
    for (name, value) in &consts {
        if SHADER_LOCAL.iter().any(|(n, _)| n == name) {
            continue;
        }
        let Some((_, rust)) = twins.iter().find(|(n, _)| n == name) else {
            panic!(
                "the kernel's const {name} = {value:?} has no Rust twin: add it to `twins` (or, \
                 with a reason, to `SHADER_LOCAL`) in tests/silentblock/kernel.rs"
            );
        };
        assert_eq!(value, rust, "the kernel's {name} against Rust's");
    }
    let listed = twins.iter().map(|(n, _)| *n);
    for name in listed.chain(SHADER_LOCAL.iter().map(|(n, _)| *n)) {
        assert!(
            consts.iter().any(|(n, _)| n == name),
            "{name} is listed in tests/silentblock/kernel.rs but is no const of the kernel"
        );
    }
}

#[test]
fn the_kernels_workgroup_size_is_the_hosts() {
    let module = module();
    assert!(!module.entry_points.is_empty());
    for ep in &module.entry_points {
        assert_eq!(
            ep.workgroup_size,
            [WORKGROUP_SIZE, 1, 1],
            "@workgroup_size of {}",
            ep.name
        );
    }
}

/// What the kernel's `divergence` does with a code, in the order of its statements.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Step {
    /// `first_nonfinite3(v, first)`: the non-finite codes of the three states from `first`.
    ThreeStates { first: u32 },
    /// `code = c`.
    Code(u32),
    /// `return c`.
    Return(u32),
    /// `return c + j`, j an element.
    ReturnPerElement(u32),
}

fn function<'a>(module: &'a Module, name: &str) -> (Handle<Function>, &'a Function) {
    module
        .functions
        .iter()
        .find(|(_, f)| f.name.as_deref() == Some(name))
        .unwrap_or_else(|| panic!("no function {name} in the kernel"))
}

/// The u32 an expression of `f` is, where it is a literal or a const.
fn literal(module: &Module, f: &Function, e: Handle<Expression>) -> Option<u32> {
    match f.expressions[e] {
        Expression::Literal(Literal::U32(v)) => Some(v),
        Expression::Constant(c) => match global_value(module, module.constants[c].init) {
            Value::U32(v) => Some(v),
            Value::F32(_) => None,
        },
        _ => None,
    }
}

/// Whether `e` is the local variable `name` of `f`.
fn is_local(f: &Function, e: Handle<Expression>, name: &str) -> bool {
    matches!(f.expressions[e], Expression::LocalVariable(v)
        if f.local_variables[v].name.as_deref() == Some(name))
}

/// The steps of `block` of `f` (the kernel's `divergence`), depth first in source order.
fn steps(module: &Module, f: &Function, three: Handle<Function>, block: &Block) -> Vec<Step> {
    let mut out = Vec::new();
    for s in block.iter() {
        match s {
            Statement::Call {
                function,
                arguments,
                ..
            } if *function == three => {
                let first = literal(module, f, arguments[1]).expect("a literal first state");
                out.push(Step::ThreeStates { first });
            }
            Statement::Store { pointer, value } if is_local(f, *pointer, "code") => {
                if let Some(c) = literal(module, f, *value) {
                    out.push(Step::Code(c));
                }
            }
            Statement::Return { value: Some(v) } => match f.expressions[*v] {
                Expression::Binary {
                    op: BinaryOperator::Add,
                    left,
                    ..
                } => out.push(Step::ReturnPerElement(
                    literal(module, f, left).expect("a literal base code"),
                )),
                _ => out.extend(literal(module, f, *v).map(Step::Return)),
            },
            Statement::If { accept, reject, .. } => {
                out.extend(steps(module, f, three, accept));
                out.extend(steps(module, f, three, reject));
            }
            Statement::Loop {
                body, continuing, ..
            } => {
                out.extend(steps(module, f, three, body));
                out.extend(steps(module, f, three, continuing));
            }
            Statement::Block(b) => out.extend(steps(module, f, three, b)),
            _ => {}
        }
    }
    out
}

/// The kernel's `divergence` gives each reason the code `DivergenceReason::code` gives it and
/// tests them in Rust's order (`dynamics::divergence_tests`): the states in order (three at
/// a time by `first_nonfinite3`, VZ_A and S_D alone), the acceleration, the elements, the
/// rotation and the two vertical travels; 0 for none.
#[test]
fn the_kernels_divergence_codes_are_rusts() {
    use DivergenceReason::*;
    let module = module();
    let (three, three_fn) = function(&module, "first_nonfinite3");
    let (_, div) = function(&module, "divergence");
    let code = |r: DivergenceReason| r.code();
    let nonfinite = |state: usize| code(NonFinite { state });
    let want = vec![
        Step::ThreeStates { first: X_A as u32 },
        Step::Code(nonfinite(VZ_A)),
        Step::ThreeStates { first: Q as u32 },
        Step::ThreeStates {
            first: THETA as u32,
        },
        Step::ThreeStates { first: V_B as u32 },
        Step::ThreeStates {
            first: OMEGA as u32,
        },
        Step::Code(nonfinite(S_D)),
        Step::Return(code(Acceleration)),
        Step::ReturnPerElement(code(Extension { element: 0 })),
        Step::Return(code(Rotation)),
        Step::Return(code(BodyTravel)),
        Step::Return(code(CarrierTravel)),
        Step::Return(0),
    ];
    assert_eq!(steps(&module, div, three, &div.body), want);
    // Each element's code is the first element's plus its index, as the kernel adds j.
    for element in 0..=MODULE {
        assert_eq!(
            code(Extension { element }),
            code(Extension { element: 0 }) + element as u32
        );
    }
    // first_nonfinite3(v, first): first + k for component k = 1, 2, 3 (z, y, x: the last
    // store wins, so x's is reported first), which is NonFinite { state: first + k - 1 }.
    let mut offsets = Vec::new();
    for s in three_fn.body.iter() {
        if let Statement::If { accept, .. } = s {
            for s in accept.iter() {
                if let Statement::Store { pointer, value } = s
                    && is_local(three_fn, *pointer, "code")
                    && let Expression::Binary {
                        op: BinaryOperator::Add,
                        left,
                        right,
                    } = three_fn.expressions[*value]
                    && matches!(three_fn.expressions[left], Expression::FunctionArgument(1))
                {
                    offsets.push(literal(&module, three_fn, right).expect("a literal offset"));
                }
            }
        }
    }
    assert_eq!(offsets, [3, 2, 1], "first_nonfinite3's codes, z, y, x");
    for first in [X_A, Q, THETA, V_B, OMEGA] {
        for k in 1..=3 {
            assert_eq!(nonfinite(first + k - 1), (first + k) as u32);
        }
    }
}
