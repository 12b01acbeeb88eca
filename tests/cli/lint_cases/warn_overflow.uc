// Interval analysis: wrap/sat results beyond the destination's range; mod never warns.
in  a: -1000..1000
out o
state acc: -4096..4096 = 0
state seed: u23 = 1
state n: 0..7 = 0
state m: 0..7 = 0
out p
out q
out r
acc = acc + a                    // warning[W0401]
acc = min(max(acc + a, -4096), 4096)
seed = zext(mod_add(mod_mul(seed, 65793), 4282663), 23)
if n < 7 {
    n = n + 1
}
m = sat_add(m, 1)                // warning[W0401]
send(o, acc)
send(p, seed)
send(q, n)
send(r, m)
end
