"""Learning in the ``lanes`` engine's C++ (see vm.codegen.lanes and
vm.codegen.lanes_step): one stage per plastic connection that evaluates, exactly as the
reference, only the synapses that can change this step (rows whose traces changed,
columns whose x0 changed, synapses the last evaluation changed), with the row path for
rules that only clip or do not depend on their own target (docs/engines.md).  The
arithmetic of a synapse's rules is vm.semantics' (learn_synapse, rule_update), run by
the statement-writing C kernel (vm.codegen.cblock) on int32 or int64 lanes."""
from __future__ import annotations

from ucc.isa.kernels import CVal

from .. import semantics as sem
from .cblock import CBlock
from .cgen import epoch_vars, lit, rule_inputs, rule_vars, trace_reads
from .plan import ConnPlan
from .width import rule_fits32


def learn_stage(cp: ConnPlan, prof) -> list[str]:
    cn, c = cp.cn, cp.c
    lr = cn.learning
    pre, post = cp.pre, cp.post
    pq = int(cn.pre_port)
    Q, Pn = cp.Q, cp.Pn
    stoch = lr.rounding == "stochastic"
    names, us, ys = rule_inputs(lr, prof)
    o = [f"    {{ /* learning, conn {c} */",
         f"      const lane_t *XV = L + (par ? {pre.sent[0][pq]} : {pre.sent[1][pq]}); (void)XV;",
         f"      lane_t *MX = L + {cp.mx}, *MY = L + {cp.my}; (void)MX; (void)MY;",
         *([f"      const int32_t *XL = (const int32_t *)(L + (par ? {pre.sl[0][pq]} : "
            f"{pre.sl[1][pq]})); int32_t *ML = (int32_t *)(L + {cp.ml});"] if pre.lists else []),
         # x0 is all zero when the pre-synaptic population sent nothing last step; the
         # memo of an all-zero x0 is the flag mz alone (no copy, no compare)
         f"      const int xz = !sd[{pre.k}][par ^ 1]; (void)xz;"]
    for y in ys:
        o.append(f"      const lane_t *YV{y} = L + {post.tr[y - 1]};")
    upat = "0LL"
    for u in us:
        o.append(f"      const int u{u}s = (step & {lit((1 << u) - 1)}) == 0;")
        upat += f" | ((i64)u{u}s << {us.index(u)})"
    o.append(f"      const i64 upat = {upat};")
    # Exact skipping: a list holds the synapses the last evaluation changed (dirty).
    # Every other synapse would change nothing again while its x0 column, its trace row
    # and the uK pattern are as at that evaluation (MX, MY, mu), so a step evaluates,
    # once each, the rows whose traces changed, then the synapses of the columns whose
    # x0 changed in the other rows, then the dirty synapses in neither.
    full = "1" if stoch else f"!g_skip || !(b->mv[{c}] && b->mu[{c}] == upat)"
    o.append(f"      const int full = {full};")
    o.append(f"      uint8_t cx[{Pn}], ry[{Q}]; int anyx = 0, anyy = 0, ncx = 0; "
             f"int32_t lcx[{Pn}]; (void)lcx; (void)ncx;")
    o.append("      if (!full) {")
    if "x0" in names and pre.lists:
        # the columns whose x0 may differ from the memo: the spike list and the memo's
        # (lcx lists the changed columns once each, for the column pass of the sweep)
        each = ("for (int k = 0; k < XL[0]; k++) { const int i = XL[1 + k]; ", "}")
        mark = "if (!cx[i] && ({})) {{ cx[i] = 1; lcx[ncx++] = i; }}"
        o.append(f"        memset(cx, 0, {Pn}); if (b->mz[{c}] && xz) ; else if (b->mz[{c}]) "
                 f"{each[0]}{mark.format('ANY(LD(XV + i * LB) != 0)')} {each[1]} else {{ "
                 f"{each[0]}{mark.format('ANY(LD(MX + i * LB) != LD(XV + i * LB))')} {each[1]} "
                 f"for (int k = 0; k < ML[0]; k++) {{ const int i = ML[1 + k]; "
                 f"{mark.format('ANY(LD(MX + i * LB) != LD(XV + i * LB))')} }} }} anyx = ncx > 0;")
    elif "x0" in names:
        o.append(f"        if (b->mz[{c}] && xz) memset(cx, 0, {Pn}); else if (b->mz[{c}]) "
                 f"for (int i = 0; i < {Pn}; i++) anyx |= cx[i] = ANY(LD(XV + i * LB) != 0); else "
                 f"for (int i = 0; i < {Pn}; i++) anyx |= cx[i] = ANY(LD(MX + i * LB) != LD(XV + i * LB));")
    else:
        o.append(f"        memset(cx, 0, {Pn});")
    o.append(f"        for (int j = 0; j < {Q}; j++) anyy |= ry[j] = 0"
             + "".join(f" || ANY(LD(MY + ({(y - 1) * Q} + j) * LB) != LD(YV{y} + j * LB))"
                       for y in ys) + ";")
    o.append("      }")
    o.append(f"      if (full || b->nd[{c}] || anyx || anyy) {{")
    o.append(f"        int32_t *D = (int32_t *)(L + {cp.D});     /* two dirty lists */")
    o.append(f"        int nd = 0, chs = 0; V CL{c} = ZV;     /* clip events, this step */")
    ranges = {"t": prof.tag_range, "w": prof.weight_range}
    o.extend(_synapse_macro(f"SYN{c}", cp, prof, ranges, stoch, ys, zero_x=False))
    # x0 all zero in a column (most columns: the input layer is one-hot): x0 = 0 folds
    # away, and a rule whose every term has x0 sums to 0, which rounds to 0 (nearest, and
    # stochastic bits are below 2^D): only its clip check remains
    zx = "x0" in names
    rows = zx and syz_rows_apply(lr, stoch, cp.pre.lw.bits == 64 or rule_fits32(lr, prof))
    if rows:
        o.extend(_syz_rows(f"SYZ{c}", cp, prof, ranges, ys))
    elif zx:
        o.extend(_synapse_macro(f"SYZ{c}", cp, prof, ranges, stoch, ys, zero_x=True))
    if zx:
        if pre.lists:
            o.append(f"        uint8_t xa[{Pn}]; memset(xa, 0, {Pn}); if (!xz) "
                     f"for (int k = 0; k < XL[0]; k++) {{ const int i = XL[1 + k]; "
                     f"xa[i] = ANY(LD(XV + i * LB) != 0); }}")
        else:
            o.append(f"        uint8_t xa[{Pn}]; if (xz) memset(xa, 0, {Pn}); else "
                     f"for (int i = 0; i < {Pn}; i++) xa[i] = ANY(LD(XV + i * LB) != 0);")
    call = (f"if (xa[i]) SYN{c}(s2, j, i); else SYZ{c}(s2, j, i);" if zx
            else f"SYN{c}(s2, j, i);")
    ev = f"{{ {call} if (chs) nx[nd++] = s2; }}"
    n = len(cp.syn)
    sweep = (f"for (int s2 = c{c}_rp[j]; s2 < c{c}_rp[j + 1]; s2++) {{ "
             f"const int i = c{c}_si[s2]; {ev} }}")
    if rows and cp.pre.lw.bits == 32:
        sweep = _row_fill(cp, sweep)
    o += [f"        const int32_t *pv = D + (b->dp[{c}] ? {n} : 0); "
          f"int32_t *nx = D + (b->dp[{c}] ? 0 : {n}); b->dp[{c}] ^= 1;",
          f"        for (int j = 0; j < {Q}; j++) if (full || ry[j]) {sweep}",
          "        if (!full) {",
          ("          for (int k = 0; k < ncx; k++) { const int i = lcx[k]; "
           if pre.lists and "x0" in names else
           f"          if (anyx) for (int i = 0; i < {Pn}; i++) if (cx[i]) {{ ")
          + f"for (int j = 0; j < {Q}; j++) {{ const int s2 = c{c}_sx[j * {Pn} + i]; "
          f"if (s2 >= 0 && !ry[j]) {ev} }} }}",
          f"          for (int k = 0; k < b->nd[{c}]; k++) {{ const int s2 = pv[k], "
          f"j = c{c}_sj[s2], i = c{c}_si[s2]; if (!ry[j] && !cx[i]) {ev} }}",
          "        }"]
    o.append(f"#undef SYN{c}" + (f"\n#undef SYZ{c}" if zx else ""))
    o.append(f"        STW(L + {cp.clips}, LDW(L + {cp.clips}) + WID(CL{c})); b->nd[{c}] = nd;")
    if stoch:
        o.append(f"        b->mv[{c}] = 0;")
    else:
        o.append(f"        b->mv[{c}] = 1; b->mu[{c}] = upat;")
        if "x0" in names:
            if pre.lists:            # MX = XV: clear the memo's columns, copy the list's
                o.append(f"        if (xz) b->mz[{c}] = 1; else {{ b->mz[{c}] = 0; "
                         f"for (int k = 0; k < ML[0]; k++) ST(MX + ML[1 + k] * LB, ZV); "
                         f"for (int k = 0; k < XL[0]; k++) ST(MX + XL[1 + k] * LB, "
                         f"LD(XV + XL[1 + k] * LB)); memcpy(ML, XL, 4 * (XL[0] + 1)); }}")
            else:
                o.append(f"        if (xz) b->mz[{c}] = 1; else {{ b->mz[{c}] = 0; "
                         f"memcpy(MX, XV, {pre.lw.es * pre.lw.LB * Pn}); }}")
        for y in ys:
            o.append(f"        memcpy(MY + {(y - 1) * Q} * LB, YV{y}, {pre.lw.es * pre.lw.LB * Q});")
    o.append("      }")
    o.append("    }")
    return o


def _u_lanes(lr, prof, T: str, Z: str, narrow: bool) -> list[str]:
    """uK as lanes: the step's scalar broadcast (u0 is the constant 1: rule_vars)."""
    return [f"  const {T} u{u} = {Z} + ({'lane_t' if narrow else 'i64'})u{u}s; \\"
            for u in rule_inputs(lr, prof)[1] if u != 0]


def _rule_kind(rule, zero_x: bool) -> str:
    """How a rule behaves on a synapse (x0 = 0 there when ``zero_x``): 'clip' (every
    term has x0, so only its clip check is left), 'free' (its own target cancels:
    target + (rest - u0*target) = rest, where u0 = 1 always, and rest reads neither t
    nor w nor x0: the value is the same for the whole row), or 'other'."""
    terms = [t for t in rule.terms if not (zero_x and "x0" in t.vars)]
    if not terms:
        return "clip"
    tv = rule.target
    own = [t for t in terms if tv in t.vars]
    rest = [t for t in terms if tv not in t.vars]
    if (len(own) == 1 and tuple(sorted(own[0].vars)) in ((tv,), tuple(sorted((tv, "u0"))))
            and own[0].coef == -1
            and not any(v in ("t", "w", "x0") for t in rest for v in t.vars)):
        return "free"
    return "other"


def syz_rows_apply(lr, stoch: bool, narrow: bool) -> bool:
    """Whether synapses with x0 = 0 take the row path (_syz_rows): nearest rounding,
    and every rule there 'clip' or 'free'.  Applying such rules twice gives the same
    values and the same clips, so no second application is needed either."""
    return (not stoch and narrow
            and all(_rule_kind(r, True) in ("clip", "free") for r in lr.rules))


def _row_fill(cp, sweep: str) -> str:
    """A row's sweep on the row path (int32 lanes), when no lane of the row clips (fa
    0): there an x0 = 0 synapse's evaluation is a store of the row's values and marks
    nothing.  So the x0 != 0 synapses' targets are saved, every synapse of the row gets
    the row's values (one store each, no per-synapse test), and the saved synapses get
    their targets back and are evaluated as usual.  (Their order in the dirty list
    differs from the sweep's; the list is a set: each synapse's evaluation reads only
    its own values, its column's x0 and its row's traces.)  A row that clips takes the
    sweep synapse by synapse, and so does every row where the saved targets (on the
    stack, 64 bytes per pre-synaptic neuron and free rule) would pass 64 KiB."""
    c, Pn, lr = cp.c, cp.Pn, cp.cn.learning
    free = [r.target for r in lr.rules if _rule_kind(r, True) == "free"]
    if Pn * 64 * max(len(free), 1) > 1 << 16:
        return sweep
    off = {"t": cp.Tg, "w": cp.W}
    cand = ("for (int k = 0; k < XL[0]; k++) { const int i = XL[1 + k]; " if cp.pre.lists
            else f"for (int i = 0; i < {Pn}; i++) {{ ")
    save = "".join(f"sv[ns][{k}] = LD(L + {off[t]} + s2 * LB); " for k, t in enumerate(free))
    fill = "".join(f"ST(L + {off[t]} + s2 * LB, fv{c}[{k}][j]); " for k, t in enumerate(free))
    back = "".join(f"ST(L + {off[t]} + s2 * LB, sv[q][{k}]); " for k, t in enumerate(free))
    return (f"{{ if (fa{c}[j]) {sweep} else {{ "
            f"int ns = 0; int32_t sl[{Pn}]; V sv[{Pn}][{len(free) or 1}]; "
            f"if (!xz) {cand}if (xa[i]) {{ const int s2 = c{c}_sx[j * {Pn} + i]; "
            f"if (s2 >= 0) {{ {save}sl[ns++] = s2; }} }} }} "
            f"for (int s2 = c{c}_rp[j]; s2 < c{c}_rp[j + 1]; s2++) {{ {fill}}} "
            f"for (int q = 0; q < ns; q++) {{ const int s2 = sl[q], i = c{c}_si[s2]; {back}"
            f"SYN{c}(s2, j, i); if (chs) nx[nd++] = s2; }} }} }}")


def _syz_rows(name, cp, prof, ranges, ys) -> list[str]:
    """The x0 = 0 synapses of a connection whose rules are all 'clip' or 'free': each
    free rule's value and clip flag once per row (fv, fc), then per synapse a store.
    Clip rules on int32 lanes are no-ops: ranges_block proved t and w in range at the
    gather, and every later write is clipped; on int64 lanes they are evaluated."""
    c, lr, Q = cp.c, cp.cn.learning, cp.Q
    free = [(ri, r) for ri, r in enumerate(lr.rules) if _rule_kind(r, True) == "free"]
    off = {"t": cp.Tg, "w": cp.W}
    o = [f"        V fv{c}[{len(free) or 1}][{Q}], fc{c}[{len(free) or 1}][{Q}];",
         f"        for (int j = 0; j < {Q}; j++) {{"]
    o += ["    " + x.rstrip(" \\") for x in
          [f"  const V y{y} = LD(YV{y} + j * LB); (void)y{y}; \\" for y in ys]
          + _u_lanes(lr, prof, "V", "ZV", True)]
    for k, (ri, rule) in enumerate(free):
        # x0 = 0, and a free rule's value does not depend on its own target (_rule_kind):
        # vm.semantics' rule with both known zero (x0 terms and the target's term vanish)
        blk = CBlock("V", "ZV")
        new, clipped = sem.rule_update(blk, rule, lr.rounding,
                                       rule_vars(True, zero=("x0", rule.target)),
                                       ranges[rule.target])
        o.append("          { " + " ".join(blk.lines) + f" fv{c}[{k}][j] = {blk.num(new)}; "
                 f"fc{c}[{k}][j] = {blk.flag(clipped)}; }}")
    # fa: whether a lane of the row clips (then every synapse of it counts a clip and
    # stays marked); mostly 0, so a synapse of the row path costs one store
    o.append(f"          fa{c}[j] = ANY((ZV" + "".join(f" | fc{c}[{k}][j]" for k in range(len(free)))
             + ") & VALID);")
    o.append("        }")
    o.insert(1, f"        int fa{c}[{Q}];")
    body = [f"#define {name}(s_, j_, i_) do {{ const int s__ = (s_), j__ = (j_); "
            "const int s = s__, j = j__; \\"]
    for k, (ri, rule) in enumerate(free):
        body.append(f"  ST(L + {off[rule.target]} + s * LB, fv{c}[{k}][j]); \\")
    body.append(f"  chs = fa{c}[j]; if (chs) {{ "
                + "".join(f"CL{c} -= fc{c}[{k}][j]; " for k in range(len(free))) + "} \\")
    if cp.pre.lw.bits == 64:
        for rule in lr.rules:
            if _rule_kind(rule, True) == "clip":      # (x0 = 0: every term vanishes)
                blk = CBlock("V", "ZV")
                x = rule_vars(True, zero=("x0",))
                new, clipped = sem.rule_update(
                    blk, rule, lr.rounding,
                    lambda v, dep="", tv=rule.target, x=x: CVal("nv") if v == tv else x(v, dep),
                    ranges[rule.target])
                body.append(f"  {{ lane_t *px = L + {off[rule.target]} + s * LB; "
                            f"const V nv = LD(px); " + " ".join(blk.lines)
                            + f" ST(px, {blk.num(new)}); CL{c} -= {blk.flag(clipped)}; }} \\")
    body.append("  } while (0)")
    return o + body


def _synapse_macro(name, cp, prof, ranges, stoch, ys, zero_x: bool) -> list[str]:
    """One synapse (local index s, post j, pre i) over the lanes, as a macro: the rules,
    then (nearest rounding) the idempotence check that decides its change flag.  On
    int32 lanes whose rules might not fit int32 (:func:`rule_fits32`), the rules run on
    int64 lanes (T = VW)."""
    c, cn, lr = cp.c, cp.cn, cp.cn.learning
    narrow = cp.pre.lw.bits == 64 or rule_fits32(lr, prof)
    T, Z = ("V", "ZV") if narrow else ("VW", "ZW")

    def wid(x: str) -> str:
        return x if narrow else f"WID({x})"

    def nar(x: str) -> str:
        return x if narrow else f"NAR({x})"

    syn = [f"#define {name}(s_, j_, i_) do {{ const int s__ = (s_), j__ = (j_), i__ = (i_); "
           f"const int s = s__, j = j__, i = i__; (void)j; (void)i; \\",
           f"  lane_t *Tg = L + {cp.Tg} + s * LB, *Wg = L + {cp.W} + s * LB; {T} ch = {Z}; \\",
           f"  {T} t = {wid('LD(Tg)')}, w = {wid('LD(Wg)')}; const {T} x0 = "
           + (Z if zero_x else wid("LD(XV + i * LB)")) + "; (void)x0; \\"]
    for y in ys:
        syn.append(f"  const {T} y{y} = {wid(f'LD(YV{y} + j * LB)')}; \\")
    syn += _u_lanes(lr, prof, T, Z, narrow)

    blk = CBlock(T, Z, clipw=not narrow)
    var = rule_vars(True, zero=("x0",) if zero_x else ())

    def bits(ri: int, d: int) -> CVal:
        blk.emit(f"{T} rb{ri}; for (int l = 0; l < LB; l++) rb{ri}[l] = synapse_bits("
                 f"(u64)SEED[l], {int(cn.index)}ULL, {ri}ULL, (u64)step, (u64)j, (u64)i, "
                 f"{int(d)});")
        return CVal(f"rb{ri}")

    def apply(ch: str, count: bool) -> None:
        """The rules once on t and w (vm.semantics.learn_synapse), marking changes in ch."""
        for ri, rule, new, clipped in sem.learn_synapse(blk, lr, ranges, var, bits):
            tv, nv, cl = rule.target, blk.num(new), blk.flag(clipped)
            blk.emit(f"{ch} |= {cl} | ({nv} != {tv});"
                     + (f" CL{c} -= {nar(cl)};" if count else "") + f" {tv} = {nv};")
        syn.extend(f"    {x} \\" for x in blk.lines)
        blk.lines.clear()

    apply("ch", True)
    syn.append(f"  ST(Tg, {nar('t')}); ST(Wg, {nar('w')}); \\")
    if stoch:
        syn.append(f"  chs = ANY({nar('ch')} & VALID); }} while (0)")
    else:
        # A synapse that changed is applied once more, in registers: when that changes
        # nothing, its next evaluation with the same x0, traces and uK would change
        # nothing either, so it is not marked (the step after a trace write then costs
        # no sweep of the row it rewrote).
        syn.append(f"  chs = 0; if (ANY({nar('ch')} & VALID)) {{ const {T} t_1 = t, w_1 = w; "
                   f"{T} ch2 = {Z}; \\")
        syn.append(f"    {{ {T} t = t_1, w = w_1; \\")
        apply("ch2", False)
        syn.append(f"    }} chs = ANY({nar('ch2')} & VALID); }} }} while (0)")
    return syn


def learn_epochs_stage(cp: ConnPlan, prof) -> list[str]:
    """The stage of a connection whose learning keeps traces, epochs, y0 or delays
    (vm.codegen.cgen.learn_epochs over lanes): every step its kept traces decay and rise
    (vm.semantics.trace_step) and the spike times are noted; at each epoch's end every
    synapse's rules apply (vm.semantics.learn_synapse), with no skipping.  A kept trace
    read at a lane's spike time picks that lane's row of the epoch's history."""
    cn, c, lr = cp.cn, cp.c, cp.cn.learning
    pre, post = cp.pre, cp.post
    pq, T, Q, Pn = int(cn.pre_port), int(lr.t_epoch), cp.Q, cp.Pn
    _, us, ys = rule_inputs(lr, prof)
    top = (1 << prof.trace_bits) - 1
    o = [f"    {{ /* learning with epochs and traces, conn {c} */",
         f"      const lane_t *XS = L + (par ? {pre.sent[0][pq]} : {pre.sent[1][pq]});",
         f"      lane_t *TX = L + {cp.tx}, *TY = L + {cp.ty}; (void)TY;",
         f"      const int now = (int)(step % {T}) + 1;"]
    if lr.post_port is not None:
        bp = int(lr.post_port)
        o.append(f"      const lane_t *YS = L + (par ? {post.sent[1][bp]} : {post.sent[0][bp]});")
    for name, off in cp.hist.items():
        n = cp.trace_size(name)
        spikes = "XS" if name[0] == "x" else "YS"
        blk = CBlock("V", "ZV")

        def bits(name=name) -> CVal:
            blk.emit(f"V rb; for (int l = 0; l < LB; l++) rb[l] = synapse_bits((u64)SEED[l], "
                     f"{int(cn.index)}ULL, {sem.trace_stream(name)}ULL, (u64)step, (u64)n, 0ULL, "
                     f"{sem.DECAY_BITS});")
            return CVal("rb")
        r = sem.trace_step(blk, CVal("v"), CVal("sp", cond=True), lr.spike_traces[name], top,
                           bits)
        o.append(f"      {{ lane_t *H = L + {off}; for (int n = 0; n < {n}; n++) {{ "
                 f"const V v = LD(H + ((now - 1) * {n} + n) * LB); "
                 f"const V sp = LD({spikes} + n * LB) != 0; (void)sp; " + " ".join(blk.lines)
                 + f" ST(H + (now * {n} + n) * LB, {blk.num(r)}); }} }}")
    o.append(f"      for (int i = 0; i < {Pn}; i++) ST(TX + i * LB, LD(XS + i * LB) != 0 ? "
             f"ZV + now : LD(TX + i * LB));")
    if lr.post_port is not None:
        o.append(f"      for (int j = 0; j < {Q}; j++) ST(TY + j * LB, LD(YS + j * LB) != 0 ? "
                 f"ZV + now : LD(TY + j * LB));")
    o.append(f"      if (now == {T}) {{")
    narrow = pre.lw.bits == 64 or rule_fits32(lr, prof)
    V, Z = ("V", "ZV") if narrow else ("VW", "ZW")

    def wid(x: str) -> str:
        return x if narrow else f"WID({x})"

    def nar(x: str) -> str:
        return x if narrow else f"NAR({x})"

    o.append(f"        V CL{c} = ZV;")
    for K in us:
        o.append(f"        const {V} u{K} = {Z} + (((step / {T}) & {lit((1 << K) - 1)}) == 0);")
    o.append(f"        for (int s2 = 0; s2 < {len(cp.syn)}; s2++) {{")
    o.append(f"          const int j = c{c}_sj[s2], i = c{c}_si[s2]; (void)j; (void)i;")
    o.append(f"          lane_t *Tg = L + {cp.Tg} + s2 * LB, *Wg = L + {cp.W} + s2 * LB;")
    dl = f"L + {cp.delays} + s2 * LB" if cp.delays is not None else None
    o.append(f"          {V} t = {wid('LD(Tg)')}, w = {wid('LD(Wg)')}, d = "
             + (wid(f"LD({dl})") if dl else Z) + "; (void)d;")
    o.append("          const V txv = LD(TX + i * LB), tyv = LD(TY + j * LB); (void)txv; (void)tyv;")
    o.append(f"          const {V} x0 = {wid('(txv > 0) & 1')}, y0 = {wid('(tyv > 0) & 1')}; "
             f"(void)x0; (void)y0;")
    for y in ys:
        if f"y{y}" not in lr.spike_traces:
            o.append(f"          const {V} y{y} = {wid(f'LD(L + {post.tr[y - 1]} + j * LB)')};")
    for name, dep in trace_reads(lr):
        n, k = (Pn, "i") if name[0] == "x" else (Q, "j")
        H = f"L + {cp.hist[name]}"
        if dep == "e":
            o.append(f"          const {V} {name}_e = {wid(f'LD({H} + ({T} * {n} + {k}) * LB)')};")
        else:
            at = "txv" if dep == "x0" else "tyv"
            o.append(f"          V {name}_{dep}n = ZV; for (int q = 0; q <= {T}; q++) "
                     f"{name}_{dep}n = {at} == q ? LD({H} + (q * {n} + {k}) * LB) : "
                     f"{name}_{dep}n;")
            o.append(f"          const {V} {name}_{dep} = {wid(f'{name}_{dep}n')};")
    blk = CBlock(V, Z, clipw=not narrow)

    def rule_bits(ri: int, d: int) -> CVal:
        blk.emit(f"{V} rb{ri}; for (int l = 0; l < LB; l++) rb{ri}[l] = synapse_bits("
                 f"(u64)SEED[l], {int(cn.index)}ULL, {ri}ULL, (u64)step, (u64)j, (u64)i, "
                 f"{int(d)});")
        return CVal(f"rb{ri}")

    for ri, rule, new, clipped in sem.learn_synapse(blk, lr, sem.learning_ranges(prof),
                                                    epoch_vars(lr), rule_bits):
        blk.emit(f"CL{c} -= {nar(blk.flag(clipped))}; {rule.target} = {blk.num(new)};")
    o.extend("          " + x for x in blk.lines)
    o.append(f"          ST(Tg, {nar('t')}); ST(Wg, {nar('w')});"
             + (f" ST({dl}, {nar('d')});" if dl else ""))
    o.append("        }")
    o.append(f"        STW(L + {cp.clips}, LDW(L + {cp.clips}) + WID(CL{c}));")
    for name, off in cp.hist.items():
        n = cp.trace_size(name)
        o.append(f"        memcpy(L + {off}, L + {off} + {T * n} * LB, {n} * LB * sizeof(lane_t));")
    o.append(f"        memset(TX, 0, {Pn} * LB * sizeof(lane_t)); "
             f"memset(TY, 0, {Q} * LB * sizeof(lane_t));")
    o.append("      }")
    o.append("    }")
    return o
