// Must fail: exit() with a message is how a macro reports its own failure.
print("start");
exit("stopping on purpose");
print("not reached");
