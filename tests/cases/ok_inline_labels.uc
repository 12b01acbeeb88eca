// Raw code with labels inside an inline fn: each expansion gets its own labels.
state x: i24 = 0
state y: i24 = 0
inline fn relu(v) {
    let t = v
    bgez t, keep
    ldi t, 0
keep:
    return t
}
x = relu(x)
y = relu(y - 3)
