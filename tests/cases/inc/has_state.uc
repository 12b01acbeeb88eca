// an included file may hold only const, inline fn and include
const A = 1
state oops: i24 = 0
