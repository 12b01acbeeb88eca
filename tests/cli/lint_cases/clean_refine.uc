// Clean: branch refinement proves each update stays in range.
in  a: -1000..1000
in  up: 0..1
out o
state count: 0..600 = 0
state level: -100..100 = 0
if up != 0 && count < 600 {
    count = count + 1
}
if a > 0 {
    if level < 100 {
        level = level + 1
    }
} else if level > -100 {
    level = level - 1
}
send(o, count + level)
end
