"""The lanes engine's temporaries analysis (cgen.written_before_read): registers
every path writes before reading them.  Idle skipping relies on it, so it is checked on
hand-made programs and, by brute force over every path, on random ones."""
from __future__ import annotations

from hypothesis import given, settings

from tests.support import diff as D
from tests.support.vmbuild import obj, program
from ucc.isa.table import ALU, BRANCH, END, JUMP, READ
from vm.codegen.cgen import written_before_read


def ops_of(body):
    return program(obj("t", body, inputs=["a", "b"], outputs=["o", "p"])).ops


def test_straight_line_temporary():
    # r1 = a; r2 = r1 + r1; send r2: r1 and r2 are temporaries, r0 is read first
    ops = ops_of([("rdin", 1, 0), ("add", 2, 1, 1), ("add", 3, 0, 2), ("send", 0, 3),
                  ("end",)])
    assert written_before_read(ops) == {1, 2, 3}


def test_a_path_that_reads_first_makes_it_state():
    # bz r1 skips the write of r2, then r2 is read: r2 is state (read before written)
    ops = ops_of([("rdin", 1, 0), ("bz", 1, 3), ("ldi", 2, 5), ("send", 0, 2), ("end",)])
    assert written_before_read(ops) == {1}


def test_written_on_both_arms_is_a_temporary():
    ops = ops_of([("rdin", 1, 0), ("bz", 1, 4), ("ldi", 2, 5), ("jmp", 5), ("ldi", 2, 7),
                  ("send", 0, 2), ("end",)])
    assert written_before_read(ops) == {1, 2}


def _paths(ops):
    """Every path through forward-only code, as lists of ops."""
    n = len(ops)
    out, todo = [], [(0, [])]
    while todo:
        pc, path = todo.pop()
        if pc >= n:
            out.append(path)
            continue
        op = ops[pc]
        path = path + [op]
        if op.klass == END:
            out.append(path)
        elif op.klass == JUMP:
            todo.append((op.target, path))
        elif op.klass == BRANCH:
            todo.append((op.target, path))
            todo.append((pc + 1, path))
        else:
            todo.append((pc + 1, path))
    return out


@settings(max_examples=200, deadline=None)
@given(prog=D.programs())
def test_random_programs_match_brute_force(prog):
    ops = program(obj("t", prog, inputs=["a", "b"], outputs=["o", "p"])).ops
    read_first, written = set(), set()
    for path in _paths(ops):
        seen = set()
        for op in path:
            for f in ("ra", "rb"):
                if f in op.ins.operands and getattr(op, f) not in seen:
                    read_first.add(getattr(op, f))
            if op.klass in (ALU, READ):
                seen.add(op.rd)
                written.add(op.rd)
    # written on a reachable path and never read before being written on any path
    assert written_before_read(ops) == written - read_first
