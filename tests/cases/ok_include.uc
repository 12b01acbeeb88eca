// "x.uc" is looked for beside this file first, <x.uc> on the search path (the library).
include <fixed.uc>
include "inc/helpers.uc"
include "inc/helpers.uc"         // a second include of the same file is a no-op

param b: 2048..8192 = 4096
state y: i24 = 0
state z: i24 = 0
y = recip12(b)
z = clamp(twice(y), -4096, 4096)
