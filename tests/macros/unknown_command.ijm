// Must fail: a command that does not exist.
run("No Such TomoDEM Command");
print("not reached");
