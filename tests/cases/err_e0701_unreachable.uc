state x: i24
x = 1
end
x = 2            // error[E0701] col=1
