"""Lowering of statements: let, assignment, if, calls, raw instructions, labels, end,
and the expansion of inline functions."""
from __future__ import annotations

import dataclasses

from ..check import operands
from ..check.codes import err
from ..check.limits import check_trace
from ..check.names import check_assignable, check_new_name
from ..check.unsupported import TRANSCENDENTAL
from ..diag import DiagnosticError, did_you_mean
from ..ir import MInstr
from ..isa.table import MNEMONICS
from ..syntax import ast as A
from ..syntax.parser import KEYWORDS
from .consts import ALL_BUILTINS, BUILTINS
from .scope import Frame, Silent, Sym


class StmtMixin:
    # ---------------------------------------------------------------- driver
    def lower_stmts(self, stmts: list[A.Stmt], keep: A.Expr | None = None) -> None:
        """Lower the statements of the current block.  A `let` of this block gives its
        register back after the last statement that names it (branches only go forward,
        so the value is dead from there on); names in ``keep`` stay live to the end."""
        last: dict[str, int] = {}
        for i, st in enumerate(stmts):
            for n in names_in(st):
                last[n] = i
        if keep is not None:
            for n in names_in(keep):
                last[n] = len(stmts)
        block = self.scopes.frame.blocks[-1]
        for i, st in enumerate(stmts):
            self.guarded(st)
            for name, sym in block.items():
                if sym.kind == "let" and sym.reg is not None and last.get(name, -1) <= i:
                    self.ra.release(sym.reg)
                    sym.kind = "dead-let"

    def guarded(self, s: A.Stmt) -> None:
        before = set(self.ra.owner)
        mark = len(self.body)
        self.stmt_stack.append(s.span)
        try:
            self.lower_stmt(s)
        except Silent:
            del self.body[mark:]        # drop partial code: no cascades (E0305, E0701)
        except DiagnosticError as e:
            del self.body[mark:]
            self.report(e)
        except RecursionError:
            del self.body[mark:]
            self.report(err("E0103", "statement nested too deeply", s.span))
        finally:
            self.stmt_stack.pop()
            for r in list(self.ra.owner):
                if r not in before and r not in self.ra.lets:
                    self.ra.release(r)

    def lower_block(self, b: A.Block) -> None:
        self.scopes.push_block()
        try:
            self.lower_stmts(b.stmts)
        finally:
            for sym in self.scopes.pop_block().values():
                if sym.kind == "let" and sym.reg is not None:
                    self.ra.release(sym.reg)

    def terminated(self) -> bool:
        for item in reversed(self.body):
            if isinstance(item, MInstr):
                return item.mnemonic in ("end", "jmp")
            return False
        return False

    def lower_stmt(self, s: A.Stmt) -> None:
        if isinstance(s, A.Let):
            self.lower_let(s)
        elif isinstance(s, A.Assign):
            self.lower_assign(s)
        elif isinstance(s, A.If):
            self.lower_if(s)
        elif isinstance(s, A.CallStmt):
            self.lower_call_stmt(s.call)
        elif isinstance(s, A.Raw):
            self.lower_raw(s)
        elif isinstance(s, A.LabelDef):
            self.place(self.scopes.frame.labels.get(s.name, s.name), s.span, user=True)
        elif isinstance(s, A.End):
            self.emit("end", [], s.span)
        elif isinstance(s, A.Return):
            raise err("E0211", "'return' must be the last statement of an inline fn", s.span)
        else:
            raise err("E0603", "a declaration is not allowed here", s.span)

    # ---------------------------------------------------------------- statements
    def lower_let(self, s: A.Let) -> None:
        check_new_name(self.scopes, s.name, s.name_span, local=True)
        try:
            r, owned = self.value(s.value)
            if not owned:
                t = self.ra.alloc(s.span, f"'let {s.name}'", let=s.name)
                self.emit("mov", [t, r], s.span)
                r = t
            else:
                self.ra.lets[r] = s.name
                self.ra.owner[r] = f"'let {s.name}'"
        except BaseException:
            self.scopes.frame.blocks[-1][s.name] = Sym("poison", s.name, s.name_span)
            raise
        self.scopes.frame.blocks[-1][s.name] = Sym("let", s.name, s.name_span, reg=r)

    def lower_assign(self, s: A.Assign) -> None:
        sym = self.scopes.lookup(s.name)
        if sym is None:
            raise err("E0202", f"unknown name '{s.name}'", s.name_span,
                      did_you_mean(s.name, self.scopes.visible_names()),
                      f"declare it with 'let {s.name} = ...' or 'state {s.name}: "
                      f"i{self.profile.state_bits}'")
        if sym.kind == "poison":
            raise Silent()
        check_assignable(sym, s.name, s.name_span)
        if sym.kind == "reg" and sym.reg >= self.profile.registers:
            raise err("E0302", f"register {s.name} does not exist: the {self.profile.name} "
                               f"profile has r0..r{self.profile.registers - 1}", s.name_span)
        self.value(s.value, dest=sym.reg)

    def lower_if(self, s: A.If) -> None:
        end = self.new_label()
        arms = list(s.arms)
        orelse = s.orelse
        for i, (cond, block) in enumerate(arms):
            try:
                c = self.const_value(cond)
            except (DiagnosticError, Silent) as e:
                if isinstance(e, DiagnosticError):
                    self.report(e)
                c = None
            if c is not None:
                if not c:
                    continue                  # dead arm: not lowered
                self.lower_block(block)       # always taken: later arms are dead
                orelse = None
                break
            nxt = self.new_label()
            mark = len(self.body)
            try:
                self.branch(cond, nxt, False)
            except (Silent, DiagnosticError) as e:
                if isinstance(e, DiagnosticError):
                    self.report(e)
                # keep the shape of the control flow (no cascade of E0701); the
                # program is not emitted anyway
                del self.body[mark:]
                self.emit("bz", [0, nxt], cond.span)
            self.lower_block(block)
            last = i == len(arms) - 1 and orelse is None
            if not last and not self.terminated():
                self.emit("jmp", [end], block.span)
            self.place(nxt, block.span)
        if orelse is not None:
            self.lower_block(orelse)
        self.place(end, s.span)

    def lower_call_stmt(self, c: A.Call) -> None:
        if c.name == "send":
            if len(c.args) != 2:
                raise err("E0207", f"'send' takes 2 arguments (port, value), got "
                                   f"{len(c.args)}", c.span)
            port = c.args[0]
            sym = self.scopes.lookup(port.id) if isinstance(port, A.Name) else None
            if sym is None or sym.kind != "out":
                if isinstance(port, A.Name) and sym is None:
                    outs = [n for n, x in self.scopes.globals.items() if x.kind == "out"]
                    raise err("E0202", f"unknown output port '{port.id}'", port.span,
                              did_you_mean(port.id, outs))
                raise err("E0301", "send: the first argument must be an output port",
                          port.span, "declare one with 'out NAME'")
            r, o = self.value(c.args[1])
            self.release(r, o)
            self.emit("send", [sym.index, r], c.span)
            return
        if c.name == "trace":
            if len(c.args) != 2:
                raise err("E0207", f"'trace' takes 2 arguments (index, value), got "
                                   f"{len(c.args)}", c.span)
            k = self.const_value(c.args[0])
            if k is None:
                raise err("E0310", "the trace index must be a constant expression",
                          c.args[0].span)
            check_trace(k, c.args[0].span, self.profile)
            r, o = self.value(c.args[1])
            self.release(r, o)
            self.emit("trace", [k, r], c.span)
            return
        sym = self.scopes.lookup(c.name)
        if sym is not None and sym.kind == "fn":
            r = self.inline_call(c, want=False)
            if r is not None:
                self.release(*r)
            return
        if sym is not None and sym.kind != "poison":
            raise err("E0208", f"{sym.a_what()[0].upper()}{sym.a_what()[1:]} '{c.name}' "
                               f"is not a function", c.name_span)
        if c.name in BUILTINS or c.name == "fx":
            raise err("E0212", f"the value of '{c.name}(...)' is not used", c.span,
                      "assign it: x = " + c.name + "(...)")
        if c.name.lower() in TRANSCENDENTAL:
            raise Silent()
        fns = [n for n, x in self.scopes.globals.items() if x.kind == "fn"]
        raise err("E0205", f"unknown function '{c.name}'", c.name_span,
                  did_you_mean(c.name, sorted(ALL_BUILTINS) + fns))

    def lower_raw(self, s: A.Raw) -> None:
        ins = self.isa.get(s.mnemonic)
        if ins is None:
            notes = [did_you_mean(s.mnemonic, MNEMONICS + KEYWORDS)]
            sym = self.scopes.lookup(s.mnemonic)
            if sym is not None and sym.kind != "fn":
                notes.append(f"'{s.mnemonic}' is {sym.a_what()}; assign with "
                             f"'{s.mnemonic} = ...'")
            elif sym is not None:
                notes.append(f"call it: {s.mnemonic}(...)")
            raise err("E0201", f"unknown instruction '{s.mnemonic}'", s.mnem_span, *notes)
        if len(s.operands) != len(ins.operands):
            raise err("E0303", f"{ins.mnemonic} takes {len(ins.operands)} operand(s), got "
                               f"{len(s.operands)}", s.span,
                      f"it is written '{ins.syntax()}'")
        args = [operands.resolve(self, ins, n + 1, e) for n, e in enumerate(s.operands)]
        self.emit(ins.mnemonic, args, s.span)

    # ---------------------------------------------------------------- inline functions
    def inline_call(self, c: A.Call, want: bool, dest: int | None = None):
        fn: A.FnDecl = self.scopes.lookup(c.name).decl
        if len(c.args) != len(fn.params):
            raise err("E0207", f"'{fn.name}' takes {len(fn.params)} argument(s), got "
                               f"{len(c.args)}", c.span, f"declared at {fn.name_span}")
        active = [f.fn for f in self.scopes.frames if f.fn]
        if fn.name in active:
            chain = " -> ".join(active + [fn.name])
            raise err("E0206", f"inline function '{fn.name}' calls itself ({chain})",
                      c.span, "inline functions are expanded at each call, so they cannot "
                              "recurse; unroll the recursion by hand")
        if len(self.scopes.frames) > 32:
            raise err("E0103", "inline functions nested too deeply (limit 32)", c.span)
        stmts = list(fn.body.stmts)
        ret = stmts.pop() if stmts and isinstance(stmts[-1], A.Return) else None
        if want and ret is None:
            raise err("E0209", f"inline function '{fn.name}' returns no value", c.span,
                      f"end its body with 'return expr' ({fn.name_span})")
        assigned = self.assigned_in(fn)
        bindings: dict[str, Sym] = {}
        for (pname, pspan), arg in zip(fn.params, c.args):
            if pname not in assigned:
                cv = self.const_value(arg)
                if cv is not None:
                    bindings[pname] = Sym("const", pname, pspan, value=cv)
                    continue
                if isinstance(arg, A.Name):
                    sym = self.name_sym(arg)
                    safe = ("param", "in") if self.writes_outside(fn) else \
                        ("state", "param", "let", "reg", "in")
                    if sym.kind in safe:
                        # read-only alias of the caller's register or port
                        kind = "param" if sym.kind == "let" else sym.kind
                        bindings[pname] = dataclasses.replace(sym, name=pname, kind=kind)
                        continue
            r, owned = self.value(arg)
            if not owned:
                t = self.ra.alloc(arg.span, f"argument '{pname}' of {fn.name}")
                self.emit("mov", [t, r], arg.span)
                r = t
            self.ra.lets[r] = f"{fn.name}.{pname}"
            bindings[pname] = Sym("let", pname, pspan, reg=r)
        self.expansions += 1
        self.expanded.add(fn.name)
        frame = Frame(fn.name, [bindings], call_span=c.span)
        for lbl in self.labels_in(fn.body):
            frame.labels[lbl] = f"{lbl}.{fn.name}{self.expansions}"
        self.scopes.frames.append(frame)
        self.scopes.push_block()
        result = None
        keep = None
        try:
            self.lower_stmts(stmts, keep=ret.value if ret is not None else None)
            if ret is not None:
                r, owned = self.value(ret.value, dest)
                if dest is None and not owned and any(
                        x.kind == "let" and x.reg == r for b in frame.blocks
                        for x in b.values()):
                    owned, keep = True, r      # hand the local's register to the caller
                result = (r, owned)
        finally:
            for b in frame.blocks:
                for x in b.values():
                    if x.kind == "let" and x.reg is not None and x.reg != keep:
                        self.ra.release(x.reg)
            if keep is not None:
                self.ra.lets.pop(keep, None)
            self.scopes.frames.pop()
        return result

    def writes_outside(self, fn: A.FnDecl, _seen: frozenset = frozenset()) -> bool:
        """Whether the body may write a register that is not its own (a state, a raw rN,
        or anything through another inline fn): then a parameter must not alias the
        caller's register, or it would see the write (arguments are values)."""
        if fn.name in self.side_effects:
            return self.side_effects[fn.name]
        self.side_effects[fn.name] = True          # conservative while computing (cycles)
        local = {p for p, _ in fn.params}
        found = False

        def expr_calls(e) -> bool:
            if isinstance(e, A.Call):
                sym = self.scopes.globals.get(e.name)
                if sym is not None and sym.kind == "fn" and sym.decl is not fn and \
                        fn.name not in _seen and \
                        self.writes_outside(sym.decl, _seen | {fn.name}):
                    return True
                return any(expr_calls(a) for a in e.args)
            if isinstance(e, A.Unary):
                return expr_calls(e.operand)
            if isinstance(e, A.Binary):
                return expr_calls(e.left) or expr_calls(e.right)
            return False

        def walk(stmts):
            nonlocal found
            for s in stmts:
                if isinstance(s, A.Let):
                    found = found or expr_calls(s.value)
                    local.add(s.name)
                elif isinstance(s, A.Assign):
                    found = found or s.name not in local or expr_calls(s.value)
                elif isinstance(s, A.Raw):
                    ins = self.isa.get(s.mnemonic)
                    if ins is not None and ins.operands[:1] == ("rd",) and s.operands and \
                            not (isinstance(s.operands[0], A.Name) and
                                 s.operands[0].id in local):
                        found = True
                elif isinstance(s, A.CallStmt):
                    found = found or expr_calls(s.call)
                elif isinstance(s, A.Return):
                    found = found or expr_calls(s.value)
                elif isinstance(s, A.If):
                    for c, b in s.arms:
                        found = found or expr_calls(c)
                        walk(b.stmts)
                    if s.orelse is not None:
                        walk(s.orelse.stmts)
        walk(fn.body.stmts)
        self.side_effects[fn.name] = found
        return found

    def assigned_in(self, fn: A.FnDecl) -> set[str]:
        out: set[str] = set()

        def walk(stmts):
            for s in stmts:
                if isinstance(s, A.Assign):
                    out.add(s.name)
                elif isinstance(s, A.Raw) and s.operands and isinstance(s.operands[0], A.Name):
                    ins = self.isa.get(s.mnemonic)
                    if ins is not None and ins.operands[:1] == ("rd",):
                        out.add(s.operands[0].id)
                elif isinstance(s, A.If):
                    for _, b in s.arms:
                        walk(b.stmts)
                    if s.orelse is not None:
                        walk(s.orelse.stmts)
        walk(fn.body.stmts)
        return out

    @staticmethod
    def labels_in(block: A.Block) -> list[str]:
        out: list[str] = []

        def walk(stmts):
            for s in stmts:
                if isinstance(s, A.LabelDef):
                    out.append(s.name)
                elif isinstance(s, A.If):
                    for _, b in s.arms:
                        walk(b.stmts)
                    if s.orelse is not None:
                        walk(s.orelse.stmts)
        walk(block.stmts)
        return out


def names_in(node) -> set[str]:
    """Every name a statement or expression refers to (values, assignment targets, raw
    operands), nested blocks included."""
    out: set[str] = set()
    stack = [node]
    while stack:
        n = stack.pop()
        if isinstance(n, A.Name):
            out.add(n.id)
        elif isinstance(n, (A.Assign, A.Let)):
            out.add(n.name)
            stack.append(n.value)
        elif isinstance(n, A.Unary):
            stack.append(n.operand)
        elif isinstance(n, A.Binary):
            stack += [n.left, n.right]
        elif isinstance(n, A.Call):
            stack += n.args
        elif isinstance(n, A.CallStmt):
            stack.append(n.call)
        elif isinstance(n, A.Raw):
            stack += n.operands
        elif isinstance(n, A.Return):
            stack.append(n.value)
        elif isinstance(n, A.Block):
            stack += n.stmts
        elif isinstance(n, A.If):
            for c, b in n.arms:
                stack += [c, b]
            if n.orelse is not None:
                stack.append(n.orelse)
    return out
