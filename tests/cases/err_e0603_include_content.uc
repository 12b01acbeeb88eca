include "inc/has_state.uc"     // error[E0603] col=1
state x: i24
