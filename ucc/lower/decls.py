"""Declarations (pass 1): neuron, ports, state, params, consts, inline fns, includes."""
from __future__ import annotations

import os
import re

from ..check.codes import err
from ..check.limits import check_port_count
from ..check.names import check_new_name, reserved_why
from ..diag import DiagnosticError, Span, did_you_mean
from ..ir import Port, Register
from ..library import find_include
from ..syntax import ast as A
from .scope import Silent, Sym

TYPE_RE = re.compile(r"([iu])([0-9]+)\Z")


class DeclMixin:
    def declare_items(self, mod: A.Module, included_from: Span | None = None) -> None:
        for item in mod.items:
            if included_from is not None and not isinstance(
                    item, (A.ConstDecl, A.FnDecl, A.Include)):
                what = _describe(item)
                self.report(err("E0603", f"an included file may hold only const, inline fn "
                                         f"and include; '{mod.path}' has {what}",
                                included_from, f"{what} is at {item.span}"))
                continue
            if isinstance(item, A.Stmt):
                self.main_stmts.append(item)
                continue
            try:
                self.declare(item)
            except Silent:
                pass
            except DiagnosticError as e:
                self.report(e)

    def declare(self, d: A.Decl) -> None:
        if isinstance(d, A.NeuronDecl):
            if self.neuron_name is not None:
                raise err("E0203", "the neuron is already named "
                                   f"'{self.neuron_name[0]}'", d.span,
                          f"first named here: {self.neuron_name[1]}")
            self.neuron_name = (d.name, d.span)
        elif isinstance(d, A.PortDecl):
            self.declare_port(d)
        elif isinstance(d, A.RegDecl):
            self.declare_reg(d)
        elif isinstance(d, A.ConstDecl):
            check_new_name(self.scopes, d.name, d.name_span, local=False)
            self.scopes.globals[d.name] = Sym("poison", d.name, d.name_span)
            v = self.const_value(d.value)
            if v is None:
                raise err("E0310", f"the value of const '{d.name}' must be a constant "
                                   f"expression", d.value.span,
                          "use 'let' (in the body) for a value computed at run time")
            self.fit_state(v, d.value.span)
            self.scopes.globals[d.name] = Sym("const", d.name, d.name_span, value=v)
        elif isinstance(d, A.FnDecl):
            check_new_name(self.scopes, d.name, d.name_span, local=False)
            seen = set()
            for pname, pspan in d.params:
                why = reserved_why(pname)
                if why is not None:
                    raise err("E0210", f"'{pname}' is reserved ({why}) and cannot be "
                                       f"declared", pspan)
                if pname in seen:
                    raise err("E0203", f"parameter '{pname}' is declared twice", pspan)
                seen.add(pname)
            self.scopes.globals[d.name] = Sym("fn", d.name, d.name_span, decl=d)
        elif isinstance(d, A.Include):
            self.include(d)

    def fit_state(self, v: int, span: Span) -> None:
        lo, hi = self.profile.state_range
        if not lo <= v <= hi:
            raise err("E0307", f"constant {v} does not fit the {self.profile.state_bits}-bit "
                               f"state width ({lo}..{hi})", span)

    def value_range(self, vt, default: tuple[int, int], bounds: tuple[int, int],
                    what: str) -> tuple[int, int]:
        if vt is None:
            return default
        bits = self.profile.state_bits
        if isinstance(vt, A.TypeName):
            m = TYPE_RE.match(vt.name)
            ok = m is not None and (1 <= int(m.group(2)) <= bits if m.group(1) == "i"
                                    else 1 <= int(m.group(2)) < bits)
            if not ok:
                raise err("E0309", f"invalid type '{vt.name}'", vt.span,
                          f"the {self.profile.name} registers are {bits} bits: use i1..i{bits}"
                          f" or u1..u{bits - 1}, or a range lo..hi")
            n = int(m.group(2))
            return (-(1 << (n - 1)), (1 << (n - 1)) - 1) if m.group(1) == "i" \
                else (0, (1 << n) - 1)
        lo = self.const_value(vt.lo)
        hi = self.const_value(vt.hi)
        for v, e in ((lo, vt.lo), (hi, vt.hi)):
            if v is None:
                raise err("E0310", "a range bound must be a constant expression", e.span)
            if not bounds[0] <= v <= bounds[1]:
                raise err("E0308", f"range bound {v} is outside the {what} range "
                                   f"{bounds[0]}..{bounds[1]}", e.span)
        if lo > hi:
            raise err("E0309", f"invalid range {lo}..{hi}: the low bound is above the high "
                               f"bound", vt.span)
        return lo, hi

    def reported_range(self, vt, full: tuple[int, int], what: str
                       ) -> tuple[int, int] | None:
        """``value_range(vt, full, full, what)``; None when the type is bad (reported)."""
        try:
            return self.value_range(vt, full, full, what)
        except Silent:
            return None
        except DiagnosticError as e:
            self.report(e)
            return None

    def declare_port(self, d: A.PortDecl) -> None:
        check_new_name(self.scopes, d.name, d.name_span, local=False)
        ports = self.inputs if d.direction == "in" else self.outputs
        pr = self.profile.payload_range
        self.scopes.globals[d.name] = Sym("poison", d.name, d.name_span)
        lo, hi = self.reported_range(d.vtype, pr, "payload") or pr
        idx = len(ports)
        ports.append(Port(d.name, idx, d.direction, lo, hi, d.span))
        self.scopes.globals[d.name] = Sym(d.direction, d.name, d.name_span, index=idx)
        dg = check_port_count(d.direction, len(ports), d.span, self.profile)
        if dg is not None:
            raise DiagnosticError(dg)

    def declare_reg(self, d: A.RegDecl) -> None:
        check_new_name(self.scopes, d.name, d.name_span, local=False)
        self.scopes.globals[d.name] = Sym("poison", d.name, d.name_span)
        sr = self.profile.state_range
        declared = self.reported_range(d.vtype, sr, "register")
        lo, hi = declared or sr
        # a bad type or initial value is reported and the register is declared anyway,
        # so the code that uses it is still checked
        init: int | None = 0
        if d.init is not None:
            try:
                init = self.const_value(d.init)
                if init is None:
                    raise err("E0310", f"the initial value of {d.kind} '{d.name}' must be "
                                       f"a constant expression", d.init.span)
            except Silent:
                init = None
            except DiagnosticError as e:
                self.report(e)
                init = None
        if init is not None and declared is not None and not lo <= init <= hi:
            what = "initial value" if d.kind == "state" else "default value"
            sp = d.init.span if d.init is not None else d.span
            self.report(err("E0308", f"{what} {init} of {d.kind} '{d.name}' is outside its "
                                     f"declared range {lo}..{hi}", sp,
                            "" if d.init is not None else
                            f"without '= value' the {what} is 0"))
        init = min(max(init or 0, lo), hi)
        idx = len(self.registers)
        if idx >= self.profile.registers:
            raise err("E0402", f"out of registers: {d.kind} '{d.name}' would be register "
                               f"{idx}; the {self.profile.name} profile has "
                               f"{self.profile.registers}", d.span,
                      "state and parameters take one register each")
        self.registers.append(Register(d.name, idx, d.kind, lo, hi, init, d.span))
        self.scopes.globals[d.name] = Sym(d.kind, d.name, d.name_span, reg=idx)

    # ---------------------------------------------------------------- include
    def include(self, d: A.Include) -> None:
        if not d.path or any(ord(c) < 32 for c in d.path):
            raise err("E0601", f"cannot include {d.path!r}: not a valid file name",
                      d.path_span)
        path, tried = find_include(d.path, d.span.file, d.library, self.search)
        self.include_misses.extend(p for p in tried if p != path)
        if path is None:
            shown = f"<{d.path}>" if d.library else f"'{d.path}'"
            raise err("E0601", f"cannot include {shown}: no such file", d.path_span,
                      "looked for " + ", ".join(tried),
                      _nearest(d.path, d.span.file, d.library, self.search),
                      "" if d.library else "a quoted include is looked for beside the "
                      "including file, then on the search path (-I, UCC_PATH, the library)")
        try:
            key = os.path.realpath(path)
        except (OSError, ValueError):
            raise err("E0601", f"cannot include '{d.path}': not a valid file name",
                      d.path_span) from None
        if key in self.include_stack:
            chain = " -> ".join(os.path.basename(p) for p in
                                self.include_stack[self.include_stack.index(key):] + [key])
            raise err("E0602", f"include cycle: {chain}", d.path_span,
                      "an included file may not include itself, directly or indirectly")
        if key in self.included:
            return                                # each file is included once
        if len(self.include_stack) > 32:
            raise err("E0103", "includes nested too deeply (limit 32)", d.span)
        text = self.read_source(path, d.path_span)
        from ..syntax.parser import parse
        mod = parse(text, path)
        self.modules.append(mod)
        self.included.add(key)
        self.include_stack.append(key)
        try:
            self.declare_items(mod, included_from=d.span)
        finally:
            self.include_stack.pop()


def _nearest(name: str, including_file: str, library: bool, search: list[str]) -> str:
    """A did-you-mean note: the .uc files beside ``name``'s spelling in every folder an
    include of it searches."""
    sub = os.path.dirname(name)
    folders = ([] if library else [os.path.dirname(including_file)]) + list(search)
    found = []
    for folder in folders:
        try:
            found += [os.path.join(sub, f) for f in os.listdir(os.path.join(folder, sub))
                      if f.endswith(".uc")]
        except (OSError, ValueError):
            continue
    return did_you_mean(name, sorted(found))


def _describe(item) -> str:
    if isinstance(item, A.RegDecl):
        return f"a '{item.kind}' declaration"
    if isinstance(item, A.PortDecl):
        return f"an '{item.direction}' port declaration"
    if isinstance(item, A.NeuronDecl):
        return "a 'neuron' declaration"
    if isinstance(item, A.LabelDef):
        return "a label"
    return "code"
