state x: i24
let x = 1            // error[E0203] col=5
let t = 2
if t > 0 {
    let t = 3        // error[E0203] col=9
}
