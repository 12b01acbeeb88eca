// A program with no code is one 'end'.
