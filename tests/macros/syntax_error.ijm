// Must fail: a syntax error.
print("start");
x = ;
print("not reached");
