// every let below is used by the last line, so all are live at once
state x: i24
let t1 = x + 1
let t2 = x + 2
let t3 = x + 3
let t4 = x + 4
let t5 = x + 5
let t6 = x + 6
let t7 = x + 7
let t8 = x + 8
let t9 = x + 9
let t10 = x + 10
let t11 = x + 11
let t12 = x + 12
let t13 = x + 13
let t14 = x + 14
let t15 = x + 15
let t16 = x + 16    // error[E0402] col=11
x = t1 + t2 + t3 + t4 + t5 + t6 + t7 + t8 + t9 + t10 + t11 + t12 + t13 + t14 + t15 + t16
