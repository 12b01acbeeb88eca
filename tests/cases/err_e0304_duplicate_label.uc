state x: i24
    bz x, done
    addi x, x, 1
done:
    addi x, x, 2
done:            // error[E0304] col=1
    end
