in drive
const K = 3
drive = 0            // error[E0204] col=1
K = 4                // error[E0204] col=1
