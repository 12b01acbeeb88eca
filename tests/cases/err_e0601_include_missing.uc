include "inc/no_such_file.uc"     // error[E0601] col=9
