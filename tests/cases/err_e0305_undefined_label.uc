state x: i24
    bz x, dnoe       // error[E0305] col=5
    addi x, x, 1
done:
    end
