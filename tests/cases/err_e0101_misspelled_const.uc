cosnt K = 3              // error[E0101] col=1 note="did you mean 'const'?"
