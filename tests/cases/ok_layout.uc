neuron layout; state a: i8 = -1; state b: u4 = 15   // several statements on a line
/* a block comment
   over lines */ in p
if a < b
{
    a = (a +
         b)                      // newlines are free inside parentheses
}
else
{
    b = 0
}
