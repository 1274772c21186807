// Must fail: the plugin behind the command throws (test plugin, tests/macros/plugin/).
run("Throw On Purpose");
print("not reached");
