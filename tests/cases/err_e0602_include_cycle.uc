include "err_e0602_include_cycle.uc"     // error[E0602] col=9
state x: i24
