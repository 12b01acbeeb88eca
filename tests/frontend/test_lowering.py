"""Lowering: the LoweredProgram contract, instruction selection, and a differential test
of random expressions against a Python model of the language's integer semantics."""
from __future__ import annotations

from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from tests.support.uc_eval import run

from ucc.diag import DiagnosticError
from ucc.frontend import compile_file, lower_file
from ucc.ir import Label, MInstr
from ucc.profile import default_profile

P = default_profile()


def lower(src: str, path: str = "/tmp/ucc_test.uc"):
    return lower_file(path, P, src)


def instrs(lp):
    return [it for it in lp.body if isinstance(it, MInstr)]


def mn(lp):
    return [i.mnemonic for i in instrs(lp)]


# ---------------------------------------------------------------- the contract
def test_layout_registers_and_ports():
    lp = lower("neuron n\nin a\nin b: -5..5\nout o\nout o2: 0..9\nstate s: u4 = 3\n"
               "param p: -7..7 = -2\nstate t: 0..100\n")
    assert lp.name == "n"
    assert [(r.name, r.index, r.kind, r.lo, r.hi, r.init) for r in lp.registers] == [
        ("s", 0, "state", 0, 15, 3), ("p", 1, "param", -7, 7, -2),
        ("t", 2, "state", 0, 100, 0)]
    lo, hi = P.payload_range
    assert [(x.name, x.index, x.direction, x.lo, x.hi) for x in lp.inputs] == [
        ("a", 0, "in", lo, hi), ("b", 1, "in", -5, 5)]
    assert [(x.name, x.index, x.direction) for x in lp.outputs] == [("o", 0, "out"),
                                                                   ("o2", 1, "out")]
    assert (lp.outputs[1].lo, lp.outputs[1].hi) == (0, 9)
    assert mn(lp) == ["end"]


def test_default_name_is_file_stem():
    assert lower("end\n", "/tmp/my_neuron.uc").name == "my_neuron"


def test_every_instruction_has_a_span_and_one_end():
    lp = lower("state x: i24\nif x > 0 { x = 1 }\nx = x + 2\n")
    assert all(i.span is not None and i.span.line >= 1 for i in instrs(lp))
    assert mn(lp).count("end") == 1 and mn(lp)[-1] == "end"
    lp = lower("state x: i24\nx = 1\nend\n")
    assert mn(lp) == ["ldi", "end"]


def test_unrounded_shift_flag():
    lp = lower("state x: i24\nstate n: 0..5\nx = x >> 3\nx = x >> n\n"
               "x = shr_floor(x, 3)\nx = shr_round(x, 2)\n")
    got = [(i.mnemonic, i.flags) for i in instrs(lp)][:4]
    assert got == [("srai", ("unrounded-shr",)), ("sra", ("unrounded-shr",)),
                   ("srai", ()), ("srari", ())]


def test_immediate_forms_and_materialisation():
    lp = lower("state x: i24\nx = x + 5\nx = x - 7\nx = x & 255\nx = x | 1\n"
               "x = x ^ 2\nx = x << 2\nx = x < 10\nx = 3 + x\n")
    assert mn(lp)[:-1] == ["addi", "addi", "andi", "ori", "xori", "slli", "slti", "addi"]
    assert instrs(lp)[1].args == [0, 0, -7]
    lp = lower("state x: i24\nx = x + 40000\nx = 4063232\nx = 4063233\n")
    assert mn(lp)[:-1] == ["ldi", "add", "lui", "lui", "ori"]


def test_raw_register_reserves_it():
    src = "state x: i24\nlet a = x + 1\nlet b = a + 1\nmov r2, b\nx = b\n"
    lp = lower(src)
    assert all(2 not in i.args[:1] for i in instrs(lp) if i.mnemonic != "mov")
    assert instrs(lp)[0].args[0] == 1 and instrs(lp)[1].args[0] == 3


def test_temporaries_are_freed():
    # 14 statements, each needing temporaries, in a 16-register file with 1 state
    src = "state x: i24\n" + "x = (x + 1) * (x + 2) - (x * 3)\n" * 14
    lp = lower(src)
    assert max(a for i in instrs(lp) for a in i.args[:1]) <= 3


def test_labels_in_inline_fn_are_per_expansion():
    lp = lower("state x: i24\ninline fn f(v) {\n  let t = v\n  bz t, L\n  t = 1\nL:\n"
               "  return t\n}\nx = f(x)\nx = f(x)\n")
    names = [it.name for it in lp.body if isinstance(it, Label)]
    assert len(names) == len(set(names)) == 2
    compile_file("/tmp/ucc_test.uc", P, "state x: i24\ninline fn f(v) {\n let t = v\n"
                 " bz t, L\n t = 1\nL:\n return t\n}\nx = f(x)\nx = f(x)\n")


def test_send_and_trace():
    lp = lower("out o\nstate x: i24\nsend(o, x + 1)\ntrace(2, x)\n")
    assert [(i.mnemonic, i.args) for i in instrs(lp)] == [
        ("addi", [1, 0, 1]), ("send", [0, 1]), ("trace", [2, 0]), ("end", [])]


def test_semantics_of_conditions():
    src = ("in a\nstate r: i24\nstate s: i24\nstate t: i24\n"
           "if a > 3 && a < 10 || a == -1 { r = 1 } else if !(a != 0) { r = 2 } "
           "else { r = 3 }\ns = a >= 5\nt = !a\n")
    lp = lower(src)
    for a in range(-3, 13):
        st = run(lp, P, inputs={"a": a})[0]
        want = 1 if (3 < a < 10 or a == -1) else 2 if a == 0 else 3
        assert st == {"r": want, "s": int(a >= 5), "t": int(a == 0)}, a


# ---------------------------------------------------------------- differential test
W = P.state_bits
LO, HI = P.state_range


def wrap(v):
    return ((v - LO) % (1 << W)) + LO


def sat(v):
    return max(LO, min(HI, v))


VARS = {"a": 0, "b": 0, "c": 0}

BIN = ["+", "-", "*", "&", "|", "^", "==", "!=", "<", "<=", ">", ">=", "&&", "||"]
CALL2 = ["min", "max", "sat_add", "sat_sub", "mod_add", "mod_mul"]


@st.composite
def exprs(draw, depth=0, names=("a", "b", "c", "p")):
    """(source text, model function of the variable values, is_constant)."""
    if depth >= 3 or draw(st.integers(0, 3)) == 0:
        if draw(st.booleans()):
            v = draw(st.sampled_from(list(names)))
            return v, (lambda env, v=v: env[v]), False
        k = draw(st.one_of(st.integers(-40, 40), st.integers(LO, HI)))
        return f"({k})", (lambda env, k=k: k), True
    kind = draw(st.integers(0, 4))
    if kind == 0:
        op = draw(st.sampled_from(["-", "~", "!"]))
        s, f, c = draw(exprs(depth + 1, names))
        if c:
            g = {"-": lambda x: -x, "~": lambda x: ~x, "!": lambda x: int(x == 0)}[op]
        else:
            g = {"-": lambda x: wrap(-x), "~": lambda x: ~x,
                 "!": lambda x: int(x == 0)}[op]
        return f"({op}{s})", (lambda env: g(f(env))), c
    if kind == 1:
        n = draw(st.integers(0, 23))
        op = draw(st.sampled_from(["<<", ">>"]))
        s, f, c = draw(exprs(depth + 1, names))
        if op == "<<":
            g = (lambda x: x << n) if c else (lambda x: wrap(x << n))
        else:
            g = lambda x: x >> n
        return f"({s} {op} {n})", (lambda env: g(f(env))), c
    if kind == 2:
        name = draw(st.sampled_from(CALL2))
        (s1, f1, c1), (s2, f2, c2) = draw(exprs(depth + 1, names)), draw(exprs(depth + 1, names))
        g = {"min": min, "max": max, "sat_add": lambda x, y: sat(x + y),
             "sat_sub": lambda x, y: sat(x - y), "mod_add": lambda x, y: wrap(x + y),
             "mod_mul": lambda x, y: wrap(x * y)}[name]
        return f"{name}({s1}, {s2})", (lambda env: g(f1(env), f2(env))), c1 and c2
    if kind == 3:
        name = draw(st.sampled_from(["mulsh", "mulshr", "shr_round", "abs", "zext",
                                     "sext"]))
        n = draw(st.integers(1, 20))
        (s1, f1, c1), (s2, f2, c2) = draw(exprs(depth + 1, names)), draw(exprs(depth + 1, names))
        if name == "mulsh":
            return (f"mulsh({s1}, {s2}, {n})",
                    lambda env: sat((f1(env) * f2(env)) >> n), c1 and c2)
        if name == "mulshr":
            return (f"mulshr({s1}, {s2}, {n})",
                    lambda env: sat((f1(env) * f2(env) + (1 << (n - 1))) >> n), c1 and c2)
        if name == "shr_round":
            return (f"shr_round({s1}, {n})",
                    lambda env: sat((f1(env) + (1 << (n - 1))) >> n), c1)
        if name == "abs":
            return f"abs({s1})", (lambda env: sat(abs(f1(env)))), c1
        if name == "zext":
            return f"zext({s1}, {n})", (lambda env: f1(env) & ((1 << n) - 1)), c1
        return (f"sext({s1}, {n})",
                lambda env: ((f1(env) & ((1 << n) - 1)) ^ (1 << (n - 1))) - (1 << (n - 1)),
                c1)
    op = draw(st.sampled_from(BIN))
    (s1, f1, c1), (s2, f2, c2) = draw(exprs(depth + 1, names)), draw(exprs(depth + 1, names))
    c = c1 and c2
    ops = {"+": lambda x, y: x + y, "-": lambda x, y: x - y, "*": lambda x, y: x * y,
           "&": lambda x, y: x & y, "|": lambda x, y: x | y, "^": lambda x, y: x ^ y,
           "==": lambda x, y: int(x == y), "!=": lambda x, y: int(x != y),
           "<": lambda x, y: int(x < y), "<=": lambda x, y: int(x <= y),
           ">": lambda x, y: int(x > y), ">=": lambda x, y: int(x >= y),
           "&&": lambda x, y: int(bool(x) and bool(y)),
           "||": lambda x, y: int(bool(x) or bool(y))}
    g = ops[op]
    if not c and op in "+-*":
        return f"({s1} {op} {s2})", (lambda env: wrap(g(f1(env), f2(env)))), c
    return f"({s1} {op} {s2})", (lambda env: g(f1(env), f2(env))), c


class _Skip(Exception):
    pass


@settings(max_examples=150, deadline=None, suppress_health_check=list(HealthCheck))
@given(exprs(), st.lists(st.integers(LO, HI), min_size=4, max_size=4),
       st.booleans())
def test_random_expressions_match_the_model(e, vals, as_condition):
    text, model, _ = e
    env = dict(zip(["a", "b", "c", "p"], vals))
    if as_condition:
        body = f"if {text} {{ r = 1 }} else {{ r = 2 }}\n"
    else:
        body = f"r = {text}\n"
    src = "in p\nstate a: i24\nstate b: i24\nstate c: i24\nstate r: i24\n" + body
    try:
        lp = lower(src)
    except DiagnosticError as ex:
        codes = {d.code for d in ex.diagnostics}
        # constants that do not fit (exact folding), or an expression too big for the
        # register file, are legitimate rejections
        assert codes <= {"E0307", "E0402"}, (src, [d.message for d in ex.diagnostics])
        return
    try:
        want = model(env)
    except (ValueError, OverflowError):
        return
    if as_condition:
        want = 1 if want else 2
    if not LO <= want <= HI:
        return          # a folded constant result the compiler would have rejected
    got = run(lp, P, {k: env[k] for k in "abc"}, {"p": env["p"]})[0]
    assert got["r"] == want, src
    assert [got[k] for k in "abc"] == [env[k] for k in "abc"], "an input was clobbered"


@settings(max_examples=60, deadline=None, suppress_health_check=list(HealthCheck))
@given(exprs(names=("u", "v", "a")), exprs(), exprs(),
       st.lists(st.integers(LO, HI), min_size=4, max_size=4), st.booleans())
def test_random_inline_fn_calls_match_the_model(body, arg1, arg2, vals, assign):
    (tb, fb, _), (t1, f1, c1), (t2, f2, c2) = body, arg1, arg2
    # a constant argument binds the parameter as a constant: the body then folds
    # exactly (a constant expression), which this model does not follow
    assume(not c2 and (assign or not c1))
    env = dict(zip(["a", "b", "c", "p"], vals))
    extra = "    u = u + 1\n" if assign else ""
    src = ("in p\nstate a: i24\nstate b: i24\nstate c: i24\nstate r: i24\n"
           f"inline fn f(u, v) {{\n{extra}    let w = {tb}\n    return w\n}}\n"
           f"r = f({t1}, {t2})\n")
    try:
        lp = lower(src)
    except DiagnosticError as ex:
        assert {d.code for d in ex.diagnostics} <= {"E0307", "E0402"}, src
        return
    try:
        u, v = f1(env), f2(env)
        if assign:
            u = wrap(u + 1)
        want = fb({"u": u, "v": v, "a": env["a"]})
    except (ValueError, OverflowError):
        return
    if not (LO <= u <= HI and LO <= v <= HI and LO <= want <= HI):
        return
    got = run(lp, P, {k: env[k] for k in "abc"}, {"p": env["p"]})[0]
    assert got["r"] == want, src
    assert [got[k] for k in "abc"] == [env[k] for k in "abc"], "an input was clobbered"


def test_arguments_are_values_even_when_the_body_writes_state():
    src = ("state x: i24 = 7\nstate y: i24\ninline fn f(v) {\n    x = 5\n    return v\n}\n"
           "inline fn g(v) {\n    let t = f(1)\n    return v + t - 1\n}\n"
           "y = f(x)\n")
    assert run(lower(src), P)[0] == {"x": 5, "y": 7}
    src2 = src.replace("y = f(x)", "x = 7\ny = g(x)")
    assert run(lower(src2), P)[0] == {"x": 5, "y": 7}
    # a pure body aliases the caller's register: no copy
    lp = lower("state x: i24\nstate y: i24\ninline fn h(v) {\n return v + 1\n}\ny = h(x)\n")
    assert [i.mnemonic for i in instrs(lp)] == ["addi", "end"]


def test_operands_are_evaluated_left_to_right():
    src = ("state x: i24 = 7\nstate y: i24\ninline fn f(v) {\n    x = 5\n    return v\n}\n"
           "y = x * 10 + f(1)\n")
    assert run(lower(src), P)[0] == {"x": 5, "y": 71}
    src = src.replace("y = x * 10 + f(1)", "y = f(1) + x * 10")
    assert run(lower(src), P)[0] == {"x": 5, "y": 51}


def test_nested_if_with_end_and_raw_labels():
    src = """in a
in b
out o
state r: i24
state s: i24
r = 0
if a > 0 {
    if b > 0 {
        r = 1
    } else if b == 0 {
        r = 2
        end
    } else {
        let bb = b
        bltz bb, neg
        r = 99
neg:
        r = r + 3
    }
} else if a == 0 {
    send(o, b)
    end
} else {
    r = 4
}
s = r + 10
"""
    lp = lower(src)
    for a in (-1, 0, 1):
        for b in (-1, 0, 1):
            st, outs, _ = run(lp, P, inputs={"a": a, "b": b})
            if a > 0:
                r = 1 if b > 0 else 2 if b == 0 else 3
                s = 0 if (b == 0) else r + 10
            elif a == 0:
                r, s = 0, 0
                assert outs == {"o": b}
            else:
                r, s = 4, 14
            assert (st["r"], st["s"]) == (r, s), (a, b)


@st.composite
def programs(draw):
    """A straight-line program of lets and assignments (some inside if blocks), and its
    model: lets are freed after their last use, so registers get reused."""
    names = ["a", "b", "c", "p"]
    lines, steps = [], []
    n = 0
    for _ in range(draw(st.integers(1, 14))):
        text, f, _ = draw(exprs(1, tuple(names)))
        kind = draw(st.integers(0, 3))
        if kind <= 1:
            n += 1
            name = f"t{n}"
            lines.append(f"let {name} = {text}")
            names.append(name)
            steps.append(("set", name, f, None))
        elif kind == 2:
            target = draw(st.sampled_from(["a", "r"]))
            lines.append(f"{target} = {text}")
            steps.append(("set", target, f, None))
        else:
            ctext, cf, _ = draw(exprs(2, tuple(names)))
            target = draw(st.sampled_from(["b", "r"]))
            lines.append(f"if {ctext} {{\n    let u = {text}\n    {target} = u + 1\n}}")
            steps.append(("if", target, f, cf))
    return "\n".join(lines) + "\n", steps


@settings(max_examples=80, deadline=None, suppress_health_check=list(HealthCheck))
@given(programs(), st.lists(st.integers(-1000, 1000), min_size=4, max_size=4))
def test_random_programs_reuse_registers_correctly(prog, vals):
    body, steps = prog
    src = "in p\nstate a: i24\nstate b: i24\nstate c: i24\nstate r: i24\n" + body
    try:
        lp = lower(src)
    except DiagnosticError as ex:
        assert {d.code for d in ex.diagnostics} <= {"E0307", "E0402"}, src
        return
    env = dict(zip(["a", "b", "c", "p"], vals))
    env["r"] = 0
    try:
        for kind, target, f, cf in steps:
            if kind == "set":
                env[target] = f(env)
            elif cf(env):
                env[target] = wrap(f(env) + 1)
            if not all(LO <= v <= HI for v in env.values()):
                return                 # a folded constant the compiler rejects or wraps
    except (ValueError, OverflowError):
        return
    got = run(lp, P, {k: vals[i] for i, k in enumerate("abc")}, {"p": vals[3]})[0]
    assert got == {k: env[k] for k in ("a", "b", "c", "r")}, src


def test_lets_give_back_their_register_after_the_last_use():
    src = "state x: i24\n" + "".join(f"let t{i} = x + {i}\nx = t{i} * 2\n" for i in range(30))
    lp = lower(src)
    assert max(i.args[0] for i in instrs(lp) if i.args) <= 2
    st = run(lp, P, {"x": 1})[0]
    x = 1
    for i in range(30):
        x = wrap((x + i) * 2)
    assert st["x"] == x
    # a let used by a later statement stays live until then
    lp = lower("state x: i24\nstate y: i24\nlet a = x + 1\nlet b = x + 2\ny = b\nx = a\n")
    assert run(lp, P, {"x": 10})[0] == {"x": 11, "y": 12}
