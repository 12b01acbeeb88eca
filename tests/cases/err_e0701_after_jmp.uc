state x: i24
    jmp done
    addi x, x, 1     // error[E0701] col=5
done:
    end
    x = 3            // error[E0701] col=5
