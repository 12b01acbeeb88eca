out o1
out o2
out o3
out o4
out o5
out o6
out o7
out o8
out o9       // error[E0404] col=1
