// Must succeed: exit() without a message only ends the macro early.
print("stopping early is fine");
exit();
print("not reached");
